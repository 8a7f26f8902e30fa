// lockworm sweep: many runs of one scene, each with its own overrides and
// seed (a grid or a list, docs/sweep.md), run as separate `lockworm run`
// processes on the local cores and, under mpirun, shared across the ranks;
// one table of every run's summary at the end.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lockworm::sweep {

// One run of a sweep: its id (the folder DIR/runs/<id>) and the scene
// changes that make it, as `lockworm run --set` takes them.
struct SweepRun {
  std::string id;
  // key path -> value, for the table's override columns (the `set` keys,
  // common to every run, are not among them).
  std::vector<std::pair<std::string, nlohmann::json>> overrides;
  std::optional<int> seed;  // run.seed, when the sweep names seeds
  // Every change, in the order applied: duration_s, set, the overrides,
  // the seed (a later one wins).
  std::vector<std::string> settings;
};

struct Sweep {
  std::string source;                      // the sweep file, for messages
  std::filesystem::path scene;             // the base scene, as the runs are given it
  std::vector<std::string> override_keys;  // the table's override columns, in order
  std::vector<SweepRun> runs;              // in run order: the table's rows
  nlohmann::json resolved;                 // the sweep as read, every run listed (DIR/sweep.resolved.json)
};

// Reads and checks a sweep file (docs/sweep.md) with the scene files' JSON
// reader: a bad file is a scene::SceneError naming the file, the key and what
// is allowed. The runs' scenes are not checked here: a bad override value
// fails that run only.
Sweep load_sweep(const std::filesystem::path& file);

struct SweepOptions {
  std::filesystem::path out_dir;
  std::filesystem::path program;  // the lockworm binary each run is started with
  int jobs = 0;                   // runs at once per process (0: the cores available; 1 per rank under mpirun)
  bool keep_summary_only = false; // --keep summary: a finished run's folder keeps summary.json and scene.resolved.json
  std::function<bool()> stop_requested;          // SIGINT/SIGTERM: start no more runs, stop those under way
  std::function<void(const std::string&)> on_progress;  // a line per finished run (rank 0 locally)
};

struct SweepResult {
  int runs = 0;
  int ran = 0;      // processes started by this sweep
  int resumed = 0;  // finished by an earlier sweep into the same folder, skipped
  int failed = 0;
  bool interrupted = false;
  int rank = 0;     // of this process under mpirun (0 otherwise)
  int ranks = 1;
};

// Runs the sweep into out_dir (DIR/runs/<id>/ per run, DIR/sweep.csv,
// DIR/sweep-timing.csv, DIR/sweep.resolved.json), skipping the runs DIR
// already holds finished with the same resolved scene. Under mpirun (and a
// build with MPI) the runs are shared round-robin by index across the ranks
// and rank 0 writes the tables. Every rank returns the same counts.
SweepResult run_sweep(const Sweep& sweep, const SweepOptions& options);

}  // namespace lockworm::sweep
