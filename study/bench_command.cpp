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
  return c;
}

int run_bench_command(const BenchCommand& command) {
  StudyOptions options = command.options;
  if (!command.quiet) options.on_progress = [](const std::string& line) { std::cerr << "  " << line << std::endl; };
  const auto rows = run_tradeoffs(options);
  if (!command.quiet)
    std::cout << "tradeoffs: " << rows.size() << " settings; " << options.csv.string() << ", " << options.svg.string()
              << ", " << options.markdown.string() << '\n';
  return 0;
}

}  // namespace lockworm::study
