// The run loop of a scene and its output files: the sine driver or a
// circuit on a neural backend in closed loop with the body, checkpoints,
// and resuming from one.
#pragma once

#include <filesystem>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

#include "scene/scene.hpp"
#include "analysis/gait.hpp"

namespace lockworm::run {

struct RunSummary {
  double sim_seconds = 0.0;
  double wall_seconds = 0.0;
  double realtime_factor = 0.0;  // simulated seconds per wall-clock second
  std::int64_t steps = 0;
  analysis::GaitMetrics gait;
  double body_length_m = 0.0;
  int max_contacts = 0;
  int max_contact_sweeps = 0;
  std::int64_t unconverged_contact_steps = 0;
  double worst_contact_residual = 0.0;  // largest complementarity residual of a step's contact solve
  double mean_linear_iterations = 0.0;
  // Neural driver only.
  std::string backend;
  std::string circuit;
  std::int64_t neural_steps = 0;
  std::uint32_t cycles_per_step = 0;     // engine cycles of one neural step (constant per circuit)
  std::uint64_t engine_cycles = 0;       // all engine cycles of the run (rtl: simulated)
  double deadline_slack_ns = 0.0;        // worst neural dt - cycles / FPGA clock
  std::int64_t saturations = 0;          // sensory inputs clipped to the V format
};

struct RunOptions {
  // Called every recorded frame with the simulated time (progress display).
  std::function<void(double)> on_frame;
  // Called every status_every simulated seconds (and at the end) with the
  // simulated time and the body's total energy (kinetic, springs, muscles,
  // FEM, gravity; J): what a soak watches (lockworm run --status-log).
  std::function<void(double time, double energy_J)> on_status;
  double status_every = 60.0;
  std::string backend;        // overrides driver.backend when not empty
  std::string trace_fst;      // rtl backend: FST waveform of the engine
  double trace_from = 0.0;    // simulated-time window of the waveform (s)
  double trace_to = 1e300;
  std::function<void(const std::string&)> on_warning;
  // Called with the staging folder once every output file is complete and
  // before it is renamed to DIR (the browser report is written here), so a
  // failure in it leaves no DIR behind either.
  std::function<void(const std::filesystem::path&)> before_commit;
  // Simulated seconds between checkpoints (0: none). Each one replaces
  // checkpoint_path(DIR) atomically; a completed run removes it. Such a run
  // stages its outputs in checkpoint_outputs_path(DIR), which stays when the
  // run stops after a checkpoint (the checkpoint needs it).
  double checkpoint_every = 0.0;
  // Called after each checkpoint is written (the tests stop a run here).
  std::function<void(const std::filesystem::path&)> on_checkpoint;
  // Asked after every step; true stops the run (the CLI's SIGINT and
  // SIGTERM): with checkpoints on, a checkpoint of the step it stopped at is
  // written first; then RunInterrupted is thrown and, without a checkpoint,
  // nothing of the run is left.
  std::function<bool()> stop_requested;
};

// A run stopped by stop_requested before its end. checkpoint is the
// checkpoint written at that step (resume continues from it), or empty when
// checkpoints were off.
class RunInterrupted : public std::runtime_error {
 public:
  RunInterrupted(const std::string& what, std::filesystem::path checkpoint, double sim_seconds)
      : std::runtime_error(what), checkpoint(std::move(checkpoint)), sim_seconds(sim_seconds) {}
  std::filesystem::path checkpoint;
  double sim_seconds;
};

// Runs the scene and writes DIR/summary.json, DIR/trajectory.csv and
// DIR/scene.resolved.json (and the neural and stimulus tables). The tables
// are written row by row, as the run goes, into a staging folder beside DIR
// (DIR.partial) that replaces DIR only when the run succeeded, so a failed
// run leaves no half-written DIR. DIR may already exist only if empty or a
// previous lockworm output (it has a summary.json).
RunSummary run_scene(const scene::Scene& scene, const std::filesystem::path& out_dir, const RunOptions& options = {});

// Continues the run a checkpoint holds to its end and writes its outputs to
// out_dir, byte-identical to those of the uninterrupted run. The scene, the
// backend and the checkpoint interval come from the checkpoint (options may
// change the interval; backend and trace must be empty). It goes on in the
// staging folder the checkpoint names, each output cut back to where the
// checkpoint left it. A bad checkpoint, or a staging folder that lost part
// of an output, is a CheckpointError (run/checkpoint.hpp) naming the file.
RunSummary resume_run(const std::filesystem::path& checkpoint, const std::filesystem::path& out_dir,
                      const RunOptions& options = {});

}  // namespace lockworm::run
