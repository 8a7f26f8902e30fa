// The neural engine kernel in synthesisable HLS-style C++: the golden model
// of rtl/lw_engine.sv, bit for bit, and the fast `hls` backend. The
// arithmetic is specified in docs/neural-engine.md; the subset rules are in
// hls/README.md.
#pragma once

#include <cstdint>

#include "hls/lw_formats.hpp"

namespace lockworm::hls {

// Everything the host loads before the first step (the engine's memories and
// registers). Zero-initialised storage is a valid, empty engine. V and K
// words are held sign-extended in 32 bits, wide enough for every allowed
// format; the kernel reads only their low VWidth / KWidth bits, as the RTL
// stores only those.
struct EngineConfig {
  uint16_t n_neurons = 0;
  uint16_t n_muscles = 0;
  int32_t e_exc = 0;         // V: excitatory reversal potential
  int32_t e_inh = 0;         // V: inhibitory reversal potential
  int32_t muscle_alpha = 0;  // K: dt / tau of the muscle low-pass
  int32_t theta_max = 0;     // K: upper clamp of theta
  int32_t k_leak[kMaxNeurons] = {};   // K: dt * gL / C
  int32_t e_leak[kMaxNeurons] = {};   // V: leak reversal (rest) potential
  uint16_t row_end[kMaxNeurons] = {}; // end of the neuron's entries (entries are sorted by target)
  uint8_t type[kMaxNeurons] = {};     // 0 graded, 1 bistable
  int32_t v_on[kMaxNeurons] = {};     // V: bistable switch-on threshold
  int32_t v_off[kMaxNeurons] = {};    // V: bistable switch-off threshold
  int32_t sigmoid[kSigmoidSize] = {}; // K: graded output s(V) by sigmoid_index(V)
  uint32_t entry[kMaxEntries] = {};   // neuron entries, then muscle entries
  uint16_t muscle_row_end[kMaxMuscles] = {};
};

// What changes from step to step: the double-buffered neuron state seen by
// the host (V and the bistable latch), the inputs, and theta.
struct EngineState {
  int32_t v[kMaxNeurons] = {};       // V
  uint8_t on[kMaxNeurons] = {};      // bistable latch (0 for graded neurons)
  int32_t i_ext[kMaxNeurons] = {};   // V: external drive, as the depolarisation I/gL
  int32_t theta[kMaxMuscles] = {};   // K: muscle activation
};

// One neural step: every neuron from the old state (so update order does not
// matter), then every muscle from the new state. The kernel is a template on
// the fraction bits (engine_step_q<VFrac, KFrac> in hls/lw_engine.cpp);
// engine_step(config, state) is the default formats (the Vitis HLS top), and
// engine_step(formats, ...) dispatches to the instantiation of any allowed
// formats (every one is instantiated; std::invalid_argument outside the range).
void engine_step(const EngineConfig& config, EngineState& state);
void engine_step(const Formats& formats, const EngineConfig& config, EngineState& state);

// The output a neuron presents to its synapses and muscles (K).
int32_t neuron_output(const Formats& formats, const EngineConfig& config, int neuron, int32_t v, bool on);
inline int32_t neuron_output(const EngineConfig& config, int neuron, int32_t v, bool on) {
  return neuron_output(kDefaultFormats, config, neuron, v, on);
}

}  // namespace lockworm::hls
