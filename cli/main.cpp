// lockworm: the command-line program.
//   lockworm run SCENE.json --out DIR [--quiet] [--backend rtl|hls|float]
//                [--duration S] [--set key.path=value ...]
//                [--trace FILE.fst [--trace-window T0:T1]]
//                [--checkpoint-every T] [--status-log FILE [--status-every S]]
//   lockworm resume DIR.checkpoint [--out DIR] [--quiet] [--checkpoint-every T]
//   lockworm check SCENE.json [--explain] [--duration S] [--set key.path=value ...]
//   lockworm sweep SWEEP.json --out DIR [--jobs N] [--keep all|summary] [--quiet]   (also under mpirun)
//   lockworm --version
//   lockworm report DIR        (rebuilds DIR/report.html from the run's files)
//   lockworm bench tradeoffs [--quick] [--scene F] [--duration S] [--csv F] [--svg F] [--md F]
//   lockworm bench gait [--scene F] [--viscosities V,V,...] [--duration S] [--backend B] [--csv F] [--svg F]
//   lockworm bench speed [--duration S] [--backends B,B,...] [--scenes DIR]
//   lockworm bench chemotaxis [--scene F] [--worms N] [--seed S] [--duration S] [--ablate A,B] [--csv F] [--svg F]
//   lockworm bench thermotaxis [--scene F] [--worms N] [--seed S] [--duration S] [--band K] [--csv F] [--svg F]
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>
#include <sys/resource.h>
#include <unistd.h>

#include "run/run.hpp"
#include "neural/circuits.hpp"
#include "neural/connectome_tables.hpp"
#include "run/atomic_file.hpp"
#include "scene/network_file.hpp"
#include "scene/neuroml.hpp"
#include "scene/scene_model.hpp"
#include "physics/model.hpp"
#include "report/report.hpp"
#include "study/bench_command.hpp"
#include "sweep/sweep.hpp"

namespace {

// SIGINT or SIGTERM asks the run to stop at the end of its step (it writes a
// checkpoint first when checkpoints are on). A second one, with the default
// action restored, ends the program at once, as a stuck run must allow.
volatile std::sig_atomic_t stop_signal = 0;

extern "C" void request_stop(int signal) { stop_signal = signal; }

void stop_on_signals() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

const char* signal_name(int signal) { return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal"; }

// One line, rewritten in place, only on a terminal: simulated time, the
// real-time factor so far and the time left at that rate.
class Progress {
 public:
  Progress(double total, bool enabled)
      : total_(total), enabled_(enabled && isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()) {}
  void operator()(double t) {
    if (!enabled_) return;
    const int percent = static_cast<int>(100.0 * t / total_);
    if (percent == last_) return;
    last_ = percent;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rtf = wall > 0.0 ? t / wall : 0.0;
    const double eta = rtf > 0.0 ? (total_ - t) / rtf : 0.0;
    std::fprintf(stderr, "\r  %7.2f / %.2f s simulated  [%3d%%]  real-time factor %.3g  ETA %.0f s   ", t, total_,
                 percent, rtf, eta);
    std::fflush(stderr);
  }
  ~Progress() {
    if (enabled_ && last_ >= 0) std::fprintf(stderr, "\n");
  }

 private:
  double total_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
  int last_ = -1;
};

// lockworm run --status-log FILE: a CSV row every --status-every simulated
// seconds with the wall time, the process's CPU time, the memory in use and
// the body's energy, for watching a long run (make soak). The CPU time is what
// a soak judges cost by: unlike the wall time it does not grow when another
// program shares the cores. Not an output of the run: its times differ from
// run to run.
class StatusLog {
 public:
  explicit StatusLog(const std::string& file) : out_(file), start_(std::chrono::steady_clock::now()) {
    if (!out_) throw std::runtime_error(file + ": cannot be written (--status-log)");
    out_ << "sim_s,wall_s,cpu_s,rss_MiB,peak_rss_MiB,energy_J\n";
  }
  void operator()(double t, double energy) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    long pages = 0, resident = 0;
    if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
      if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
      std::fclose(f);
    }
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                       1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    out_ << t << ',' << wall << ',' << cpu << ',' << static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1048576.0
         << ',' << static_cast<double>(usage.ru_maxrss) / 1024.0 << ',' << energy << '\n' << std::flush;
  }

 private:
  std::ofstream out_;
  std::chrono::steady_clock::time_point start_;
};

