// The neural side of a scene, wired in one place: the circuit the scene
// names (minus ablations, with only the senses its stimuli drive) on its
// backend, the sensory encoder and the closed loop around a body that the
// caller owns. The run, the speed/accuracy study and the benchmarks all
// build it here, so that every setting of the scene (gains, noise, seed,
// formats, stimuli) reaches each of them the same way.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "bridge/closed_loop.hpp"
#include "engine/backend.hpp"
#include "engine/rtl_host_port.hpp"
#include "hls/lw_formats.hpp"
#include "neural/circuits.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"
#include "scene/scene.hpp"

namespace lockworm::run {

struct RigOptions {
  std::string backend;                  // rtl | hls | float; empty: the scene's driver.backend
  std::optional<hls::Formats> formats;  // engine word widths; unset: the scene's driver.engine_formats
  engine::RtlOptions rtl;               // the rtl backend's waveform
  // The circuit to run instead of the one the scene builds: a resumed run's,
  // kept in its checkpoint, so that it goes on with the network it started
  // with even when the network file or the connectome tables have changed.
  std::optional<neural::Circuit> circuit;
  // Senses that get a sensory channel although no stimulus of the scene
  // drives them, for stimuli added while the rig runs (scene_circuit()).
  std::array<bool, neural::kSenseCount> senses{};
};

struct NeuralRig {
  neural::Circuit circuit;
  std::unique_ptr<engine::NeuralBackend> backend;
  engine::RtlHostPort* rtl = nullptr;  // when the backend is the RTL
  std::unique_ptr<bridge::SensoryEncoder> encoder;
  std::unique_ptr<bridge::ClosedLoop> loop;
};

// The scene must have a neural driver; model, state and stepper must outlive
// the rig. Errors are scene::SceneError naming the scene.
std::unique_ptr<NeuralRig> make_neural_rig(const scene::Scene& scene, const physics::Model& model,
                                           physics::State& state, physics::Stepper& stepper,
                                           const RigOptions& options = {});

}  // namespace lockworm::run
