#include "bridge/run.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <system_error>

#include "physics/integrator.hpp"
#include "physics/model.hpp"

namespace lockworm::bridge {

namespace fs = std::filesystem;

namespace {

// Removes the temporary folder unless the run got to the end.
class StagingDir {
 public:
  explicit StagingDir(const fs::path& target) : target_(target) {
    const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
    fs::create_directories(parent);
    path_ = parent / (target.filename().string() + ".partial");
    fs::remove_all(path_);
    fs::create_directory(path_);
  }
  ~StagingDir() {
    std::error_code ignored;
    if (!committed_) fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }
  void commit() {
    if (fs::exists(target_)) fs::remove_all(target_);
    fs::rename(path_, target_);
    committed_ = true;
  }

 private:
  fs::path target_;
  fs::path path_;
  bool committed_ = false;
};

void check_output_dir(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir)) throw SceneError(dir.string() + ": --out exists and is not a folder");
  if (fs::is_empty(dir) || fs::exists(dir / "summary.json")) return;
  throw SceneError(dir.string() + ": --out is a non-empty folder that is not a lockworm output; refusing to replace it");
}

physics::MidlineFrame midline(const physics::Model& model, const physics::State& s) {
  physics::MidlineFrame f;
  f.time = s.time;
  for (const physics::Vec3& c : physics::ring_centres(model, s.x)) f.points.emplace_back(c.x(), c.y());
  return f;
}

void write_trajectory_header(std::ostream& out, int nodes) {
  out << "time_s";
  for (int i = 0; i < nodes; ++i) out << ",n" << i << "_x_m,n" << i << "_y_m,n" << i << "_z_m";
  out << '\n';
}

void write_trajectory_row(std::ostream& out, const physics::State& s) {
  out << s.time;
  for (Eigen::Index i = 0; i < s.x.size(); ++i) out << ',' << s.x[i];
  out << '\n';
}

}  // namespace

RunSummary run_scene(const Scene& scene, const fs::path& out_dir, const RunOptions& options) {
  check_output_dir(out_dir);
  const physics::Model model = physics::Model::worm(scene.physics);
  physics::State state = model.initial_state(scene.pose);
  physics::Stepper stepper(model);

  StagingDir staging(out_dir);
  std::ofstream trajectory(staging.path() / "trajectory.csv");
  trajectory << std::setprecision(9);
  write_trajectory_header(trajectory, model.node_count());
  write_trajectory_row(trajectory, state);

  std::vector<physics::MidlineFrame> frames{midline(model, state)};
  const Eigen::Vector2d heading(std::cos(scene.pose.heading), std::sin(scene.pose.heading));
  const auto steps = static_cast<std::int64_t>(std::llround(scene.run.duration / scene.physics.dt));

  RunSummary summary;
  double linear_iterations = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t k = 0; k < steps; ++k) {
    state.theta = physics::sine_theta(scene.driver, state.time);
    stepper.step(state);
    summary.max_contacts = std::max(summary.max_contacts, static_cast<int>(state.contact_nodes.size()));
    summary.max_contact_sweeps = std::max(summary.max_contact_sweeps, state.contact_sweeps);
    if (!state.contact_converged) ++summary.unconverged_contact_steps;
    linear_iterations += state.linear_iterations;
    if ((k + 1) % scene.run.trajectory_every == 0 || k + 1 == steps) {
      write_trajectory_row(trajectory, state);
      frames.push_back(midline(model, state));
      if (options.on_frame) options.on_frame(state.time);
    }
  }
  const auto stop = std::chrono::steady_clock::now();
  trajectory.close();
  if (!trajectory) throw std::runtime_error((staging.path() / "trajectory.csv").string() + ": write failed");

  summary.steps = steps;
  summary.sim_seconds = state.time;
  summary.wall_seconds = std::chrono::duration<double>(stop - start).count();
  summary.realtime_factor = summary.wall_seconds > 0 ? summary.sim_seconds / summary.wall_seconds : 0.0;
  summary.mean_linear_iterations = steps > 0 ? linear_iterations / static_cast<double>(steps) : 0.0;
  summary.gait = physics::measure_gait(frames, heading);
  summary.body_length_m = scene.physics.body.length;

  nlohmann::json j;
  j["scene"] = scene.source;
  j["sim_seconds"] = summary.sim_seconds;
  j["wall_seconds"] = summary.wall_seconds;
  j["realtime_factor"] = summary.realtime_factor;
  j["steps"] = summary.steps;
  j["distance_mm"] = 1e3 * summary.gait.distance_m;
  j["speed_mm_per_s"] = 1e3 * summary.gait.speed_m_per_s;
  j["frequency_hz"] = summary.gait.frequency_hz;
  j["wavelength_body_lengths"] = summary.gait.wavelength_body_lengths;
  j["wave_direction"] = summary.gait.wave_direction;
  j["integrator"] = physics::to_string(scene.physics.integrator);
  j["nodes"] = model.node_count();
  j["max_contacts"] = summary.max_contacts;
  j["max_contact_sweeps"] = summary.max_contact_sweeps;
  j["unconverged_contact_steps"] = summary.unconverged_contact_steps;
  j["mean_linear_iterations"] = summary.mean_linear_iterations;
  j["trajectory"] = {{"file", "trajectory.csv"}, {"every_steps", scene.run.trajectory_every},
                     {"columns", "time_s then x, y, z (m) of every node"}};
  std::ofstream(staging.path() / "summary.json") << j.dump(2) << '\n';
  std::ofstream(staging.path() / "scene.resolved.json") << scene.resolved.dump(2) << '\n';
  staging.commit();
  return summary;
}

}  // namespace lockworm::bridge
