// `lockworm bench speed` (issue 17 item 6): how fast the closed loop runs,
// per scene and backend, and where its wall time goes. Three cases: the
// motor circuit on agar (scenes/crawl-neural.json), the connectome on agar
// (scenes/connectome.json) and the connectome in water (the same scene with
// the medium a 1 mPa s liquid, at swim.json's 1 ms physics step). Each runs
// on float, hls and rtl for a short simulated time, from rest, through the
// run's own rig (run/rig.hpp) and
// without writing outputs, so what is timed is the loop alone: the physics
// steps, the engine (every call into the neural backend, host-port traffic
// included) and the bridge (sensing, encoding, the motor decoder). Figures
// are wall time on one core (and the real-time factor over CPU time beside
// it); nothing asserts them (docs/performance.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace lockworm::study {

struct SpeedOptions {
  // The folder holding crawl-neural.json and connectome.json.
  std::filesystem::path scenes = "scenes";
  double duration = 1.0;  // simulated s per run
  std::vector<std::string> backends = {"float", "hls", "rtl"};
  std::function<void(const std::string&)> on_progress;  // one line per finished run
};

struct SpeedRow {
  std::string case_name;  // "agar-motor", "agar-connectome", "water-connectome"
  std::string backend;
  double sim_seconds = 0.0;
  double wall_seconds = 0.0;  // the loop's, setup excluded
  double realtime_factor = 0.0;
  // The same over the process's CPU time: on a shared machine the wall
  // time includes waiting for a core, the CPU time does not.
  double cpu_seconds = 0.0;
  double cpu_realtime_factor = 0.0;
  double physics_seconds = 0.0, engine_seconds = 0.0, bridge_seconds = 0.0;
  std::uint32_t cycles_per_step = 0;  // rtl and hls: the engine's cycles of one neural step
  std::uint64_t cycles = 0;           // rtl: all cycles simulated
  double cycles_per_second = 0.0;     // rtl: simulated cycles per second of engine time
};

// Runs every case on every backend. Throws StudyError for a bad option
// (naming it and what is allowed), SceneError for an unreadable scene.
std::vector<SpeedRow> run_speed(const SpeedOptions& options);

// The table `lockworm bench speed` prints: a header line, then one line per
// row with the columns of speed_columns().
void print_speed(std::ostream& out, const std::vector<SpeedRow>& rows);
const std::vector<std::string>& speed_columns();

}  // namespace lockworm::study
