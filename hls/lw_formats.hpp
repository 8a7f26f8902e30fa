// The neural engine's fixed-point formats, capacities and host address map:
// the C++ half of the table whose RTL half is rtl/lw_formats.svh (a test
// parses that file and checks every value against this one). Also the
// saturating primitives both kernels are defined by, so "saturate, never wrap"
// has exactly one meaning.
#pragma once

#include <cstdint>

namespace lockworm::hls {

// Formats (Qm.f: sign, m integer bits, f fraction bits). The integer parts
// are fixed (physiology fixes the range: +-128 mV, gains below 2); the
// fraction bits of V and K are parameters of the engine (the RTL's VFrac and
// KFrac), and the sums' formats follow from the products they hold:
//   V Q7.v, K Q1.k, S Q3.2k (K*K), P Q9.(k+v) (K*V).
inline constexpr int kVInt = 7;
inline constexpr int kKInt = 1;
inline constexpr int kSInt = 3;
inline constexpr int kPInt = 9;

// The fraction bits the engine is built with. Defaults (8, 14) are the
// formats of the FPGA build: V Q7.8 (16 bit), K Q1.14 (16), S Q3.28 (32),
// P Q9.22 (32). The allowed range: k_frac <= 19 because an entry packs the
// K weight and the 9-bit neuron index below the kind bits (KWidth + 9 <= 30);
// k_frac >= 8 and v_frac 4..12 bound the study's axis (below, nearly every
// connectome gain rounds to zero; above, the bits are far finer than any
// physiological signal). The 32-bit host data word carries every V word and
// its latch (VWidth + 1 <= 21) and every K word (KWidth <= 21). The widest
// intermediate, a K*K product of 2 * 21 bits plus a sum and a rounding
// constant, stays far inside the int64 arithmetic of the kernel.
struct Formats {
  int v_frac = 8;
  int k_frac = 14;
  constexpr int v_width() const { return 1 + kVInt + v_frac; }
  constexpr int k_width() const { return 1 + kKInt + k_frac; }
  constexpr int s_width() const { return 1 + kSInt + 2 * k_frac; }
  constexpr int p_width() const { return 1 + kPInt + k_frac + v_frac; }
  constexpr bool operator==(const Formats& o) const { return v_frac == o.v_frac && k_frac == o.k_frac; }
};
inline constexpr Formats kDefaultFormats{};
inline constexpr int kVFracMin = 4;
inline constexpr int kVFracMax = 12;
inline constexpr int kKFracMin = 8;
inline constexpr int kKFracMax = 19;
constexpr bool formats_allowed(const Formats& f) {
  return f.v_frac >= kVFracMin && f.v_frac <= kVFracMax && f.k_frac >= kKFracMin && f.k_frac <= kKFracMax;
}

// The default formats under their historical names.
inline constexpr int kVWidth = kDefaultFormats.v_width();  // V: Q7.8 mV
inline constexpr int kVFrac = kDefaultFormats.v_frac;
inline constexpr int kKWidth = kDefaultFormats.k_width();  // K: Q1.14 gains, weights, activations, theta
inline constexpr int kKFrac = kDefaultFormats.k_frac;
inline constexpr int kSWidth = kDefaultFormats.s_width();  // S: Q3.28 sums of K*K
inline constexpr int kPWidth = kDefaultFormats.p_width();  // P: Q9.22 sums of K*V (mV)
inline constexpr int kSigBits = 8;
inline constexpr int kSigmoidSize = 1 << kSigBits;

inline constexpr int kMaxNeurons = 512;
inline constexpr int kMaxEntries = 16384;
inline constexpr int kMaxMuscles = 128;
inline constexpr int kIndexBits = 9;

inline constexpr int kKindExc = 0;
inline constexpr int kKindInh = 1;
inline constexpr int kKindGap = 2;

inline constexpr int kAddrWidth = 18;
inline constexpr int kRegionShift = 14;
enum Region : uint32_t {
  kRegionReg = 0,
  kRegionV = 1,
  kRegionIExt = 2,
  kRegionKLeak = 3,
  kRegionELeak = 4,
  kRegionRowEnd = 5,
  kRegionType = 6,
  kRegionVOn = 7,
  kRegionVOff = 8,
  kRegionSigmoid = 9,
  kRegionEntry = 10,
  kRegionTheta = 11,
  kRegionMRowEnd = 12,
};
enum Register : uint32_t {
  kRegId = 0,
  kRegCtrl = 1,
  kRegStatus = 2,
  kRegNNeurons = 3,
  kRegNMuscles = 4,
  kRegEExc = 5,
  kRegEInh = 6,
  kRegMAlpha = 7,
  kRegThetaMax = 8,
  kRegCycles = 9,
  kRegSteps = 10,
  kRegMaxNeurons = 11,
  kRegMaxEntries = 12,
  kRegMaxMuscles = 13,
};
inline constexpr uint32_t kIdValue = 0x4C570001u;
inline constexpr uint32_t kCtrlStart = 1u << 0;
inline constexpr int kCtrlHangBit = 1;  // with start: the engine never finishes (fault injection)
inline constexpr uint32_t kStatusBusy = 1u << 0;
inline constexpr uint32_t kStatusDone = 1u << 1;
inline constexpr uint32_t kStatusAccessError = 1u << 2;

constexpr uint32_t address(uint32_t region, uint32_t offset) { return (region << kRegionShift) | offset; }

// Value of one in K: the output of an "on" bistable neuron.
constexpr int32_t k_one(const Formats& f) { return int32_t{1} << f.k_frac; }
inline constexpr int32_t kKOne = k_one(kDefaultFormats);

// Clamp to the two's-complement range of `width` bits.
constexpr int64_t saturate(int64_t x, int width) {
  const int64_t hi = (int64_t{1} << (width - 1)) - 1;
  const int64_t lo = -(int64_t{1} << (width - 1));
  return x > hi ? hi : (x < lo ? lo : x);
}

// Round to nearest, ties towards +infinity: (x + 2^(s-1)) >> s, exact.
constexpr int64_t round_shift(int64_t x, int s) { return (x + (int64_t{1} << (s - 1))) >> s; }

// Reinterpret the low `width` bits as a two's-complement number.
constexpr int32_t sign_extend(uint32_t bits, int width) {
  const uint32_t m = uint32_t{1} << (width - 1);
  const uint32_t v = bits & ((width == 32) ? ~0u : ((uint32_t{1} << width) - 1));
  return static_cast<int32_t>((v ^ m) - m);
}

// The low `width` bits (width 1..32).
constexpr uint32_t low_bits(uint32_t x, int width) { return width >= 32 ? x : x & ((uint32_t{1} << width) - 1); }

// Connection entry fields: [KWidth-1:0] weight (K), [KWidth+8:KWidth] neuron
// index, [31:30] kind; at the default formats [15:0], [24:16], [31:30].
constexpr uint32_t make_entry(const Formats& f, int kind, int index, int32_t weight) {
  return (static_cast<uint32_t>(kind) << 30) | (static_cast<uint32_t>(index) << f.k_width()) |
         low_bits(static_cast<uint32_t>(weight), f.k_width());
}
constexpr int entry_kind(uint32_t e) { return static_cast<int>(e >> 30); }
constexpr int entry_index(const Formats& f, uint32_t e) {
  return static_cast<int>((e >> f.k_width()) & ((1u << kIndexBits) - 1));
}
constexpr int32_t entry_weight(const Formats& f, uint32_t e) { return sign_extend(e, f.k_width()); }
constexpr uint32_t make_entry(int kind, int index, int32_t weight) {
  return make_entry(kDefaultFormats, kind, index, weight);
}
constexpr int entry_index(uint32_t e) { return entry_index(kDefaultFormats, e); }
constexpr int32_t entry_weight(uint32_t e) { return entry_weight(kDefaultFormats, e); }

// Activation-table index of a potential: its top kSigBits bits, offset
// binary. Q7.v always puts 1 mV in each of the 256 bins.
constexpr int sigmoid_index(const Formats& f, int32_t v) {
  return static_cast<int>(((static_cast<uint32_t>(v) >> (f.v_width() - kSigBits)) ^ (1u << (kSigBits - 1))) &
                          (kSigmoidSize - 1));
}
constexpr int sigmoid_index(int32_t v) { return sigmoid_index(kDefaultFormats, v); }

}  // namespace lockworm::hls
