// `lockworm bench tradeoffs` and `lockworm bench gait`: the command-line side
// of the trade-off study (study/tradeoffs.hpp) and of the gait adaptation
// sweep (study/gait.hpp), kept out of cli/main.cpp, which only registers them.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

#include "study/gait.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {

struct BenchCommand {
  CLI::App* bench = nullptr;
  CLI::App* tradeoffs = nullptr;
  CLI::App* gait = nullptr;
  StudyOptions options;
  GaitOptions gait_options;
  bool quiet = false;
};

// Adds `bench` with its `tradeoffs` and `gait` subcommands to app.
std::unique_ptr<BenchCommand> add_bench_command(CLI::App& app);
// Runs it after parsing; returns the exit code. Errors are StudyError
// (bad option, naming it) or the simulator's.
int run_bench_command(const BenchCommand& command);

}  // namespace lockworm::study
