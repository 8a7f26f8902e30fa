// `lockworm bench tradeoffs`, `lockworm bench gait` and `lockworm bench
// speed`: the command-line side of the trade-off study (study/tradeoffs.hpp),
// of the gait adaptation sweep (study/gait.hpp) and of the closed loop's speed
// (study/speed.hpp), kept out of cli/main.cpp, which only registers them.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

#include "study/chemotaxis.hpp"
#include "study/gait.hpp"
#include "study/habituation.hpp"
#include "study/speed.hpp"
#include "study/thermotaxis.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {

struct BenchCommand {
  CLI::App* bench = nullptr;
  CLI::App* tradeoffs = nullptr;
  CLI::App* gait = nullptr;
  CLI::App* speed = nullptr;
  CLI::App* chemotaxis = nullptr;
  CLI::App* thermotaxis = nullptr;
  CLI::App* habituation = nullptr;
  StudyOptions options;
  GaitOptions gait_options;
  SpeedOptions speed_options;
  ChemotaxisOptions chemotaxis_options;
  ThermotaxisOptions thermotaxis_options;
  HabituationOptions habituation_options;
  bool quiet = false;
};

// Adds `bench` with its `tradeoffs`, `gait`, `speed`, `chemotaxis`,
// `thermotaxis` and `habituation` subcommands to app.
std::unique_ptr<BenchCommand> add_bench_command(CLI::App& app);
// Runs it after parsing; returns the exit code. Errors are StudyError
// (bad option, naming it) or the simulator's.
int run_bench_command(const BenchCommand& command);

}  // namespace lockworm::study