void print_result(const lockworm::run::RunSummary& s, const std::string& out_dir) {
  std::cout << "simulated " << s.sim_seconds << " s in " << s.wall_seconds << " s (real-time factor "
            << s.realtime_factor << "): distance " << 1e3 * s.gait.distance_m << " mm, speed "
            << 1e3 * s.gait.speed_m_per_s << " mm/s, frequency " << s.gait.frequency_hz << " Hz, wavelength "
            << s.gait.wavelength_body_lengths << " body lengths\n"
            << "results: " << out_dir << "/summary.json, " << out_dir
            << (std::filesystem::exists(std::filesystem::path(out_dir) / "run.h5") ? "/run.h5, " : "/trajectory.csv, ")
            << out_dir << "/report.html\n";
  // The process's high-water mark (Linux reports it in KiB): the whole run,
  // outputs held in memory until the end included.
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0)
    std::cout << "peak memory " << static_cast<double>(usage.ru_maxrss) / 1024.0 << " MiB\n";
  if (s.backend == "rtl")  // as ibex's Verilator harness does
    std::cout << "rtl: " << s.engine_cycles << " engine cycles simulated (" << s.cycles_per_step
              << " per neural step) in " << s.wall_seconds << " s wall time with the physics: "
              << (s.wall_seconds > 0 ? static_cast<double>(s.engine_cycles) / s.wall_seconds : 0.0)
              << " cycles/s overall; worst deadline slack " << s.deadline_slack_ns << " ns\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lockworm: C. elegans nervous system as FPGA hardware, stepped with a 3D worm body"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("lockworm ") + LOCKWORM_VERSION);

  // Changes to the scene file from the command line, checked like the file
  // and recorded in scene.resolved.json.
  std::vector<std::string> settings;
  double duration = 0.0;
  std::string network_file;
  const auto add_scene_changes = [&](CLI::App* sub) {
    sub->add_option("--set", settings, "Change one scene key: key.path=value (JSON, or a bare word for a string); repeatable");
    sub->add_option("--duration", duration, "Simulated seconds (sets run.duration_s)")->check(CLI::PositiveNumber);
    sub->add_option("--network", network_file,
                    "A lockworm network file to run instead of the scene's circuit (docs/network-format.md)")
        ->check(CLI::ExistingFile);
  };
  const auto scene_changes = [&] { return lockworm::scene::scene_settings(settings, network_file, duration); };

  std::string scene_file;
  std::string out_dir;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "Run a scene and write its results to a folder");
  run->add_option("scene", scene_file, "Scene file (JSON, see docs/scene.md)")->required()->check(CLI::ExistingFile);
  run->add_option("--out", out_dir, "Output folder (created; replaced if it holds an earlier lockworm run)")->required();
  run->add_flag("-q,--quiet", quiet, "No progress display");
  std::string backend;
  run->add_option("--backend", backend, "Neural backend for a neural scene (overrides driver.backend)")
      ->check(CLI::IsMember({"rtl", "hls", "float"}));
  std::string trace;
  run->add_option("--trace", trace, "FST waveform of the RTL engine (rtl backend; open with GTKWave)");
  std::string window;
  run->add_option("--trace-window", window, "Simulated-time window of the waveform, T0:T1 in seconds")->needs("--trace");
  double checkpoint_every = 0.0;
  run->add_option("--checkpoint-every", checkpoint_every,
                  "Write the whole run state to DIR.checkpoint every T simulated seconds (resume with lockworm resume)")
      ->check(CLI::PositiveNumber);
  std::string status_log;
  double status_every = 60.0;
  run->add_option("--status-log", status_log,
                  "Append a CSV row (simulated s, wall s, memory in use, peak memory, body energy) to FILE every "
                  "--status-every simulated seconds, for watching a long run (make soak)");
  run->add_option("--status-every", status_every, "Simulated seconds between --status-log rows (default 60)")
      ->check(CLI::PositiveNumber)
      ->needs("--status-log");
  add_scene_changes(run);

  std::string checkpoint_file;
  CLI::App* resume = app.add_subcommand("resume", "Continue a run from its checkpoint to the same result");
  resume->add_option("checkpoint", checkpoint_file, "DIR.checkpoint, written by lockworm run --checkpoint-every")
      ->required()
      ->check(CLI::ExistingFile);
  resume->add_option("--out", out_dir, "Output folder (default: the checkpoint's name without .checkpoint)");
  resume->add_flag("-q,--quiet", quiet, "No progress display");
  resume->add_option("--checkpoint-every", checkpoint_every, "Checkpoint interval from here on (default: as before)")
      ->check(CLI::PositiveNumber);

  std::string check_file;
  CLI::App* check = app.add_subcommand("check", "Validate a scene file without running it");
  check->add_option("scene", check_file, "Scene file (JSON)")->required()->check(CLI::ExistingFile);
  bool explain = false;
  check->add_flag("--explain", explain, "List the model components the scene compiles into (and those it leaves out)");
  add_scene_changes(check);

  std::string report_dir;
  CLI::App* report = app.add_subcommand("report", "Rebuild DIR/report.html, the browser report, from a run's files");
  report->add_option("dir", report_dir, "Output folder of lockworm run")->required()->check(CLI::ExistingDirectory);

  std::string network_circuit, network_out;
  CLI::App* network = app.add_subcommand(
      "network", "Write a shipped circuit, or import a NeuroML2 file, as a lockworm network file (docs/network-format.md)");
  network
      ->add_option("source", network_circuit, "motor-circuit, connectome, or a NeuroML2 file (.nml, .xml) as c302 writes it")
      ->required()
      ->check(CLI::IsMember({"motor-circuit", "connectome"}) | CLI::ExistingFile);
  network->add_option("--out", network_out, "Output file (default: standard output)");

  std::string sweep_file;
  int sweep_jobs = 0;
  std::string sweep_keep = "all";
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Run a scene many times (a grid or a list of overrides, times seeds) and tabulate every run's summary");
  sweep->add_option("sweep", sweep_file, "Sweep file (JSON, see docs/sweep.md)")->required()->check(CLI::ExistingFile);
  sweep->add_option("--out", out_dir,
                    "Output folder: runs/<id>/ per run, sweep.csv (created; an earlier sweep's folder is resumed)")
      ->required();
  sweep->add_option("-j,--jobs", sweep_jobs, "Runs at once (default: the cores available; 1 per rank under mpirun)")
      ->check(CLI::PositiveNumber);
  sweep->add_option("--keep", sweep_keep,
                    "What a finished run's folder keeps: all (what lockworm run writes) or summary (summary.json and "
                    "scene.resolved.json)")
      ->check(CLI::IsMember({"all", "summary"}));
  sweep->add_flag("-q,--quiet", quiet, "No line per finished run");

  const auto bench = lockworm::study::add_bench_command(app);  // study/bench_command.cpp

  CLI11_PARSE(app, argc, argv);
  // A write past a file-size limit then fails with an error that names the
  // file, instead of the signal ending the program without a word.
  std::signal(SIGXFSZ, SIG_IGN);

  try {
    if (*bench->bench) return lockworm::study::run_bench_command(*bench);
    if (*check) {
      const auto scene = lockworm::scene::load_scene(check_file, scene_changes());
      // The explanation first: a circuit that cannot be built stops the
      // check before it says ok.
      std::vector<std::string> explanation;
      if (explain) explanation = lockworm::scene::explain_scene(scene);
      std::cout << check_file << ": " << lockworm::scene::check_scene(scene) << '\n';
      for (const std::string& line : explanation) std::cout << "  " << line << '\n';
      return 0;
    }
    if (*network) {
      // The whole circuit, every sensory neuron with its sense (a scene
      // keeps only the senses its stimuli drive).
      lockworm::neural::Circuit circuit;
      std::string description;
      if (network_circuit == "connectome") {
        circuit = lockworm::neural::connectome_circuit(lockworm::neural::locate_connectome_tables(std::nullopt).dir);
        description = "The published somatic connectome as lockworm reads it (neural/connectome.hpp), written by lockworm network connectome.";
      } else if (network_circuit == "motor-circuit") {
        circuit = lockworm::neural::motor_circuit();
        description = "The motor circuit (neural/circuits.hpp, docs/locomotion.md), written by lockworm network motor-circuit.";
      } else {
        if (!lockworm::scene::is_neuroml_file(network_circuit))
          throw lockworm::scene::SceneError(network_circuit + ": not a NeuroML2 file name; allowed: motor-circuit, connectome, FILE.nml, FILE.xml");
        lockworm::scene::NeuromlImport imported = lockworm::scene::import_neuroml(network_circuit);
        circuit = std::move(imported.circuit);
        description = "Imported from the NeuroML2 file " + std::filesystem::path(network_circuit).filename().string() +
                      " by lockworm network. Not mapped:";
        std::cerr << "lockworm network: " << circuit.network.neurons.size() << " neurons, " << circuit.network.chemical.size()
                  << " chemical synapses, " << circuit.network.gap.size() << " gap junctions, "
                  << circuit.network.muscle.size() << " neuromuscular junctions; not mapped:\n";
        for (const std::string& line : imported.unmapped) {
          std::cerr << "  " << line << '\n';
          description += " " + line + ".";
        }
      }
      if (network_out.empty()) {
        lockworm::scene::write_network(circuit, description, std::cout);
        return std::cout ? 0 : 1;
      }
      std::ostringstream text;
      lockworm::scene::write_network(circuit, description, text);
      lockworm::run::write_file_atomically(network_out, text.str());
      std::cout << "network: " << network_out << '\n';
      return 0;
    }
    if (*report) {
      lockworm::report::write_report(report_dir, std::filesystem::path(report_dir) / "report.html");
      std::cout << "report: " << (std::filesystem::path(report_dir) / "report.html").string() << '\n';
      return 0;
    }
    if (*sweep) {
      const lockworm::sweep::Sweep plan = lockworm::sweep::load_sweep(sweep_file);
      lockworm::sweep::SweepOptions o;
      o.out_dir = out_dir;
      o.program = std::filesystem::read_symlink("/proc/self/exe");  // each run is this program's `lockworm run`
      o.jobs = sweep_jobs;
      o.keep_summary_only = sweep_keep == "summary";
      stop_on_signals();
      o.stop_requested = [] { return stop_signal != 0; };
      if (!quiet) o.on_progress = [](const std::string& line) { std::cout << line << std::endl; };
      const auto r = lockworm::sweep::run_sweep(plan, o);
      if (r.rank == 0)
        std::cout << "sweep: " << r.runs << " runs: " << r.ran << " run now, " << r.resumed
                  << " finished before (skipped), " << r.failed << " failed"
                  << (r.ranks > 1 ? ", on " + std::to_string(r.ranks) + " ranks" : "") << ": " << out_dir
                  << "/sweep.csv\n";
      if (r.interrupted) return 128 + (stop_signal != 0 ? stop_signal : SIGTERM);
      return r.failed > 0 ? 1 : 0;
    }
    lockworm::run::RunOptions options;
    options.checkpoint_every = checkpoint_every;
    stop_on_signals();
    options.stop_requested = [] { return stop_signal != 0; };
    options.on_warning = [](const std::string& w) { std::cerr << "lockworm: warning: " << w << '\n'; };
    // The browser report, written with the other outputs before DIR appears.
    options.before_commit = [](const std::filesystem::path& staging) {
      lockworm::report::write_report(staging, staging / "report.html");
    };
    if (*resume) {
      if (out_dir.empty()) {
        const std::string suffix = ".checkpoint";
        if (!checkpoint_file.ends_with(suffix))
          throw lockworm::scene::SceneError("resume: " + checkpoint_file +
                                             " does not end in .checkpoint; name the output folder with --out");
        out_dir = checkpoint_file.substr(0, checkpoint_file.size() - suffix.size());
      }
      const auto s = lockworm::run::resume_run(checkpoint_file, out_dir, options);
      if (!quiet) print_result(s, out_dir);
      return 0;
    }
    const auto scene = lockworm::scene::load_scene(scene_file, scene_changes());
    Progress progress(scene.run.duration, !quiet);
    options.on_frame = [&](double t) { progress(t); };
    std::unique_ptr<StatusLog> status;
    if (!status_log.empty()) {
      status = std::make_unique<StatusLog>(status_log);
      options.on_status = [&](double t, double energy) { (*status)(t, energy); };
      options.status_every = status_every;
    }
    options.backend = backend;
    options.trace_fst = trace;
    if (!window.empty()) {
      const auto colon = window.find(':');
      char* end0 = nullptr;
      char* end1 = nullptr;
      const std::string a = window.substr(0, colon), b = colon == std::string::npos ? "" : window.substr(colon + 1);
      options.trace_from = std::strtod(a.c_str(), &end0);
      options.trace_to = std::strtod(b.c_str(), &end1);
      if (colon == std::string::npos || a.empty() || b.empty() || *end0 != '\0' || *end1 != '\0' ||
          !(options.trace_from >= 0.0) || !(options.trace_to >= options.trace_from))
        throw lockworm::scene::SceneError("--trace-window: '" + window +
                                           "' is not allowed; allowed: T0:T1 in seconds with 0 <= T0 <= T1");
    }
    if (!trace.empty() && !trace.ends_with(".fst"))
      throw lockworm::scene::SceneError("--trace: '" + trace + "' must name a .fst file");
    const auto s = lockworm::run::run_scene(scene, out_dir, options);
    if (!quiet) print_result(s, out_dir);
    return 0;
  } catch (const lockworm::run::RunInterrupted& e) {
    // The shell's convention for a program ended by a signal: 128 + its number.
    std::cerr << "lockworm: " << signal_name(stop_signal) << ": " << e.what() << '\n';
    return 128 + stop_signal;
  } catch (const lockworm::scene::SceneError& e) {
    std::cerr << "lockworm: error: " << e.what() << '\n';
    return 2;
  } catch (const lockworm::report::ReportError& e) {
    std::cerr << "lockworm: error: " << e.what() << '\n';
    return 2;
  } catch (const lockworm::study::StudyError& e) {
    std::cerr << "lockworm: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lockworm: error: " << e.what() << '\n';
    return 1;
  }
}
