// A scene file (JSON) compiled into everything a run needs: the physics
// parameters, the worm's starting pose, the muscle driver and the run
// settings. Every key is checked: unknown keys, wrong types and out-of-range
// values raise SceneError naming the file and the key path. The schema is in
// docs/scene.md.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "physics/body.hpp"
#include "physics/params.hpp"
#include "physics/sine_driver.hpp"

namespace lockworm::bridge {

class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunSettings {
  double duration = 4.0;      // s of simulated time
  int trajectory_every = 10;  // record every n-th physics step
};

struct Scene {
  std::string source;  // file name, for messages
  physics::ModelParams physics;
  physics::Pose pose;
  physics::SineDriverParams driver;
  RunSettings run;
  nlohmann::json resolved;  // the scene with every default filled in
};

Scene load_scene(const std::filesystem::path& file);
// name is used in error messages in place of a file name.
Scene parse_scene(const nlohmann::json& document, const std::string& name);

}  // namespace lockworm::bridge
