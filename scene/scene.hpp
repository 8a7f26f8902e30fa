// A scene file (JSON) compiled into everything a run needs: the physics
// parameters, the worm's starting pose, the muscle driver and the run
// settings. Every key is checked: unknown keys, wrong types and out-of-range
// values raise SceneError naming the file and the key path. The schema is in
// docs/scene.md.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "neural/circuits.hpp"
#include "stimuli/stimulus.hpp"
#include "hls/lw_formats.hpp"
#include "physics/body.hpp"
#include "physics/params.hpp"
#include "physics/sine_driver.hpp"
#include "scene/reader.hpp"

namespace lockworm::scene {


struct RunSettings {
  double duration = 4.0;      // s of simulated time
  int trajectory_every = 10;  // record every n-th physics step
  int seed = 0;               // of the neurons' noise, the only random numbers a run uses
  std::string format = "csv";  // of the tables: csv (a file each) or hdf5 (one run.h5)
};

// driver.type "neural": a circuit on a neural backend, in closed loop.
// The muscle springs' damping of a neural scene that does not set
// worm.muscle_spring.damping (docs/locomotion.md): the body's viscoelastic
// time, of the order of Sznitman et al. 2010's tissue viscosity over Young's
// modulus (860 Pa s / 3.8 kPa ~ 0.2 s), which the proprioceptive rhythm
// needs. On the seed's 1e-3 kg/s, when the B-type latches switch on (step
// 23 of tests/cli/neural-short.json) the muscles snap the body into the
// springs' stiff branch within one 1 ms step, the linearised implicit step
// gains energy and the guard stops the run at step 24; 0.01 kg/s is the
// least that runs.
inline constexpr double kNeuralMuscleDamping = 0.1;  // kg/s

struct NeuralDriver {
  bool enabled = false;
  std::string circuit = "motor-circuit";  // motor-circuit | connectome | network-file (driver.network)
  // driver.network, relative to the scene file's folder: a lockworm network
  // file (scene/network_file.hpp) instead of a shipped circuit.
  std::optional<std::filesystem::path> network;
  std::string backend = "rtl";            // rtl | hls | float
  // driver.engine_formats: the fixed-point fraction bits of V and K; unset
  // means the defaults (V Q7.8 / K Q1.14). Any allowed setting on hls; rtl
  // only at the defaults; never on float.
  std::optional<hls::Formats> engine_formats;
  int command = 1;                        // +1 forward (AVB), -1 backward (AVA), 0 none
  // s: a whole multiple of solver.dt_s (several physics steps per neural
  // step), or a whole fraction of it (several neural steps per physics step)
  double neural_dt = 1e-3;
  double muscle_gain = 2000.0;            // physics theta per unit engine theta
  double stretch_gain_mV = 250.0;         // the motor circuit's tuned proprioceptive gain (docs/locomotion.md)
  double command_mV = 60.0;
  neural::SenseGains senses;             // driver.senses
  double fpga_clock_hz = 24e6;            // the iCE40 target's clock
  bool require_realtime_hardware = false; // a missed deadline is an error, not a warning
  std::int64_t fault_hang_at_step = 0;    // fault injection (tests): the engine hangs at this step; 0 = never
  std::vector<std::string> ablate;        // neurons or classes removed from the circuit
  // driver.connectome_dir, relative to the scene file's folder; unset: the
  // other places neural/connectome_tables.hpp looks in.
  std::optional<std::filesystem::path> connectome_dir;
};

struct Scene {
  std::string source;  // file name, for messages
  physics::ModelParams physics;
  physics::Pose pose;
  physics::SineDriverParams driver;
  NeuralDriver neural;
  RunSettings run;
  stimuli::StimulusList stimuli;  // stimuli[], in scene order, each of a registered kind
  std::vector<neural::NeuronOverride> neuron_overrides;  // neurons.overrides
  double noise_mV = 0.0;                                  // neurons.noise_mV
  nlohmann::json resolved;  // the scene with every default filled in
};

Scene load_scene(const std::filesystem::path& file);

// How a neural scene's steps interleave (driver.neural_dt_s against
// solver.dt_s): one of the two counts is 1.
struct StepRatio {
  int physics_per_neural = 1;
  int neural_per_physics = 1;
};
StepRatio step_ratio(const Scene& scene);
// The scene file's JSON document, unchecked (SceneError naming the file when
// it cannot be read or is not JSON).
nlohmann::json read_scene_document(const std::filesystem::path& file);
// The same with command-line changes applied to the document before it is
// checked (so they are checked like the file, and recorded in the resolved
// scene): each "key.path=value" sets one key, creating objects on the way
// (an array element by its index: stimuli.0.time_s); the value is JSON, and
// a bare word is taken as a string. A malformed setting is a SceneError
// naming it.
Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& settings);
void apply_setting(nlohmann::json& document, const std::string& assignment);
// The JSON document of a scene file (or a sweep file, sweep/): a SceneError
// naming the file when it cannot be opened or is not JSON.
nlohmann::json read_scene_document(const std::filesystem::path& file);
// name is used in error messages in place of a file name.
Scene parse_scene(const nlohmann::json& document, const std::string& name);

}  // namespace lockworm::scene
