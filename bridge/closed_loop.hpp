// The lockstep closed loop: body -> sensory encoder -> neural backend ->
// motor decoder -> body. Neural step n samples the body and the stimuli at
// t_n, runs the engine to done, and its theta is applied during the *next*
// neural interval [t_{n+1}, t_{n+2}): a fixed one-step delay, the same for
// every backend, so results never depend on how long the engine took
// (docs/bridge.md). A neural interval spans one or more physics steps; or a
// physics step spans several neural intervals, and then takes their mean
// theta, after the last of them.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "bridge/sensory_encoder.hpp"
#include "engine/backend.hpp"
#include "neural/circuits.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"
#include "stimuli/stimulus.hpp"

namespace lockworm::bridge {

struct LoopSettings {
  int physics_steps_per_neural_step = 1;
  double muscle_gain = 2000.0;  // physics theta per unit of engine theta (the motor decoder's one gain)
  // Gaussian noise added to every neuron's drive, independent per neuron
  // and step: a counter-based function of (seed, step, neuron), so a run
  // and a resumed run draw the same numbers without any generator state.
  double noise_mV = 0.0;
  std::uint64_t seed = 0;
  // Several neural steps per physics step (one of this and
  // physics_steps_per_neural_step is 1; scene::step_ratio).
  int neural_steps_per_physics_step = 1;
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
  Adaptation adaptation;                         // the sensory encoder's
  std::vector<std::pair<int, double>> impulses;  // pending one-step drives
  // Several neural steps per physics step: the theta of the intervals of
  // the physics step under way, summed (empty at a physics step's start).
  physics::VecX interval_theta;
};

// Wall time of each part of advance(), summed while a LoopTimes is attached
// (lockworm bench speed, study/speed.hpp). The loop only adds to it; nothing
// it computes depends on it.
struct LoopTimes {
  double bridge_s = 0.0;   // stimuli, sensing, encoding, noise, the motor decoder
  double engine_s = 0.0;   // the backend's calls: the drives written and the step
  double physics_s = 0.0;  // the physics steps of the interval
};

class ClosedLoop {
 public:
  // stimuli: what the worm is exposed to (nullptr: nothing). The encoder's
  // adaptation state is the loop's to advance and to save.
  ClosedLoop(const physics::Model& model, physics::State& state, physics::Stepper& stepper,
             engine::NeuralBackend& backend, SensoryEncoder& encoder, const LoopSettings& settings,
             const stimuli::StimulusList* stimuli = nullptr);

  // Extra drive added to one neuron's encoded input at the next neural step
  // only (the latency tests).
  void add_impulse(int neuron, double mV);
  // The levels of the last neural step (what each sense received).
  const SenseLevels& senses() const { return senses_; }
  // One neural step and the physics steps of its interval (or, with
  // several neural steps per physics step, the physics step it completes).
  void advance();
  // Adds each advance()'s wall times to `times` (nullptr: stop timing).
  void time_into(LoopTimes* times) { times_ = times; }

  LoopSnapshot snapshot() const {
    const bool mid_step = steps_ % settings_.neural_steps_per_physics_step != 0;
    return {applied_, next_, steps_, encoder_.adaptation(), impulses_, mid_step ? interval_theta_ : physics::VecX()};
  }
  // Throws std::invalid_argument when theta has the wrong size.
  void restore(const LoopSnapshot& snapshot);

  int64_t neural_steps() const { return steps_; }
  double neural_dt() const {
    return settings_.physics_steps_per_neural_step * model_.params().dt / settings_.neural_steps_per_physics_step;
  }
  const physics::VecX& applied_theta() const { return applied_; }  // physics theta during the last interval
  // The time of the next neural step: the body's, plus the neural intervals
  // already run of the physics step under way.
  double neural_time() const {
    return state_.time + static_cast<double>(steps_ % settings_.neural_steps_per_physics_step) * neural_dt();
  }
  const std::vector<double>& drive() const { return drive_; }

 private:
  const physics::Model& model_;
  physics::State& state_;
  physics::Stepper& stepper_;
  engine::NeuralBackend& backend_;
  SensoryEncoder& encoder_;
  LoopSettings settings_;
  const stimuli::StimulusList* stimuli_ = nullptr;
  std::vector<double> drive_;
  std::vector<std::pair<int, double>> impulses_;
  physics::VecX applied_;
  physics::VecX next_;
  physics::VecX interval_theta_;  // the sum of LoopSnapshot::interval_theta, kept allocated
  int64_t steps_ = 0;
  SenseLevels senses_{};
  LoopTimes* times_ = nullptr;
};

}  // namespace lockworm::bridge
