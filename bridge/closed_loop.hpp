// The lockstep closed loop: body -> sensory encoder -> neural backend ->
// motor decoder -> body. Neural step n samples the body at t_n, runs the
// engine to done, and its theta is applied during the *next* neural interval
// [t_{n+1}, t_{n+2}): a fixed one-step delay, the same for every backend,
// so results never depend on how long the engine took (docs/bridge.md).
#pragma once

#include <cstdint>
#include <vector>

#include <array>

#include "neural/circuits.hpp"
#include "stimuli/environment.hpp"
#include "engine/backend.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"

namespace lockworm::bridge {

struct SensoryParams {
  double stretch_gain_mV = 110.0;  // drive per unit of differential strain (sensed side - other side) / 2
  double command_mV = 60.0;        // drive of the command interneurons (AVB forward, AVA backward)
  neural::SenseGains senses;
  int command = 1;                 // +1 forward (AVB), -1 backward (AVA), 0 none
};

// The magnitude each sense receives at one neural step, in its own unit
// (uN for touch, mM for chemicals, K for warmth), indexed by neural::Sense.
using SenseLevels = std::array<double, neural::kSenseCount>;
inline double& level(SenseLevels& l, neural::Sense s) { return l[static_cast<std::size_t>(s)]; }
inline double level(const SenseLevels& l, neural::Sense s) { return l[static_cast<std::size_t>(s)]; }

// Body state and sense levels -> drive per neuron (mV, as I/gL).
class SensoryEncoder {
 public:
  SensoryEncoder(const physics::Model& model, const neural::Circuit& circuit, const SensoryParams& params);
  // Mean strain (l / l0 - 1) of the dorsal and ventral muscle springs of
  // each segment, head first.
  void segment_strain(const physics::State& state, std::vector<double>& dorsal, std::vector<double>& ventral) const;
  void encode(const physics::State& state, const SenseLevels& senses, std::vector<double>& drive) const;
  // mV per unit of each sense's level.
  double gain(neural::Sense sense) const;
  const SensoryParams& params() const { return params_; }

 private:
  const physics::Model& model_;
  const neural::Circuit& circuit_;
  SensoryParams params_;
  int segments_ = 0;
  std::vector<std::vector<int>> fields_;  // segments of each proprioceptor's field
};

struct LoopSettings {
  int physics_steps_per_neural_step = 1;
  double muscle_gain = 2000.0;  // physics theta per unit of engine theta (the decoder's one gain)
  // Gaussian noise added to every neuron's drive, independent per neuron
  // and step: a counter-based function of (seed, step, neuron), so a run
  // and a resumed run draw the same numbers without any generator state.
  double noise_mV = 0.0;
  std::uint64_t seed = 0;
};

// The standard normal number of (seed, step, neuron) (Box-Muller on two
// splitmix64 outputs).
double noise_sample(std::uint64_t seed, std::uint64_t step, std::uint64_t neuron);

// The loop's own state between two neural steps (the engine's and the
// body's are saved by their owners).
struct LoopSnapshot {
  physics::VecX applied;  // theta of the interval just run
  physics::VecX next;     // theta of the coming interval (the one-step delay)
  int64_t steps = 0;
  stimuli::Mechanical mechanical;
  double attractant_adapted_mM = 0.0;  // ASE's adapted level
  double temperature_adapted_C = 0.0;  // AFD's
  bool adapted = false;                // set at the first sample
  std::vector<std::pair<int, double>> impulses;  // pending one-step drives
};

class ClosedLoop {
 public:
  // environment: what the nose samples (nullptr: nothing).
  ClosedLoop(const physics::Model& model, physics::State& state, physics::Stepper& stepper, engine::NeuralBackend& backend,
             const SensoryEncoder& encoder, const LoopSettings& settings, const stimuli::Environment* environment = nullptr);

  // Extra drive added to one neuron's encoded input at the next neural step
  // only (stimuli, and the latency tests).
  void add_impulse(int neuron, double mV);
  // External mechanical stimuli, sensed from the next neural step on until
  // changed.
  void set_mechanical(const stimuli::Mechanical& m) { mechanical_ = m; }
  // The levels of the last neural step (what each sense received).
  const SenseLevels& senses() const { return senses_; }
  // One neural step and the physics steps of its interval.
  void advance();

  LoopSnapshot snapshot() const {
    return {applied_, next_, steps_, mechanical_, attractant_adapted_mM_, temperature_adapted_C_, adapted_, impulses_};
  }
  // Throws std::invalid_argument when theta has the wrong size.
  void restore(const LoopSnapshot& snapshot);

  int64_t neural_steps() const { return steps_; }
  const physics::VecX& applied_theta() const { return applied_; }  // physics theta during the last interval
  const std::vector<double>& drive() const { return drive_; }

 private:
  void sample_senses();
  const physics::Model& model_;
  physics::State& state_;
  physics::Stepper& stepper_;
  engine::NeuralBackend& backend_;
  const SensoryEncoder& encoder_;
  LoopSettings settings_;
  std::vector<double> drive_;
  std::vector<std::pair<int, double>> impulses_;
  physics::VecX applied_;
  physics::VecX next_;
  int64_t steps_ = 0;
  const stimuli::Environment* environment_ = nullptr;
  stimuli::Mechanical mechanical_;
  double attractant_adapted_mM_ = 0.0;
  double temperature_adapted_C_ = 0.0;
  bool adapted_ = false;
  SenseLevels senses_{};
};

}  // namespace lockworm::bridge
