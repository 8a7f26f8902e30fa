// The run loop of a scene and its output files. For now the driver is the
// seed's neuron-free sine driver; neural backends plug in here later.
#pragma once

#include <filesystem>
#include <functional>

#include "bridge/scene.hpp"
#include "physics/gait.hpp"

namespace lockworm::bridge {

struct RunSummary {
  double sim_seconds = 0.0;
  double wall_seconds = 0.0;
  double realtime_factor = 0.0;  // simulated seconds per wall-clock second
  std::int64_t steps = 0;
  physics::GaitMetrics gait;
  double body_length_m = 0.0;
  int max_contacts = 0;
  int max_contact_sweeps = 0;
  std::int64_t unconverged_contact_steps = 0;
  double mean_linear_iterations = 0.0;
};

struct RunOptions {
  // Called every recorded frame with the simulated time (progress display).
  std::function<void(double)> on_frame;
};

// Runs the scene and writes DIR/summary.json, DIR/trajectory.csv and
// DIR/scene.resolved.json. Everything is written into a temporary sibling
// folder that replaces DIR only when the run succeeded, so a failed run leaves
// no half-written DIR. DIR may already exist only if empty or a previous
// lockworm output (it has a summary.json).
RunSummary run_scene(const Scene& scene, const std::filesystem::path& out_dir, const RunOptions& options = {});

}  // namespace lockworm::bridge
