#include "run/rig.hpp"

#include <cmath>

#include "engine/factory.hpp"
#include "scene/scene_model.hpp"

namespace lockworm::run {

std::unique_ptr<NeuralRig> make_neural_rig(const scene::Scene& scene, const physics::Model& model,
                                           physics::State& state, physics::Stepper& stepper,
                                           const RigOptions& options) {
  const scene::NeuralDriver& nd = scene.neural;
  if (!nd.enabled) throw scene::SceneError(scene.source + ": driver.type: the scene has no neural engine (sine)");
  const std::string backend = options.backend.empty() ? nd.backend : options.backend;
  auto rig = std::make_unique<NeuralRig>();
  // only the senses a stimulus drives
  rig->circuit = options.circuit ? *options.circuit : scene::scene_circuit(scene, options.senses);
  const std::optional<hls::Formats> formats = options.formats ? options.formats : nd.engine_formats;
  rig->backend = formats ? engine::make_backend(backend, rig->circuit.network, nd.neural_dt, *formats, options.rtl)
                         : engine::make_backend(backend, rig->circuit.network, nd.neural_dt, options.rtl);
  rig->rtl = engine::rtl_port(*rig->backend);
  bridge::SensoryParams sp;
  sp.stretch_gain_mV = nd.stretch_gain_mV;
  sp.command_mV = nd.command_mV;
  sp.command = nd.command;
  sp.senses = nd.senses;
  rig->encoder = std::make_unique<bridge::SensoryEncoder>(model, rig->circuit, sp);
  bridge::LoopSettings ls;
  const scene::StepRatio ratio = scene::step_ratio(scene);
  ls.physics_steps_per_neural_step = ratio.physics_per_neural;
  ls.neural_steps_per_physics_step = ratio.neural_per_physics;
  ls.muscle_gain = nd.muscle_gain;
  ls.noise_mV = scene.noise_mV;
  ls.seed = static_cast<std::uint64_t>(scene.run.seed);
  rig->loop = std::make_unique<bridge::ClosedLoop>(model, state, stepper, *rig->backend, *rig->encoder, ls,
                                                   &scene.stimuli);
  return rig;
}

}  // namespace lockworm::run
