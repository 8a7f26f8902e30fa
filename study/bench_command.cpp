#include "study/bench_command.hpp"

#include <iostream>

namespace lockworm::study {

std::unique_ptr<BenchCommand> add_bench_command(CLI::App& app) {
  auto c = std::make_unique<BenchCommand>();
  c->bench = app.add_subcommand("bench", "Measured studies of the simulator (docs/tradeoffs.md)");
  c->bench->require_subcommand(1);
  c->tradeoffs = c->bench->add_subcommand(
      "tradeoffs", "Speed against accuracy: each knob against a reference run; writes a CSV, an SVG and markdown");
  StudyOptions& o = c->options;
  c->tradeoffs->add_option("--scene", o.scene, "Neural scene to study (default scenes/crawl-neural.json)");
  c->tradeoffs->add_flag("--quick", o.quick, "A few settings at tiny durations (tests)");
  c->tradeoffs->add_option("--duration", o.duration, "Simulated seconds per run (default 6, --quick 0.5)")
      ->check(CLI::PositiveNumber);
  c->tradeoffs->add_option("--csv", o.csv, "CSV output (default docs/tradeoffs.csv)");
  c->tradeoffs->add_option("--svg", o.svg, "Pareto plot output (default docs/tradeoffs.svg)");
  c->tradeoffs->add_option("--md", o.markdown,
                           "Markdown file whose tradeoffs section is (re)written (default docs/tradeoffs.md)");
  c->tradeoffs->add_flag("-q,--quiet", c->quiet, "No progress lines");

  c->gait = c->bench->add_subcommand(
      "gait", "Gait adaptation: one circuit and parameter set from water to agar; writes a CSV and an SVG");
  GaitOptions& g = c->gait_options;
  c->gait->add_option("--scene", g.scene, "Neural scene on agar (default scenes/crawl-neural.json)");
  c->gait->add_option("--viscosities", g.viscosities,
                      "Liquid viscosities in Pa s, water first (default 1e-3 to 30, half a decade apart); agar follows")
      ->delimiter(',');
  c->gait->add_option("--duration", g.duration, "Simulated seconds per load (default 6)")->check(CLI::PositiveNumber);
  c->gait->add_option("--backend", g.backend, "Neural backend (default hls)")->check(CLI::IsMember({"hls", "rtl", "float"}));
  c->gait->add_option("--csv", g.csv, "CSV output (default docs/gait.csv)");
  c->gait->add_option("--svg", g.svg, "Plot output (default docs/gait.svg)");
  c->gait->add_flag("-q,--quiet", c->quiet, "No progress lines");

  c->speed = c->bench->add_subcommand(
      "speed", "Real-time factor and where the wall time goes, per scene and backend (docs/performance.md)");
  SpeedOptions& s = c->speed_options;
  c->speed->add_option("--duration", s.duration, "Simulated seconds per run (default 1)");
  c->speed->add_option("--backends", s.backends, "Backends to run, of float, hls, rtl (default all three)")
      ->delimiter(',');
  c->speed->add_option("--scenes", s.scenes,
                       "Folder with crawl-neural.json and connectome.json (default scenes)");
  c->speed->add_flag("-q,--quiet", c->quiet, "No progress lines");

  // The plate assays' shared options.
  const auto plate = [&](CLI::App* app, PlateOptions& p, const char* scene_help, const char* file) {
    app->add_option("--scene", p.scene, scene_help);
    app->add_option("--worms", p.worms, "Worms, each its own run (default 10)")->check(CLI::Range(1, 10000));
    app->add_option("--seed", p.seed, "Seed of the headings and of each worm's run.seed (default 1)");
    app->add_option("--duration", p.duration, "Simulated seconds per worm (default 60)")->check(CLI::PositiveNumber);
    app->add_option("--backend", p.backend, "Neural backend (default hls)")->check(CLI::IsMember({"hls", "rtl", "float"}));
    app->add_option("--ablate", p.ablate, "Neurons or classes to remove in every worm, e.g. ASEL,ASER")->delimiter(',');
    app->add_option("--csv", p.csv, std::string("Per-worm CSV (default ") + file + ".csv)");
    app->add_option("--svg", p.svg, std::string("Picture of the tracks on the plate (default ") + file + ".svg)");
    app->add_flag("-q,--quiet", c->quiet, "No progress lines");
  };
  c->chemotaxis = c->bench->add_subcommand(
      "chemotaxis", "Plate assay: N seeded worms from random headings; chemotaxis index, tracks; a CSV and an SVG");
  ChemotaxisOptions& m = c->chemotaxis_options;
  plate(c->chemotaxis, m, "Neural scene with one chemical source (default scenes/chemotaxis.json)", "chemotaxis");
  c->chemotaxis->add_option("--radius", m.score_radius_mm, "Scoring radius around the source and the control, mm (default 1)")
      ->check(CLI::PositiveNumber);
  c->chemotaxis->add_option("--reach", m.reach_mm, "Distance of the nose to the source that counts as reaching it, mm (default 0.5)")
      ->check(CLI::PositiveNumber);
  c->thermotaxis = c->bench->add_subcommand(
      "thermotaxis", "Plate assay on a temperature gradient: approach to and tracking of the cultivation isotherm");
  ThermotaxisOptions& th = c->thermotaxis_options;
  plate(c->thermotaxis, th, "Neural scene with a temperature field (default scenes/thermotaxis.json)", "thermotaxis");
  c->thermotaxis->add_option("--band", th.band_K, "Within this of the cultivation temperature counts as at it, K (default 0.5)")
      ->check(CLI::PositiveNumber);

  c->habituation = c->bench->add_subcommand(
      "habituation", "Tap trains at several intervals: the reversal each tap gives, habituated; a CSV and an SVG");
  HabituationOptions& hb = c->habituation_options;
  c->habituation->add_option("--scene", hb.scene, "Neural scene that crawls forward (default scenes/crawl-neural.json)");
  c->habituation->add_option("--intervals", hb.intervals_s, "Tap intervals, onset to onset, s (default 10,40)")
      ->delimiter(',');
  c->habituation->add_option("--taps", hb.taps, "Taps in each train (default 6)");
  c->habituation->add_option("--force", hb.force_uN, "Force of each tap, uN (default 2)");
  c->habituation->add_option("--worms", hb.worms, "Worms per interval, each starting its train 1/N s later (default 5)");
  c->habituation->add_option("--backend", hb.backend, "Neural backend (default hls)")
      ->check(CLI::IsMember({"hls", "rtl", "float"}));
  c->habituation->add_option("--csv", hb.csv, "Per-tap CSV (default habituation.csv)");
  c->habituation->add_option("--svg", hb.svg, "Plot of the mean reversal per tap (default habituation.svg)");
  c->habituation->add_flag("-q,--quiet", c->quiet, "No progress lines");
  return c;
}

int run_bench_command(const BenchCommand& command) {
  const auto progress = [](const std::string& line) { std::cerr << "  " << line << std::endl; };
  if (*command.speed) {
    SpeedOptions options = command.speed_options;
    if (!command.quiet) options.on_progress = progress;
    print_speed(std::cout, run_speed(options));
    return 0;
  }
  if (*command.chemotaxis) {
    ChemotaxisOptions options = command.chemotaxis_options;
    if (!command.quiet) options.on_progress = progress;
    const ChemotaxisResult r = run_chemotaxis(options);
    std::cout << "chemotaxis: " << r.worms.size() << " worms, index " << r.index << ", reached the source "
              << r.reached_fraction << "; " << options.csv.string() << ", " << options.svg.string() << '\n';
    return 0;
  }
  if (*command.thermotaxis) {
    ThermotaxisOptions options = command.thermotaxis_options;
    if (!command.quiet) options.on_progress = progress;
    const ThermotaxisResult r = run_thermotaxis(options);
    std::cout << "thermotaxis: " << r.worms.size() << " worms, |T - " << r.preferred_C << " C| from "
              << r.mean_start_offset_K << " to " << r.mean_final_offset_K << " K, ended at it " << r.in_band_fraction
              << ", tracking " << r.mean_tracking_fraction << "; " << options.csv.string() << ", "
              << options.svg.string() << '\n';
    return 0;
  }
  if (*command.habituation) {
    HabituationOptions options = command.habituation_options;
    if (!command.quiet) options.on_progress = progress;
    const HabituationResult r = run_habituation(options);
    for (const HabituationSeries& s : r.series) {
      std::cout << "habituation: taps every " << s.interval_s << " s, mean reversal per tap (mm):";
      for (double m : s.mean_mm) std::cout << ' ' << m;
      std::cout << "; taps 2.." << s.mean_mm.size() << " keep " << 100.0 * s.retained << " % of the first\n";
    }
    std::cout << "habituation: " << options.csv.string() << ", " << options.svg.string() << '\n';
    return 0;
  }
  if (*command.gait) {
    GaitOptions options = command.gait_options;
    if (!command.quiet) options.on_progress = progress;
    const auto points = run_gait_sweep(options);
    if (!command.quiet)
      std::cout << "gait: " << points.size() << " loads; " << options.csv.string() << ", " << options.svg.string()
                << '\n';
    return 0;
  }
  StudyOptions options = command.options;
  if (!command.quiet) options.on_progress = progress;
  const auto rows = run_tradeoffs(options);
  if (!command.quiet)
    std::cout << "tradeoffs: " << rows.size() << " settings; " << options.csv.string() << ", " << options.svg.string()
              << ", " << options.markdown.string() << '\n';
  return 0;
}

}  // namespace lockworm::study
