#include "hls/lw_engine.hpp"

namespace lockworm::hls {
namespace {

using i64 = int64_t;

int32_t sat(i64 x, int width) { return static_cast<int32_t>(saturate(x, width)); }

// Clamp an end pointer to the entry memory, as the RTL does.
int clamp_end(uint16_t end) { return end > kMaxEntries ? kMaxEntries : end; }

struct Sums {
  int32_t exc = 0;  // S
  int32_t inh = 0;  // S
  int32_t g = 0;    // K-scaled sum of gap weights, SWidth wide
  int32_t gv = 0;   // P
};

}  // namespace

int32_t neuron_output(const EngineConfig& config, int neuron, int32_t v, bool on) {
  if (config.type[neuron] != 0) return on ? kKOne : 0;
  return sign_extend(static_cast<uint16_t>(config.sigmoid[sigmoid_index(v)]), kKWidth);
}

void engine_step(const EngineConfig& config, EngineState& state) {
#pragma HLS INTERFACE mode = bram port = config
#pragma HLS INTERFACE mode = bram port = state
#pragma HLS INTERFACE mode = s_axilite port = return
  const int n_neurons = config.n_neurons > kMaxNeurons ? kMaxNeurons : config.n_neurons;
  const int n_muscles = config.n_muscles > kMaxMuscles ? kMaxMuscles : config.n_muscles;
  const int32_t e_exc = sign_extend(static_cast<uint16_t>(config.e_exc), kVWidth);
  const int32_t e_inh = sign_extend(static_cast<uint16_t>(config.e_inh), kVWidth);

  // Double buffer: every neuron reads the old bank, writes the new one.
  int16_t v_new[kMaxNeurons];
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
      const int pre = entry_index(e);
      const int32_t w = entry_weight(e);
      const int32_t v_pre = sign_extend(static_cast<uint16_t>(state.v[pre]), kVWidth);
      switch (entry_kind(e)) {
        case kKindExc:
          sums.exc = sat(i64{sums.exc} + i64{w} * neuron_output(config, pre, v_pre, state.on[pre] != 0), kSWidth);
          break;
        case kKindInh:
          sums.inh = sat(i64{sums.inh} + i64{w} * neuron_output(config, pre, v_pre, state.on[pre] != 0), kSWidth);
          break;
        case kKindGap:
          sums.g = sat(i64{sums.g} + w, kSWidth);
          sums.gv = sat(i64{sums.gv} + i64{w} * v_pre, kPWidth);
          break;
        default:  // reserved kind: no effect
          break;
      }
    }
    const int32_t v = sign_extend(static_cast<uint16_t>(state.v[n]), kVWidth);
    const int32_t k_leak = sign_extend(static_cast<uint16_t>(config.k_leak[n]), kKWidth);
    const int32_t e_leak = sign_extend(static_cast<uint16_t>(config.e_leak[n]), kVWidth);
    const int32_t i_ext = sign_extend(static_cast<uint16_t>(state.i_ext[n]), kVWidth);
    const int32_t s_exc = sat(round_shift(sums.exc, kKFrac), kKWidth);
    const int32_t s_inh = sat(round_shift(sums.inh, kKFrac), kKWidth);
    const int32_t g = sat(sums.g, kKWidth);
    const int32_t d_leak = sat(i64{e_leak} - v + i_ext, kVWidth);
    const int32_t d_exc = sat(i64{e_exc} - v, kVWidth);
    const int32_t d_inh = sat(i64{e_inh} - v, kVWidth);

    int32_t acc = sat(i64{k_leak} * d_leak, kPWidth);
    acc = sat(i64{acc} + i64{s_exc} * d_exc, kPWidth);
    acc = sat(i64{acc} + i64{s_inh} * d_inh, kPWidth);
    acc = sat(i64{acc} + sums.gv, kPWidth);
    acc = sat(i64{acc} - i64{g} * v, kPWidth);
    const int32_t v_next = sat(i64{v} + round_shift(acc, kKFrac), kVWidth);

    bool on = false;
    if (config.type[n] != 0) {
      const int32_t v_on = sign_extend(static_cast<uint16_t>(config.v_on[n]), kVWidth);
      const int32_t v_off = sign_extend(static_cast<uint16_t>(config.v_off[n]), kVWidth);
      on = v_next >= v_on ? true : (v_next <= v_off ? false : state.on[n] != 0);
    }
    v_new[n] = static_cast<int16_t>(v_next);
    on_new[n] = on ? 1 : 0;
  }

commit:
  for (int n = 0; n < kMaxNeurons; ++n) {
    if (n >= n_neurons) break;
    state.v[n] = v_new[n];
    state.on[n] = on_new[n];
  }

  // Muscles read the new state: theta(n) follows V(n) with no extra step.
  const int32_t alpha = sign_extend(static_cast<uint16_t>(config.muscle_alpha), kKWidth);
  const int32_t theta_max = sign_extend(static_cast<uint16_t>(config.theta_max), kKWidth);
muscles:
  for (int m = 0; m < kMaxMuscles; ++m) {
    if (m >= n_muscles) break;
    int32_t drive_sum = 0;  // S
    const int end = clamp_end(config.muscle_row_end[m]);
  muscle_entries:
    for (int k = 0; k < kMaxEntries; ++k) {
#pragma HLS PIPELINE II = 1
      if (ptr >= end) break;
      const uint32_t e = config.entry[ptr++];
      const int pre = entry_index(e);
      const int32_t v_pre = sign_extend(static_cast<uint16_t>(state.v[pre]), kVWidth);
      drive_sum = sat(i64{drive_sum} + i64{entry_weight(e)} * neuron_output(config, pre, v_pre, state.on[pre] != 0),
                      kSWidth);
    }
    const int32_t theta = sign_extend(static_cast<uint16_t>(state.theta[m]), kKWidth);
    const int32_t drive = sat(round_shift(drive_sum, kKFrac), kKWidth);
    const int32_t diff = sat(i64{drive} - theta, kKWidth);
    int32_t next = sat(i64{theta} + round_shift(i64{alpha} * diff, kKFrac), kKWidth);
    if (next < 0) next = 0;
    if (next > theta_max) next = theta_max;
    state.theta[m] = static_cast<int16_t>(next);
  }
}

}  // namespace lockworm::hls
