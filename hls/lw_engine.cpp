#include "hls/lw_engine.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <utility>

namespace lockworm::hls {
namespace {

using i64 = int64_t;

int32_t sat(i64 x, int width) { return static_cast<int32_t>(saturate(x, width)); }
// The S and P sums are up to 42 bits wide at the widest formats.
i64 sat64(i64 x, int width) { return saturate(x, width); }

// Clamp an end pointer to the entry memory, as the RTL does.
int clamp_end(uint16_t end) { return end > kMaxEntries ? kMaxEntries : end; }

// A row's sums, exact: the RTL's accumulators are wide enough for a full
// entry memory (16384 products of at most 42 bits fit 56 bits), so a row's
// entries may be summed in any order and in any number of lanes. Each sum is
// saturated once, to S or P, when the row is complete.
struct Sums {
  i64 exc = 0;
  i64 inh = 0;
  i64 g = 0;  // sum of gap weights (K)
  i64 gv = 0;
};

// A stored word as the RTL holds it: its low `width` bits, sign-extended.
int32_t word(int32_t stored, int width) { return sign_extend(static_cast<uint32_t>(stored), width); }

template <int VFrac, int KFrac>
int32_t output_q(const EngineConfig& config, int neuron, int32_t v, bool on) {
  constexpr Formats F{VFrac, KFrac};
  if (config.type[neuron] != 0) return on ? k_one(F) : 0;
  return word(config.sigmoid[sigmoid_index(F, v)], F.k_width());
}

// The kernel at one set of formats. Every product and sum is formed exactly
// in int64 (the widest, a K*K product at k_frac 19, is 42 bits) and then
// saturated to its format, in the order of docs/neural-engine.md; a row's
// sums saturate once, when the row is complete.
template <int VFrac, int KFrac>
void engine_step_q(const EngineConfig& config, EngineState& state) {
  constexpr Formats F{VFrac, KFrac};
  constexpr int VW = F.v_width();
  constexpr int KW = F.k_width();
  constexpr int SW = F.s_width();
  constexpr int PW = F.p_width();
  constexpr int KF = F.k_frac;
  const int n_neurons = config.n_neurons > kMaxNeurons ? kMaxNeurons : config.n_neurons;
  const int n_muscles = config.n_muscles > kMaxMuscles ? kMaxMuscles : config.n_muscles;
  const int32_t e_exc = word(config.e_exc, VW);
  const int32_t e_inh = word(config.e_inh, VW);

  // Double buffer: every neuron reads the old bank, writes the new one.
  int32_t v_new[kMaxNeurons];
  uint8_t on_new[kMaxNeurons];
  int ptr = 0;

neurons:
  for (int n = 0; n < kMaxNeurons; ++n) {
    if (n >= n_neurons) break;
    Sums sums;
    const int end = clamp_end(config.row_end[n]);
  neuron_entries:
    for (int k = 0; k < kMaxEntries; ++k) {
#pragma HLS PIPELINE II = 1
      if (ptr >= end) break;
      const uint32_t e = config.entry[ptr++];
      const int pre = entry_index(F, e);
      const int32_t w = entry_weight(F, e);
      const int32_t v_pre = word(state.v[pre], VW);
      switch (entry_kind(e)) {
        case kKindExc:
          sums.exc += i64{w} * output_q<VFrac, KFrac>(config, pre, v_pre, state.on[pre] != 0);
          break;
        case kKindInh:
          sums.inh += i64{w} * output_q<VFrac, KFrac>(config, pre, v_pre, state.on[pre] != 0);
          break;
        case kKindGap:
          sums.g += w;
          sums.gv += i64{w} * v_pre;
          break;
        default:  // reserved kind: no effect
          break;
      }
    }
    const int32_t v = word(state.v[n], VW);
    const int32_t k_leak = word(config.k_leak[n], KW);
    const int32_t e_leak = word(config.e_leak[n], VW);
    const int32_t i_ext = word(state.i_ext[n], VW);
    const int32_t s_exc = sat(round_shift(sat64(sums.exc, SW), KF), KW);
    const int32_t s_inh = sat(round_shift(sat64(sums.inh, SW), KF), KW);
    const int32_t g = sat(sat64(sums.g, SW), KW);
    const i64 gv = sat64(sums.gv, PW);
    const int32_t d_leak = sat(i64{e_leak} - v + i_ext, VW);
    const int32_t d_exc = sat(i64{e_exc} - v, VW);
    const int32_t d_inh = sat(i64{e_inh} - v, VW);

    i64 acc = sat64(i64{k_leak} * d_leak, PW);
    acc = sat64(acc + i64{s_exc} * d_exc, PW);
    acc = sat64(acc + i64{s_inh} * d_inh, PW);
    acc = sat64(acc + gv, PW);
    acc = sat64(acc - i64{g} * v, PW);
    const int32_t v_next = sat(i64{v} + round_shift(acc, KF), VW);

    bool on = false;
    if (config.type[n] != 0) {
      const int32_t v_on = word(config.v_on[n], VW);
      const int32_t v_off = word(config.v_off[n], VW);
      on = v_next >= v_on ? true : (v_next <= v_off ? false : state.on[n] != 0);
    }
    v_new[n] = v_next;
    on_new[n] = on ? 1 : 0;
  }

commit:
  for (int n = 0; n < kMaxNeurons; ++n) {
    if (n >= n_neurons) break;
    state.v[n] = v_new[n];
    state.on[n] = on_new[n];
  }

  // Muscles read the new state: theta(n) follows V(n) with no extra step.
  const int32_t alpha = word(config.muscle_alpha, KW);
  const int32_t theta_max = word(config.theta_max, KW);
muscles:
  for (int m = 0; m < kMaxMuscles; ++m) {
    if (m >= n_muscles) break;
    i64 drive_sum = 0;  // exact, as a neuron's sums
    const int end = clamp_end(config.muscle_row_end[m]);
  muscle_entries:
    for (int k = 0; k < kMaxEntries; ++k) {
#pragma HLS PIPELINE II = 1
      if (ptr >= end) break;
      const uint32_t e = config.entry[ptr++];
      const int pre = entry_index(F, e);
      const int32_t v_pre = word(state.v[pre], VW);
      drive_sum += i64{entry_weight(F, e)} * output_q<VFrac, KFrac>(config, pre, v_pre, state.on[pre] != 0);
    }
    const int32_t theta = word(state.theta[m], KW);
    const int32_t drive = sat(round_shift(sat64(drive_sum, SW), KF), KW);
    const int32_t diff = sat(i64{drive} - theta, KW);
    int32_t next = sat(i64{theta} + round_shift(i64{alpha} * diff, KF), KW);
    if (next < 0) next = 0;
    if (next > theta_max) next = theta_max;
    state.theta[m] = next;
  }
}

// Every allowed (v_frac, k_frac), row-major by v_frac.
constexpr int kVCount = kVFracMax - kVFracMin + 1;
constexpr int kKCount = kKFracMax - kKFracMin + 1;
using StepFn = void (*)(const EngineConfig&, EngineState&);
using OutputFn = int32_t (*)(const EngineConfig&, int, int32_t, bool);

template <std::size_t... I>
constexpr std::array<StepFn, sizeof...(I)> step_table(std::index_sequence<I...>) {
  return {&engine_step_q<kVFracMin + static_cast<int>(I) / kKCount, kKFracMin + static_cast<int>(I) % kKCount>...};
}
template <std::size_t... I>
constexpr std::array<OutputFn, sizeof...(I)> output_table(std::index_sequence<I...>) {
  return {&output_q<kVFracMin + static_cast<int>(I) / kKCount, kKFracMin + static_cast<int>(I) % kKCount>...};
}
constexpr auto kSteps = step_table(std::make_index_sequence<kVCount * kKCount>{});
constexpr auto kOutputs = output_table(std::make_index_sequence<kVCount * kKCount>{});

std::size_t table_index(const Formats& f) {
  if (!formats_allowed(f))
    throw std::invalid_argument("engine formats v_frac " + std::to_string(f.v_frac) + ", k_frac " +
                                std::to_string(f.k_frac) + "; allowed v_frac " + std::to_string(kVFracMin) + ".." +
                                std::to_string(kVFracMax) + ", k_frac " + std::to_string(kKFracMin) + ".." +
                                std::to_string(kKFracMax));
  return static_cast<std::size_t>((f.v_frac - kVFracMin) * kKCount + (f.k_frac - kKFracMin));
}

}  // namespace

int32_t neuron_output(const Formats& formats, const EngineConfig& config, int neuron, int32_t v, bool on) {
  return kOutputs[table_index(formats)](config, neuron, v, on);
}

void engine_step(const EngineConfig& config, EngineState& state) {
#pragma HLS INTERFACE mode = bram port = config
#pragma HLS INTERFACE mode = bram port = state
#pragma HLS INTERFACE mode = s_axilite port = return
  engine_step_q<kDefaultFormats.v_frac, kDefaultFormats.k_frac>(config, state);
}

void engine_step(const Formats& formats, const EngineConfig& config, EngineState& state) {
  kSteps[table_index(formats)](config, state);
}

}  // namespace lockworm::hls
