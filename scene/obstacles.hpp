// The scene's `obstacles` array (docs/scene.md): pillars and walls in the
// floor plane, read into physics::Obstacle with the same checks and messages
// as every other scene key (file and key path, what is allowed).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "physics/body.hpp"
#include "physics/obstacles.hpp"
#include "physics/params.hpp"
#include "scene/reader.hpp"

namespace lockworm::scene {

// value: the top-level "obstacles" entry, nullptr when the scene has none.
// resolved: set to the array with every default filled in. file names the
// scene in SceneError messages.
std::vector<physics::Obstacle> parse_obstacles(const nlohmann::json* value, const std::string& file,
                                               nlohmann::json& resolved);

// SceneError naming the first obstacle that a node of the worm's starting
// pose lies inside (a body starting inside a pillar would be pushed out with
// an arbitrary impulse on the first step).
void check_start_clear_of_obstacles(const physics::ModelParams& params, const physics::Pose& pose,
                                    const std::string& file);

// `lockworm check --explain`: one "pillars: ..." and one "walls: ..." line.
std::vector<std::string> explain_obstacles(const physics::ModelParams& params);

}  // namespace lockworm::scene
