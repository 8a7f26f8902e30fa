// `lockworm bench tradeoffs`: the command-line side of the trade-off study
// (study/tradeoffs.hpp), kept out of cli/main.cpp, which only registers it.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

#include "study/tradeoffs.hpp"

namespace lockworm::study {

struct BenchCommand {
  CLI::App* bench = nullptr;
  CLI::App* tradeoffs = nullptr;
  StudyOptions options;
  bool quiet = false;
};

// Adds `bench` with its `tradeoffs` subcommand to app.
std::unique_ptr<BenchCommand> add_bench_command(CLI::App& app);
// Runs it after parsing; returns the exit code. Errors are StudyError
// (bad option, naming it) or the simulator's.
int run_bench_command(const BenchCommand& command);

}  // namespace lockworm::study
