// lockworm: the command-line program.
//   lockworm run SCENE.json --out DIR [--quiet]
//   lockworm check SCENE.json
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "bridge/run.hpp"
#include "physics/model.hpp"

namespace {

// One line, rewritten in place, only on a terminal.
class Progress {
 public:
  Progress(double total, bool enabled) : total_(total), enabled_(enabled && isatty(STDERR_FILENO)) {}
  void operator()(double t) {
    if (!enabled_) return;
    const int percent = static_cast<int>(100.0 * t / total_);
    if (percent == last_) return;
    last_ = percent;
    std::fprintf(stderr, "\r  %5.2f / %.2f s simulated  [%3d%%]", t, total_, percent);
    std::fflush(stderr);
  }
  ~Progress() {
    if (enabled_ && last_ >= 0) std::fprintf(stderr, "\n");
  }

 private:
  double total_;
  bool enabled_;
  int last_ = -1;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lockworm: C. elegans nervous system as FPGA hardware, stepped with a 3D worm body"};
  app.require_subcommand(1);

  std::string scene_file;
  std::string out_dir;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "Run a scene and write its results to a folder");
  run->add_option("scene", scene_file, "Scene file (JSON, see docs/scene.md)")->required()->check(CLI::ExistingFile);
  run->add_option("--out", out_dir, "Output folder (created; replaced if it holds an earlier lockworm run)")->required();
  run->add_flag("-q,--quiet", quiet, "No progress display");

  std::string check_file;
  CLI::App* check = app.add_subcommand("check", "Validate a scene file without running it");
  check->add_option("scene", check_file, "Scene file (JSON)")->required()->check(CLI::ExistingFile);

  CLI11_PARSE(app, argc, argv);

  try {
    if (*check) {
      const auto scene = lockworm::bridge::load_scene(check_file);
      const auto model = lockworm::physics::Model::worm(scene.physics);
      std::cout << check_file << ": ok (" << model.node_count() << " nodes, " << model.geometry().springs.size()
                << " springs, " << model.hexes().size() << " hexahedra, preset " << scene.physics.preset << ")\n";
      return 0;
    }
    const auto scene = lockworm::bridge::load_scene(scene_file);
    Progress progress(scene.run.duration, !quiet);
    lockworm::bridge::RunOptions options;
    options.on_frame = [&](double t) { progress(t); };
    const auto s = lockworm::bridge::run_scene(scene, out_dir, options);
    if (!quiet)
      std::cout << "simulated " << s.sim_seconds << " s in " << s.wall_seconds << " s (real-time factor "
                << s.realtime_factor << "): distance " << 1e3 * s.gait.distance_m << " mm, speed "
                << 1e3 * s.gait.speed_m_per_s << " mm/s, frequency " << s.gait.frequency_hz << " Hz, wavelength "
                << s.gait.wavelength_body_lengths << " body lengths\n"
                << "results: " << out_dir << "/summary.json, " << out_dir << "/trajectory.csv\n";
    return 0;
  } catch (const lockworm::bridge::SceneError& e) {
    std::cerr << "lockworm: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lockworm: error: " << e.what() << '\n';
    return 1;
  }
}
