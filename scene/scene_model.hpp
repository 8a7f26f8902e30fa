// What a scene compiles into, and nothing more: the circuit it names (minus
// its ablations), and the list of model components a run of it contains,
// which `lockworm check --explain` prints. A component the scene does not
// name is not built: no contact solve without a floor or obstacles, no drag
// term without a medium that has drag, no neural engine for the sine driver,
// no sensory channel without a stimulus that drives it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "neural/circuits.hpp"
#include "scene/scene.hpp"

namespace lockworm::scene {

// The scene's circuit with its ablations applied, keeping only the sensory
// neurons whose sense a stimulus drives. Throws SceneError naming the key
// (driver.circuit when the connectome tables are missing, driver.ablate for
// an unknown name).
neural::Circuit scene_circuit(const Scene& scene);

// Which senses the scene's stimuli drive, indexed by neural::Sense.
std::array<bool, neural::kSenseCount> driven_senses(const Scene& scene);

// One line per component, "name: detail".
std::vector<std::string> explain_scene(const Scene& scene);

}  // namespace lockworm::scene
