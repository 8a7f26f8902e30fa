// The lockstep closed loop: body -> sensory encoder -> neural backend ->
// motor decoder -> body. Neural step n samples the body at t_n, runs the
// engine to done, and its theta is applied during the *next* neural interval
// [t_{n+1}, t_{n+2}): a fixed one-step delay, the same for every backend,
// so results never depend on how long the engine took (docs/bridge.md).
#pragma once

#include <cstdint>
#include <vector>

#include "bridge/circuits.hpp"
#include "bridge/neural_backend.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"

namespace lockworm::neural {

struct SensoryParams {
  double stretch_gain_mV = 110.0;  // drive per unit of differential strain (sensed side - other side) / 2
  double command_mV = 60.0;        // drive of the command interneurons (AVB forward, AVA backward)
  double touch_gain_mV_per_uN = 20.0;
  int command = 1;                 // +1 forward (AVB), -1 backward (AVA), 0 none
};

// Body state -> drive per neuron (mV, as I/gL).
class SensoryEncoder {
 public:
  SensoryEncoder(const physics::Model& model, const Circuit& circuit, const SensoryParams& params);
  // Mean strain (l / l0 - 1) of the dorsal and ventral muscle springs of
  // each segment, head first.
  void segment_strain(const physics::State& state, std::vector<double>& dorsal, std::vector<double>& ventral) const;
  // touch_uN: external touch force on the anterior and posterior body (uN).
  void encode(const physics::State& state, double touch_anterior_uN, double touch_posterior_uN,
              std::vector<double>& drive) const;

 private:
  const physics::Model& model_;
  const Circuit& circuit_;
  SensoryParams params_;
  int segments_ = 0;
  std::vector<std::vector<int>> fields_;  // segments of each proprioceptor's field
};

struct LoopSettings {
  int physics_steps_per_neural_step = 1;
  double muscle_gain = 2000.0;  // physics theta per unit of engine theta (the decoder's one gain)
};

// The loop's own state between two neural steps (the engine's and the
// body's are saved by their owners).
struct LoopSnapshot {
  physics::VecX applied;  // theta of the interval just run
  physics::VecX next;     // theta of the coming interval (the one-step delay)
  int64_t steps = 0;
  double touch_anterior_uN = 0.0;
  double touch_posterior_uN = 0.0;
  std::vector<std::pair<int, double>> impulses;  // pending one-step drives
};

class ClosedLoop {
 public:
  ClosedLoop(const physics::Model& model, physics::State& state, physics::Stepper& stepper, NeuralBackend& backend,
             const SensoryEncoder& encoder, const LoopSettings& settings);

  // Extra drive added to one neuron's encoded input at the next neural step
  // only (stimuli, and the latency tests).
  void add_impulse(int neuron, double mV);
  // External touch force on the anterior and posterior body (uN), sensed
  // from the next neural step on until changed.
  void set_touch(double anterior_uN, double posterior_uN) {
    touch_anterior_uN_ = anterior_uN;
    touch_posterior_uN_ = posterior_uN;
  }
  // One neural step and the physics steps of its interval.
  void advance();

  LoopSnapshot snapshot() const {
    return {applied_, next_, steps_, touch_anterior_uN_, touch_posterior_uN_, impulses_};
  }
  // Throws std::invalid_argument when theta has the wrong size.
  void restore(const LoopSnapshot& snapshot);

  int64_t neural_steps() const { return steps_; }
  const physics::VecX& applied_theta() const { return applied_; }  // physics theta during the last interval
  const std::vector<double>& drive() const { return drive_; }

 private:
  const physics::Model& model_;
  physics::State& state_;
  physics::Stepper& stepper_;
  NeuralBackend& backend_;
  const SensoryEncoder& encoder_;
  LoopSettings settings_;
  std::vector<double> drive_;
  std::vector<std::pair<int, double>> impulses_;
  physics::VecX applied_;
  physics::VecX next_;
  int64_t steps_ = 0;
  double touch_anterior_uN_ = 0.0;
  double touch_posterior_uN_ = 0.0;
};

}  // namespace lockworm::neural
