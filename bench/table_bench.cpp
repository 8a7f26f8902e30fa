// What writing one row of the connectome's neurons.csv costs: 1 + 300
// values through run::create_table's CSV writer (9 significant digits), as
// the run writes one every neural step. Reproduce with
//   build/bin/lockworm-bench --benchmark_filter=CsvNeuronRow
// (the f64 row, for comparison: the recorded midlines' binary format).
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>
#include <vector>

#include "run/writer.hpp"

namespace {

namespace fs = std::filesystem;

void BM_CsvNeuronRow(benchmark::State& state) {
  const auto format = state.range(0) == 0 ? lockworm::run::TableFormat::csv : lockworm::run::TableFormat::f64;
  const fs::path file = fs::temp_directory_path() / ("lockworm-bench-row-" + std::to_string(::getpid()));
  std::vector<std::string> columns(301, "c");
  std::vector<double> row(300);
  for (std::size_t i = 0; i < row.size(); ++i) row[i] = -35.0 + 20.123456 * std::sin(0.37 * static_cast<double>(i));
  {
    auto table = lockworm::run::create_table(format, file, columns);
    double t = 0.0;
    for (auto _ : state) {
      t += 1e-3;
      row[0] += 1e-4;  // every row a different number
      table->append(t, row);
    }
    table->flush();
  }
  fs::remove(file);
  state.SetLabel(state.range(0) == 0 ? "csv" : "f64");
}
BENCHMARK(BM_CsvNeuronRow)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
