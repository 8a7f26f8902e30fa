#include "study/speed.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bridge/closed_loop.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"
#include "run/rig.hpp"
#include "scene/scene.hpp"
#include "study/study_files.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kBackends = {"float", "hls", "rtl"};

const std::vector<std::string> kColumns = {"case",     "backend",  "sim_s",    "wall_s",      "rtf",     "cpu_rtf",
                                           "physics_%", "engine_%", "bridge_%", "cycles/step", "cycles/s"};

struct Case {
  const char* name;
  const char* file;      // in SpeedOptions::scenes
  const char* medium;    // the medium key's replacement; nullptr: the scene's own
  const char* dt_s;      // solver.dt_s's replacement; nullptr: the scene's own
};

// Water: 1 mPa s, the liquid of the gait sweep's first load (study/gait.cpp),
// at the 1 ms physics step of scenes/swim.json: already a 2 ms step is 12 %
// off in wavelength there, and the agar scenes step at 4 ms
// (docs/performance.md).
const Case kCases[] = {
    {"agar-motor", "crawl-neural.json", nullptr, nullptr},
    {"agar-connectome", "connectome.json", nullptr, nullptr},
    {"water-connectome", "connectome.json", R"({"type": "liquid", "viscosity_pa_s": 0.001})", "0.001"},
};

SpeedRow run_case(const Case& c, const std::string& backend, const SpeedOptions& options) {
  std::vector<std::string> settings = {"run.duration_s=" + nlohmann::json(options.duration).dump()};
  if (c.medium) settings.push_back(std::string("medium=") + c.medium);
  if (c.dt_s) settings.push_back(std::string("solver.dt_s=") + c.dt_s);
  const scene::Scene scene = scene::load_scene(options.scenes / c.file, settings);
  const physics::Model model = physics::Model::worm(scene.physics);
  physics::State state = model.initial_state(scene.pose);
  physics::Stepper stepper(model);
  run::RigOptions ro;
  ro.backend = backend;
  const auto rig = run::make_neural_rig(scene, model, state, stepper, ro);
  const auto steps = std::llround(scene.run.duration / scene.neural.neural_dt);

  bridge::LoopTimes times;
  rig->loop->time_into(&times);
  SpeedRow row;
  row.case_name = c.name;
  row.backend = backend;
  const std::clock_t cpu_start = std::clock();
  const auto start = std::chrono::steady_clock::now();
  for (long long k = 0; k < steps; ++k) {
    rig->loop->advance();
    const std::uint32_t cycles = rig->backend->last_step_cycles();
    row.cycles_per_step = std::max(row.cycles_per_step, cycles);
    row.cycles += cycles;
  }
  row.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  row.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  row.sim_seconds = static_cast<double>(steps) * scene.neural.neural_dt;
  row.realtime_factor = row.wall_seconds > 0.0 ? row.sim_seconds / row.wall_seconds : 0.0;
  row.cpu_realtime_factor = row.cpu_seconds > 0.0 ? row.sim_seconds / row.cpu_seconds : 0.0;
  row.physics_seconds = times.physics_s;
  row.engine_seconds = times.engine_s;
  row.bridge_seconds = times.bridge_s;
  if (backend != "rtl") row.cycles = 0;  // hls reports the formula; nothing is simulated
  row.cycles_per_second =
      backend == "rtl" && times.engine_s > 0.0 ? static_cast<double>(row.cycles) / times.engine_s : 0.0;
  return row;
}

}  // namespace

const std::vector<std::string>& speed_columns() { return kColumns; }

std::vector<SpeedRow> run_speed(const SpeedOptions& options) {
  require_positive_duration(options.duration);
  if (options.backends.empty()) throw StudyError("--backends: empty; allowed: float, hls, rtl (comma-separated)");
  for (const std::string& b : options.backends)
    if (std::find(kBackends.begin(), kBackends.end(), b) == kBackends.end())
      throw StudyError("--backends: " + b + " is not a backend; allowed: float, hls, rtl (comma-separated)");
  for (const Case& c : kCases)
    if (!fs::is_regular_file(options.scenes / c.file))
      throw StudyError("--scenes: " + options.scenes.string() + " has no " + c.file +
                       " (the folder of the shipped scenes; default: scenes, relative to the working folder)");
  std::vector<SpeedRow> rows;
  for (const Case& c : kCases)
    for (const std::string& b : options.backends) {
      rows.push_back(run_case(c, b, options));
      if (options.on_progress) {
        const SpeedRow& r = rows.back();
        std::ostringstream line;
        line << r.case_name << " on " << r.backend << ": " << std::setprecision(3) << r.realtime_factor
             << "x real time";
        options.on_progress(line.str());
      }
    }
  return rows;
}

void print_speed(std::ostream& out, const std::vector<SpeedRow>& rows) {
  const auto pct = [](double part, double whole) { return whole > 0.0 ? 100.0 * part / whole : 0.0; };
  const int widths[] = {17, 8, 7, 8, 7, 8, 10, 9, 9, 12, 10};
  std::ostringstream header;
  for (std::size_t i = 0; i < kColumns.size(); ++i)
    header << (i ? " " : "") << std::left << std::setw(i + 1 < kColumns.size() ? widths[i] : 0) << kColumns[i];
  out << header.str() << '\n';
  for (const SpeedRow& r : rows) {
    std::ostringstream line;
    line << std::left << std::setw(widths[0]) << r.case_name << ' ' << std::setw(widths[1]) << r.backend << ' '
         << std::fixed << std::setprecision(3) << std::setw(widths[2]) << r.sim_seconds << ' '
         << std::setw(widths[3]) << r.wall_seconds << ' ' << std::setw(widths[4]) << r.realtime_factor << ' '
         << std::setw(widths[5]) << r.cpu_realtime_factor << ' ' << std::setprecision(1) << std::setw(widths[6])
         << pct(r.physics_seconds, r.wall_seconds) << ' ' << std::setw(widths[7])
         << pct(r.engine_seconds, r.wall_seconds) << ' ' << std::setw(widths[8])
         << pct(r.bridge_seconds, r.wall_seconds) << ' ' << std::setw(widths[9])
         << (r.backend == "float" ? std::string("-") : std::to_string(r.cycles_per_step)) << ' ';
    if (r.backend == "rtl")
      line << std::setprecision(3) << std::scientific << r.cycles_per_second;
    else
      line << '-';
    out << line.str() << '\n';
  }
}

}  // namespace lockworm::study
