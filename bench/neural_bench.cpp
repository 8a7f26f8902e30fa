// Cost of one neural step on each engine implementation:
//  - BM_NeuralStep/<backend>/<network>: one step of the HLS kernel (g++) or
//    of the Verilator model of the RTL (every cycle simulated), for random
//    networks of the motor-circuit's size, the full somatic connectome's size
//    (282 neurons, 3228 neuron entries, 95 muscles, 552 muscle entries) and
//    the engine's capacity.
// Counters: steps/s, and for the RTL the simulated cycles per second and the
// cycles per step (which equal hls::step_cycles). Reproduce with
//   build/bin/lockworm-bench --benchmark_filter=NeuralStep
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "bridge/rtl_host_port.hpp"
#include "tests/neural/random_engine.hpp"

namespace {

using lockworm::test::RandomSpec;

const RandomSpec kNetworks[] = {
    {80, 600, 95, 200, 0.0},       // motor-circuit sized
    {282, 3228, 95, 552, 0.0},     // somatic connectome sized
    {512, 15384, 128, 1000, 0.0},  // capacity
};
const char* const kNetworkNames[] = {"motor", "connectome", "capacity"};

void BM_NeuralStep(benchmark::State& st) {
  const bool rtl = st.range(0) == 1;
  const RandomSpec& spec = kNetworks[st.range(1)];
  std::mt19937_64 rng(42);
  auto config = std::make_unique<lockworm::hls::EngineConfig>();
  auto state = std::make_unique<lockworm::hls::EngineState>();
  lockworm::test::random_engine(rng, spec, *config, *state);
  std::unique_ptr<lockworm::hls::HostPort> port;
  if (rtl)
    port = std::make_unique<lockworm::neural::RtlHostPort>();
  else
    port = std::make_unique<lockworm::hls::HlsHostPort>();
  lockworm::hls::load(*port, *config, *state);
  uint64_t cycles = 0;
  for (auto _ : st) cycles += port->step();
  st.SetLabel(std::string(rtl ? "rtl/" : "hls/") + kNetworkNames[st.range(1)]);
  st.counters["steps/s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["cycles/step"] = static_cast<double>(cycles) / static_cast<double>(st.iterations());
  if (rtl) st.counters["cycles/s"] = benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NeuralStep)->ArgsProduct({{0, 1}, {0, 1, 2}})->Unit(benchmark::kMicrosecond);

}  // namespace
