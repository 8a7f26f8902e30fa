// The sensory encoder: the one place where the body's state and what the
// stimuli expose the worm to become drive per neuron. It owns every sense:
// proprioception (muscle stretch on the proprioceptors' receptive fields),
// the command drive, and each sensory neuron's transduction with its gain and
// its adaptation state (ASE's and AFD's adapted levels). Each sense is one
// row of the table in sensory_encoder.cpp (docs/bridge.md).
#pragma once

#include <array>
#include <vector>

#include "neural/circuits.hpp"
#include "physics/model.hpp"
#include "stimuli/stimulus.hpp"

namespace lockworm::bridge {

struct SensoryParams {
  // Drive per unit of differential strain (sensed side - other side) / 2;
  // a proprioceptor's own gain_mV replaces it for that receptor.
  double stretch_gain_mV = 110.0;
  double command_mV = 60.0;        // drive of the command interneurons (AVB forward, AVA backward)
  neural::SenseGains senses;
  int command = 1;                 // +1 forward (AVB), -1 backward (AVA), 0 none
};

// The magnitude each sense receives at one neural step, in its own unit
// (uN for touch, mM for chemicals, K for warmth), indexed by neural::Sense.
using SenseLevels = std::array<double, neural::kSenseCount>;
inline double& level(SenseLevels& l, neural::Sense s) { return l[static_cast<std::size_t>(s)]; }
inline double level(const SenseLevels& l, neural::Sense s) { return l[static_cast<std::size_t>(s)]; }

// The encoder's state between two samples: ASE and AFD report the change
// from a level that follows the stimulus with a first-order lag (tau
// `adaptation_tau_s`), i.e. its rate of change over about tau, the temporal
// comparison behind the pirouette strategy and thermotaxis.
// The gentle touch neurons' habituation: the fraction of their full
// response they give (1 unhabituated), and whether they were being touched
// at the last sample (a touch ends at a sample without force after one with).
struct Adaptation {
  double attractant_mM = 0.0;  // ASE's adapted level
  double temperature_C = 0.0;  // AFD's
  bool started = false;        // set at the first sample: no step change then
  double touch_anterior = 1.0;   // ALM, AVM
  double touch_posterior = 1.0;  // PLM, PVM
  bool touched_anterior = false;
  bool touched_posterior = false;
};

class SensoryEncoder {
 public:
  SensoryEncoder(const physics::Model& model, const neural::Circuit& circuit, const SensoryParams& params);
  // Mean strain (l / l0 - 1) of the dorsal and ventral muscle springs of
  // each segment, head first.
  void segment_strain(const physics::State& state, std::vector<double>& dorsal, std::vector<double>& ventral) const;
  // The sense levels of one sample of `dt` seconds; the adapting senses then
  // follow the exposure by one step of their lag.
  SenseLevels sense(const stimuli::Exposure& exposure, double dt);
  // Body state and sense levels -> drive per neuron (mV, as I/gL).
  void encode(const physics::State& state, const SenseLevels& senses, std::vector<double>& drive) const;
  // mV per unit of each sense's level.
  double gain(neural::Sense sense) const;
  const SensoryParams& params() const { return params_; }
  const Adaptation& adaptation() const { return adaptation_; }
  void restore(const Adaptation& a) { adaptation_ = a; }

 private:
  const physics::Model& model_;
  const neural::Circuit& circuit_;
  SensoryParams params_;
  int segments_ = 0;
  std::vector<std::vector<int>> fields_;  // segments of each proprioceptor's field
  Adaptation adaptation_;
};

}  // namespace lockworm::bridge
