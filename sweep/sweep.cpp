#include "sweep/sweep.hpp"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <sched.h>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "run/atomic_file.hpp"
#include "scene/scene.hpp"
#include "sweep/table.hpp"
#include "sweep/world.hpp"

extern char** environ;

namespace lockworm::sweep {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The summary.json figures the table has, in its column order: what a run
// measured, each the same for the same scene and seed (DESIGN.md). Wall
// time and the real-time factor are not: they go to sweep-timing.csv.
const std::vector<std::string> kFigures = {
    "speed_mm_per_s", "distance_mm", "displacement_mm", "frequency_hz", "wavelength_body_lengths",
    "wave_direction", "sim_seconds", "steps", "max_contacts", "unconverged_contact_steps",
    "worst_contact_residual", "mean_linear_iterations", "backend", "circuit", "neuron_count",
    "neural_steps", "saturations", "deadline_slack_ns"};

// One run's result, as a rank reports it to rank 0.
struct Outcome {
  bool ok = false;
  std::string error;
  json summary;           // summary.json of a finished run
  json seed;              // the run's resolved run.seed (null when its scene did not load)
  bool resumed = false;   // finished by an earlier sweep
  double wall_s = -1.0;   // of the process, start to exit (-1: not run here)
  int rank = 0;
  std::string host;
};

json to_json(const Outcome& o) {
  return {{"ok", o.ok}, {"error", o.error}, {"summary", o.summary}, {"seed", o.seed},
          {"resumed", o.resumed}, {"wall_s", o.wall_s}, {"rank", o.rank}, {"host", o.host}};
}

Outcome from_json(const json& j) {
  Outcome o;
  o.ok = j.at("ok");
  o.error = j.at("error");
  o.summary = j.at("summary");
  o.seed = j.at("seed");
  o.resumed = j.at("resumed");
  o.wall_s = j.at("wall_s");
  o.rank = j.at("rank");
  o.host = j.at("host");
  return o;
}

std::optional<json> read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Why a run's process failed, from what it wrote to its log: its error
// lines (without the program's prefix), else its last line.
std::string failure_text(const fs::path& log, int status) {
  std::istringstream lines(read_text(log));
  std::string line, last, errors;
  const std::string prefix = "lockworm: error: ";
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.starts_with(prefix)) errors += (errors.empty() ? "" : "; ") + line.substr(prefix.size());
  }
  std::string how = WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
                                              strsignal(WTERMSIG(status)) + ")"
                                        : "exit code " + std::to_string(WEXITSTATUS(status));
  return (errors.empty() ? last.empty() ? how : last + " (" + how + ")" : errors);
}

// A folder DIR may be: absent, empty, or an earlier sweep's.
void check_sweep_dir(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir)) throw scene::SceneError(dir.string() + ": --out exists and is not a folder");
  if (fs::is_empty(dir) || fs::exists(dir / "runs") || fs::exists(dir / "sweep.csv")) return;
  throw scene::SceneError(dir.string() + ": --out is a non-empty folder that is not a lockworm sweep; refusing to use it");
}

std::string host_name() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  return name;
}

// The cores this process may run on (taskset, a container's CPU set), not
// all the machine has.
int available_cores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// The runs this process does, in run order, and the pool that does them:
// `jobs` threads, each starting one `lockworm run` process at a time and
// waiting for it.
class Pool {
 public:
  Pool(const Sweep& sweep, const SweepOptions& options, std::vector<Outcome>& outcomes)
      : sweep_(sweep), options_(options), outcomes_(outcomes) {}

