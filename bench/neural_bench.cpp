// Cost of one neural step on each engine implementation:
//  - BM_NeuralStep/<backend>/<network>/<reads>: one step of the HLS kernel
//    (g++) or of the Verilator model of the RTL (every cycle simulated), for
//    random networks of the motor-circuit's size, the full somatic
//    connectome's size (282 neurons, 3228 neuron entries, 95 muscles, 552
//    muscle entries) and the engine's capacity; with reads = 1 followed by
//    the reads of every V and theta that the closed loop makes.
// Counters: steps/s, and for the RTL the simulated cycles per second and the
// cycles per step (which equal hls::step_cycles). Reproduce with
//   build/bin/lockworm-bench --benchmark_filter=NeuralStep
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

#include "engine/rtl_host_port.hpp"
#include "hls/random_image.hpp"

namespace {

using lockworm::hls::RandomSpec;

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
  lockworm::hls::random_engine(rng, spec, *config, *state);
  std::unique_ptr<lockworm::hls::HostPort> port;
  if (rtl)
    port = std::make_unique<lockworm::engine::RtlHostPort>();
  else
    port = std::make_unique<lockworm::hls::HlsHostPort>();
  lockworm::hls::load(*port, *config, *state);
  // With read_outputs, each step is followed by the reads the closed loop
  // makes (engine/backend.cpp): every neuron's V and every muscle's theta.
  const bool read_outputs = st.range(2) == 1;
  std::vector<uint32_t> v(static_cast<std::size_t>(spec.neurons)), theta(static_cast<std::size_t>(spec.muscles));
  uint64_t cycles = 0;
  for (auto _ : st) {
    cycles += port->step();
    if (read_outputs) {
      port->read_block(lockworm::hls::address(lockworm::hls::kRegionV, 0), v);
      port->read_block(lockworm::hls::address(lockworm::hls::kRegionTheta, 0), theta);
      benchmark::DoNotOptimize(v.data());
      benchmark::DoNotOptimize(theta.data());
    }
  }
  st.SetLabel(std::string(rtl ? "rtl/" : "hls/") + kNetworkNames[st.range(1)] + (read_outputs ? "/read" : ""));
  st.counters["steps/s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["cycles/step"] = static_cast<double>(cycles) / static_cast<double>(st.iterations());
  if (rtl) st.counters["cycles/s"] = benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NeuralStep)->ArgsProduct({{0, 1}, {0, 1, 2}, {0, 1}})->Unit(benchmark::kMicrosecond);

}  // namespace

// Closed loop: one neural step and its physics step (both 1 ms) of the
// default body (seed2014, 25 rings, lying on its left side) per iteration.
//  - BM_ClosedLoop/<backend>/<circuit>: backend 0 float, 1 hls, 2 rtl;
//    circuit 0 motor-circuit, 1 connectome (skipped without the tables).
// Counter rtf: simulated seconds per wall-clock second.
#include <filesystem>

#include "run/rig.hpp"

namespace {

void BM_ClosedLoop(benchmark::State& st) {
  using namespace lockworm;
  const int kind = static_cast<int>(st.range(0));
  const bool connectome = st.range(1) == 1;
  const std::filesystem::path dir = LOCKWORM_CONNECTOME_DIR;
  if (connectome && !std::filesystem::is_directory(dir)) {
    st.SkipWithError("connectome tables not found (LOCKWORM_CONNECTOME_DIR)");
    return;
  }
  // The scene a user would write: the seed body lying on its side, the
  // circuit on one backend, wired by the run's own rig builder.
  scene::Scene scene;
  scene.source = "BM_ClosedLoop";
  scene.pose.side = physics::LyingSide::left;
  scene.neural.enabled = true;
  scene.neural.circuit = connectome ? "connectome" : "motor-circuit";
  const char* const names[] = {"float", "hls", "rtl"};
  scene.neural.backend = names[kind];
  scene.neural.neural_dt = scene.physics.dt;
  const physics::ModelParams& params = scene.physics;
  const physics::Model model = physics::Model::worm(params);
  physics::State state = model.initial_state(scene.pose);
  physics::Stepper stepper(model);
  const auto rig = run::make_neural_rig(scene, model, state, stepper);
  const neural::Circuit& circuit = rig->circuit;
  bridge::ClosedLoop& loop = *rig->loop;
  for (int k = 0; k < 200; ++k) loop.advance();  // contacts established, circuit running
  for (auto _ : st) loop.advance();
  st.SetLabel(std::string(names[kind]) + "/" + circuit.name);
  st.counters["rtf"] =
      benchmark::Counter(static_cast<double>(st.iterations()) * params.dt, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoop)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(300);

}  // namespace
