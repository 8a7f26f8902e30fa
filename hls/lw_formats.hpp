// The neural engine's fixed-point formats, capacities and host address map:
// the C++ half of the table whose RTL half is rtl/lw_formats.svh (a test
// parses that file and checks every value against this one). Also the
// saturating primitives both kernels are defined by, so "saturate, never wrap"
// has exactly one meaning.
#pragma once

#include <cstdint>

namespace lockworm::hls {

// Formats (Qm.f: sign, m integer bits, f fraction bits).
inline constexpr int kVWidth = 16;  // V: Q7.8 mV
inline constexpr int kVFrac = 8;
inline constexpr int kKWidth = 16;  // K: Q1.14 gains, weights, activations, theta
inline constexpr int kKFrac = 14;
inline constexpr int kSWidth = 32;  // S: Q3.28 sums of K*K
inline constexpr int kPWidth = 32;  // P: Q9.22 sums of K*V (mV)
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

// Value of one in K (Q1.14): the output of an "on" bistable neuron.
inline constexpr int32_t kKOne = int32_t{1} << kKFrac;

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

// Connection entry fields.
constexpr uint32_t make_entry(int kind, int index, int weight) {
  return (static_cast<uint32_t>(kind) << 30) | (static_cast<uint32_t>(index) << 16) |
         (static_cast<uint32_t>(weight) & 0xFFFFu);
}
constexpr int entry_kind(uint32_t e) { return static_cast<int>(e >> 30); }
constexpr int entry_index(uint32_t e) { return static_cast<int>((e >> 16) & ((1u << kIndexBits) - 1)); }
constexpr int32_t entry_weight(uint32_t e) { return sign_extend(e & 0xFFFFu, kKWidth); }

// Activation-table index of a potential: its top kSigBits bits, offset binary.
constexpr int sigmoid_index(int32_t v) {
  return static_cast<int>(((static_cast<uint32_t>(v) >> (kVWidth - kSigBits)) ^ (1u << (kSigBits - 1))) &
                          (kSigmoidSize - 1));
}

}  // namespace lockworm::hls