  void run(const std::vector<std::size_t>& queue, int jobs, int rank, const std::string& host) {
    std::atomic<std::size_t> next{0};
    std::atomic<int> active{jobs};
    std::vector<std::atomic<pid_t>> running(static_cast<std::size_t>(jobs));
    std::atomic<bool> stopping{false};
    {
      std::vector<std::jthread> workers;
      for (int w = 0; w < jobs; ++w)
        workers.emplace_back([&, w] {
          std::atomic<pid_t>& pid = running[static_cast<std::size_t>(w)];
          for (std::size_t k; (k = next++) < queue.size();) {
            Outcome& o = outcomes_[queue[k]];
            o.rank = rank;
            o.host = host;
            if (stopping) {
              o.error = "not run: the sweep was stopped";
              continue;
            }
            ++started_;
            start_and_wait(sweep_.runs[queue[k]], o, pid, stopping);
            report(sweep_.runs[queue[k]], o);
          }
          --active;
        });
      // SIGINT or SIGTERM: no more runs start, and those under way are
      // asked to stop (a terminal's ^C reaches them anyway).
      while (active > 0) {
        if (!stopping && options_.stop_requested && options_.stop_requested()) {
          stopping = true;
          for (auto& p : running)
            if (const pid_t child = p; child > 0) kill(child, SIGTERM);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    interrupted_ = stopping;
  }

  bool interrupted() const { return interrupted_; }
  int started() const { return started_; }

 private:
  void start_and_wait(const SweepRun& run, Outcome& o, std::atomic<pid_t>& pid, const std::atomic<bool>& stopping) {
    const fs::path out = options_.out_dir / "runs" / run.id;
    const fs::path log = options_.out_dir / "logs" / (run.id + ".log");
    std::vector<std::string> args{options_.program.string(), "run", sweep_.scene.string(), "--out", out.string(), "--quiet"};
    for (const std::string& s : run.settings) {
      args.push_back("--set");
      args.push_back(s);
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
    const auto start = std::chrono::steady_clock::now();
    pid_t child = 0;
    const int spawned = posix_spawn(&child, argv[0], &files, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&files);
    if (spawned != 0) {
      o.error = options_.program.string() + ": cannot be started (" + std::strerror(spawned) + ")";
      return;
    }
    pid = child;
    if (stopping) kill(child, SIGTERM);  // a stop that came while it started
    int status = 0;
    while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
    pid = 0;
    o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      o.error = failure_text(log, status);
      return;
    }
    const auto summary = read_json(out / "summary.json");
    if (!summary) {
      o.error = out.string() + "/summary.json: missing or not JSON after the run ended well";
      return;
    }
    o.ok = true;
    o.summary = *summary;
    std::error_code ignored;
    if (fs::file_size(log, ignored) == 0) fs::remove(log, ignored);  // a log holds warnings, if any
    if (options_.keep_summary_only)
      for (const auto& entry : fs::directory_iterator(out))
        if (entry.path().filename() != "summary.json" && entry.path().filename() != "scene.resolved.json")
          fs::remove_all(entry.path());
  }

  void report(const SweepRun& run, const Outcome& o) {
    if (!options_.on_progress) return;
    std::lock_guard lock(mutex_);
    std::ostringstream line;
    line << "run " << run.id << ": " << (o.ok ? "ok" : "failed: " + o.error);
    if (o.ok && o.summary.contains("speed_mm_per_s")) line << " (speed " << o.summary["speed_mm_per_s"] << " mm/s)";
    if (o.wall_s >= 0) line << " in " << std::fixed << std::setprecision(1) << o.wall_s << " s";
    options_.on_progress(line.str());
  }

  const Sweep& sweep_;
  const SweepOptions& options_;
  std::vector<Outcome>& outcomes_;
  std::mutex mutex_;
  bool interrupted_ = false;
  std::atomic<int> started_{0};  // processes started (a stopped sweep starts fewer than it queued)
};

// Rank 0: the tables and the resolved sweep, from every run's outcome.
void write_tables(const Sweep& sweep, const fs::path& dir, const std::vector<Outcome>& outcomes) {
  Table table;
  table.columns = {"id"};
  table.columns.insert(table.columns.end(), sweep.override_keys.begin(), sweep.override_keys.end());
  for (const char* c : {"seed", "status", "error"}) table.columns.push_back(c);
  table.columns.insert(table.columns.end(), kFigures.begin(), kFigures.end());
  Table timing;
  timing.columns = {"id", "status", "resumed", "rank", "host", "wall_s", "realtime_factor"};
  for (std::size_t i = 0; i < sweep.runs.size(); ++i) {
    const SweepRun& run = sweep.runs[i];
    const Outcome& o = outcomes[i];
    std::vector<json> row{run.id};
    for (const std::string& key : sweep.override_keys) {
      json cell;
      for (const auto& [k, v] : run.overrides)
        if (k == key) cell = v.is_string() ? v : json(v.dump());
      row.push_back(cell);
    }
    row.push_back(o.seed);
    row.push_back(o.ok ? "ok" : "failed");
    row.push_back(o.error);
    for (const std::string& figure : kFigures) row.push_back(o.ok ? o.summary.value(figure, json()) : json());
    table.rows.push_back(std::move(row));
    const bool timed = o.wall_s >= 0.0;
    const double sim = o.ok ? o.summary.value("sim_seconds", 0.0) : 0.0;
    timing.rows.push_back({run.id, o.ok ? "ok" : "failed", o.resumed, o.rank, o.host, timed ? json(o.wall_s) : json(),
                           timed && o.ok && o.wall_s > 0 ? json(sim / o.wall_s) : json()});
  }
  write_sweep_table(dir, table);
  write_csv_table(dir / "sweep-timing.csv", timing);
  run::write_file_atomically(dir / "sweep.resolved.json", sweep.resolved.dump(2) + '\n');
}

}  // namespace

SweepResult run_sweep(const Sweep& sweep, const SweepOptions& options) {
  World world;
  SweepResult result;
  result.rank = world.rank();
  result.ranks = world.size();
  result.runs = static_cast<int>(sweep.runs.size());
  const fs::path& dir = options.out_dir;
  check_sweep_dir(dir);
  fs::create_directories(dir / "runs");
  fs::create_directories(dir / "logs");

  // This rank's runs, round-robin by index: the same split every time, so a
  // resumed sweep under the same mpirun finds each run where it left it.
  std::vector<Outcome> outcomes(sweep.runs.size());
  std::vector<std::size_t> queue;
  const std::string host = host_name();
  for (std::size_t i = static_cast<std::size_t>(world.rank()); i < sweep.runs.size(); i += static_cast<std::size_t>(world.size())) {
    const SweepRun& run = sweep.runs[i];
    Outcome& o = outcomes[i];
    o.rank = world.rank();
    o.host = host;
    // The run's scene as `lockworm run` will check it: a bad override fails
    // this run here, without a process; a good one says what a finished run
    // of it must have resolved.
    json resolved;
    try {
      const scene::Scene s = scene::load_scene(sweep.scene, run.settings);
      resolved = s.resolved;
      o.seed = s.run.seed;
    } catch (const scene::SceneError& e) {
      o.error = e.what();
      if (options.on_progress) options.on_progress("run " + run.id + ": failed: " + o.error);
      continue;
    }
    const fs::path folder = dir / "runs" / run.id;
    const auto done = read_json(folder / "summary.json");
    const auto had = read_json(folder / "scene.resolved.json");
    if (done && had && *had == resolved) {
      o.ok = true;
      o.resumed = true;
      o.summary = *done;
      continue;
    }
    queue.push_back(i);
  }
  int jobs = options.jobs;
  if (jobs <= 0) jobs = world.size() > 1 ? 1 : available_cores();
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(queue.size(), 1))));
  Pool pool(sweep, options, outcomes);
  pool.run(queue, jobs, world.rank(), host);

  // Rank 0 gathers every rank's outcomes and writes the tables in run order.
  json mine = json::array();
  for (std::size_t i = static_cast<std::size_t>(world.rank()); i < sweep.runs.size(); i += static_cast<std::size_t>(world.size()))
    mine.push_back({{"index", i}, {"outcome", to_json(outcomes[i])}});
  const std::vector<std::string> gathered = world.gather(json{{"ran", pool.started()}, {"interrupted", pool.interrupted()}, {"outcomes", mine}}.dump());
  // Every rank ends with the same counts (and exit code); -1 says rank 0
  // could not write the tables, so that no rank waits for it forever.
  long long ran = 0, failed = 0, resumed = 0, interrupted = 0;
  std::string write_error;
  if (world.rank() == 0) {
    try {
      for (const std::string& text : gathered) {
        const json part = json::parse(text);
        ran += part.at("ran").get<int>();
        interrupted = interrupted || part.at("interrupted").get<bool>();
        for (const json& entry : part.at("outcomes"))
          outcomes.at(entry.at("index").get<std::size_t>()) = from_json(entry.at("outcome"));
      }
      for (const Outcome& o : outcomes) {
        failed += o.ok ? 0 : 1;
        resumed += o.resumed ? 1 : 0;
      }
      write_tables(sweep, dir, outcomes);
    } catch (const std::exception& e) {
      write_error = e.what();
      ran = -1;
    }
  }
  ran = world.broadcast(ran);
  if (ran < 0) throw std::runtime_error(world.rank() == 0 ? write_error : "sweep: rank 0 could not write the tables");
  result.ran = static_cast<int>(ran);
  result.failed = static_cast<int>(world.broadcast(failed));
  result.resumed = static_cast<int>(world.broadcast(resumed));
  result.interrupted = world.broadcast(interrupted) != 0;
  return result;
}

}  // namespace lockworm::sweep
