// How cost grows (issue 7's performance record, docs/performance.md):
//  - BM_NetworkGrowth/<backend>/<network>: one neural step on the motor
//    circuit, the full somatic connectome, and a synthetic network four
//    times the connectome (four copies of it, each copy's synapses and
//    junctions rewired a quarter of the time to the next copy so the
//    network is one piece). backend 0 float, 1 hls; the 4x network exceeds
//    the engine's 512-neuron capacity and runs on float only. The
//    connectome cases skip without the tables (LOCKWORM_CONNECTOME_DIR).
//    Counters: neurons, entries (chemical synapses + both directions of each
//    gap junction + neuromuscular junctions), ns per entry.
//  - BM_RunLength/<milliseconds>: the default body (seed2014, 25 rings,
//    CHOLMOD, the seed's sine driver) crawling from rest for 0.25 .. 4 s,
//    one run each; counter wall_per_sim_s should stay flat with the length.
// Cost per step against rings is BM_StepVsRings (physics_bench.cpp).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>

#include "engine/factory.hpp"
#include "neural/circuits.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"
#include "physics/sine_driver.hpp"

namespace {

using namespace lockworm;

// Four copies of the network; every fourth synapse or junction of copy c
// goes to copy c + 1 instead (same partner index), so the copies interact.
neural::Network quadruple(const neural::Network& net) {
  neural::Network out = net;
  out.neurons.clear();
  out.chemical.clear();
  out.gap.clear();
  out.muscle.clear();
  const int n = static_cast<int>(net.neurons.size());
  for (int c = 0; c < 4; ++c) {
    for (neural::Neuron nr : net.neurons) {
      nr.name += "_copy" + std::to_string(c);
      out.neurons.push_back(nr);
    }
    const int next = ((c + 1) % 4) * n;
    int k = 0;
    for (neural::ChemicalSynapse s : net.chemical) {
      s.pre += (k++ % 4 == 0) ? next : c * n;
      s.post += c * n;
      out.chemical.push_back(s);
    }
    for (neural::GapJunction g : net.gap) {
      g.a += c * n;
      g.b += (k++ % 4 == 0) ? next : c * n;
      if (g.a != g.b) out.gap.push_back(g);
    }
    for (neural::NeuromuscularJunction m : net.muscle) {
      m.neuron += c * n;
      m.weight *= 0.25;  // the same total drive per muscle
      out.muscle.push_back(m);
    }
  }
  return out;
}

const neural::Network* network(int which, std::string& skip) {
  static const neural::Network motor = neural::motor_circuit().network;
  const std::filesystem::path dir = LOCKWORM_CONNECTOME_DIR;
  if (which == 0) return &motor;
  if (!std::filesystem::is_directory(dir)) {
    skip = "connectome tables not found (LOCKWORM_CONNECTOME_DIR)";
    return nullptr;
  }
  static const neural::Network connectome = neural::connectome_circuit(dir).network;
  static const neural::Network four = quadruple(connectome);
  return which == 1 ? &connectome : &four;
}

void BM_NetworkGrowth(benchmark::State& st) {
  const bool hls = st.range(0) == 1;
  const char* const names[] = {"motor-circuit", "connectome", "4x-connectome"};
  std::string skip;
  const neural::Network* net = network(static_cast<int>(st.range(1)), skip);
  if (!net) {
    st.SkipWithError(skip.c_str());
    return;
  }
  if (hls && static_cast<int>(net->neurons.size()) > hls::kMaxNeurons) {
    st.SkipWithError("beyond the engine's capacity (512 neurons): float only");
    return;
  }
  const auto backend = engine::make_backend(hls ? "hls" : "float", *net, 1e-3);
  // A steady drive on every neuron, so the step does the same work each time.
  for (int i = 0; i < backend->neuron_count(); ++i) backend->set_drive(i, 10.0);
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : st) backend->step();
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
  const double entries =
      static_cast<double>(net->chemical.size() + 2 * net->gap.size() + net->muscle.size());
  st.SetLabel(std::string(hls ? "hls/" : "float/") + names[st.range(1)]);
  st.counters["neurons"] = static_cast<double>(net->neurons.size());
  st.counters["entries"] = entries;
  st.counters["ns_per_entry"] = ns / (entries * static_cast<double>(st.iterations()));  // wall time
}
BENCHMARK(BM_NetworkGrowth)->ArgsProduct({{0, 1}, {0, 1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_RunLength(benchmark::State& st) {
  const double seconds = static_cast<double>(st.range(0)) * 1e-3;
  const physics::ModelParams params = physics::preset_seed2014();
  const physics::Model model = physics::Model::worm(params);
  const physics::SineDriverParams driver{};
  double wall = 0.0;
  for (auto _ : st) {
    physics::State state = model.initial_state(physics::Pose{});
    physics::Stepper stepper(model);
    const auto steps = static_cast<std::int64_t>(std::llround(seconds / params.dt));
    const auto start = std::chrono::steady_clock::now();
    for (std::int64_t k = 0; k < steps; ++k) {
      state.theta = physics::sine_theta(driver, state.time);
      stepper.step(state);
    }
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(state.x.data());
  }
  st.counters["sim_s"] = seconds;
  st.counters["wall_per_sim_s"] = wall / (seconds * static_cast<double>(st.iterations()));
}
BENCHMARK(BM_RunLength)->Arg(250)->Arg(1000)->Arg(4000)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
