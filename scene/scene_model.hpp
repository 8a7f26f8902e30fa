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
// an unknown name). `also` keeps the channels of more senses than the
// stimuli drive (a stimulus to be added while the rig runs: the Python
// module's Simulation.touch()).
neural::Circuit scene_circuit(const Scene& scene, const std::array<bool, neural::kSenseCount>& also = {});

// Which senses the scene's stimuli drive, indexed by neural::Sense.
std::array<bool, neural::kSenseCount> driven_senses(const Scene& scene);

// What `lockworm check` does, for every caller that checks a scene (the
// program, the Python module): the body model is built and, for a neural
// scene, the circuit too (its tables are found, its ablations and overrides
// name neurons it has). Returns what check prints after the file name:
// "ok (N nodes, S springs, H hexahedra, preset P)". Throws SceneError.
std::string check_scene(const Scene& scene);

// The scene changes that stand for `--network FILE` and `--duration S`,
// after the user's own `--set` settings (scene::apply_setting): the file
// from the working folder as given (a scene's own driver.network is
// relative to the scene file), the duration as exact JSON. Empty or
// non-positive: no change.
std::vector<std::string> scene_settings(std::vector<std::string> settings, const std::string& network_file,
                                        double duration_s);

// One line per component, "name: detail".
std::vector<std::string> explain_scene(const Scene& scene);

}  // namespace lockworm::scene
