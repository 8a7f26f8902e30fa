// Cost of one physics step and the realtime factor (simulated seconds per
// wall-clock second) of the worm model. Each case times single steps from a
// worm that is already crawling with its floor contacts established:
//  - BM_PhysicsStep/<integrator>: the default body (25 rings x 4 nodes,
//    seed2014 preset, lying on its belly, seed sine driver), after 0.5 s of
//    crawling with that same integrator. The implicit integrators step with
//    the preset's dt = 1 ms; symplectic Euler is run with dt = 1 us.
//  - BM_StepVsRings/<integrator>/<rings>: the same worm with 25..200 rings.
//    To keep the run short, every body size crawls 0.1 s with CHOLMOD once
//    and both implicit integrators time their steps from that state (they
//    solve the same implicit Euler system).
// Warmed states are computed once and reused by the repeated runs Google
// Benchmark makes while it picks the iteration count. Results and how to
// reproduce them: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "physics/integrator.hpp"
#include "physics/model.hpp"
#include "physics/params.hpp"
#include "physics/sine_driver.hpp"

namespace {

using lockworm::physics::DivergenceError;
using lockworm::physics::IntegratorKind;
using lockworm::physics::Model;
using lockworm::physics::ModelParams;
using lockworm::physics::Pose;
using lockworm::physics::SineDriverParams;
using lockworm::physics::State;
using lockworm::physics::Stepper;

constexpr int kDefaultRings = 25;
constexpr double kImplicitDt = 1.0e-3;      // s, the preset's step
constexpr double kSymplecticDt = 1.0e-6;    // s; explicit stepping is unstable at 1 ms
constexpr double kDefaultWarmup = 0.5;      // s of simulated time
constexpr double kSweepWarmup = 0.1;        // s; contacts are established after a few steps

// The seed's driver: C = 2000, T = 2 s, wave running head to tail.
const SineDriverParams kDriver{};

using Key = std::tuple<IntegratorKind, int, double>;  // integrator, rings, dt

// One model per (integrator, rings, dt), alive for the whole run because
// every Stepper refers to its model.
const Model& model_for(IntegratorKind integrator, int rings, double dt) {
  static std::map<Key, std::unique_ptr<Model>> models;
  std::unique_ptr<Model>& m = models[Key{integrator, rings, dt}];
  if (!m) {
    ModelParams p = lockworm::physics::preset_seed2014();
    p.integrator = integrator;
    p.dt = dt;
    p.body.rings = rings;
    p.body.nodes_per_ring = 4;
    m = std::make_unique<Model>(Model::worm(p));
  }
  return *m;
}

void advance(Stepper& stepper, State& state) {
  state.theta = lockworm::physics::sine_theta(kDriver, state.time);
  stepper.step(state);
}

struct Warmed {
  State state;
  std::string error;  // set when the warm-up diverged
};

// The state after `seconds` of crawling from the default pose (the seed
// preset lies on its belly) with the given integrator and dt.
const Warmed& warmed(IntegratorKind integrator, int rings, double dt, double seconds) {
  static std::map<std::tuple<IntegratorKind, int, double, double>, Warmed> cache;
  const auto key = std::make_tuple(integrator, rings, dt, seconds);
  const auto found = cache.find(key);
  if (found != cache.end()) return found->second;

  const Model& model = model_for(integrator, rings, dt);
  Warmed w;
  w.state = model.initial_state(Pose{});
  try {
    Stepper stepper(model);
    const auto steps = static_cast<std::int64_t>(std::llround(seconds / dt));
    for (std::int64_t k = 0; k < steps; ++k) advance(stepper, w.state);
  } catch (const DivergenceError& e) {
    w.error = std::string("diverged during the warm-up: ") + e.what();
  }
  return cache.emplace(key, std::move(w)).first->second;
}

// Times single steps of `integrator` from the warmed state.
void time_steps(benchmark::State& bs, IntegratorKind integrator, int rings, double dt, const Warmed& warm) {
  if (!warm.error.empty()) {
    bs.SkipWithError(warm.error.c_str());
    return;
  }
  const Model& model = model_for(integrator, rings, dt);
  State state = warm.state;
  Stepper stepper(model);
  double linear_iterations = 0.0;
  double contacts = 0.0;
  double sweeps = 0.0;
  try {
    // Untimed first step of the fresh Stepper: one-off set-up such as
    // CHOLMOD's symbolic analysis of the sparsity pattern.
    advance(stepper, state);
    for (auto _ : bs) {
      advance(stepper, state);
      benchmark::DoNotOptimize(state);
      benchmark::ClobberMemory();
      linear_iterations += state.linear_iterations;
      contacts += static_cast<double>(state.contact_nodes.size());
      sweeps += state.contact_sweeps;
    }
  } catch (const DivergenceError& e) {
    const std::string error = std::string("diverged: ") + e.what();
    bs.SkipWithError(error.c_str());
    return;
  }
  const auto n = static_cast<double>(bs.iterations());
  // Rates are divided by the measured time, wall-clock time with UseRealTime().
  bs.counters["realtime_factor"] = benchmark::Counter(n * dt, benchmark::Counter::kIsRate);
  bs.counters["steps_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  bs.counters["nodes"] = model.node_count();
  bs.counters["contacts"] = contacts / n;  // mean floor contacts per step
  // Mean projected Gauss-Seidel sweeps per step (capped by the preset's
  // contact_iterations): with the contact operator cheap, the sweeps are a
  // large share of the step.
  bs.counters["sweeps"] = sweeps / n;
  // Free-motion CG iterations per step (the contact stage uses CHOLMOD).
  if (integrator == IntegratorKind::implicit_euler_cg) bs.counters["cg_iters"] = linear_iterations / n;
}

void BM_PhysicsStep(benchmark::State& bs, IntegratorKind integrator) {
  const double dt = integrator == IntegratorKind::symplectic_euler ? kSymplecticDt : kImplicitDt;
  time_steps(bs, integrator, kDefaultRings, dt, warmed(integrator, kDefaultRings, dt, kDefaultWarmup));
}

void BM_StepVsRings(benchmark::State& bs, IntegratorKind integrator) {
  const int rings = static_cast<int>(bs.range(0));
  time_steps(bs, integrator, rings, kImplicitDt,
             warmed(IntegratorKind::implicit_euler_cholmod, rings, kImplicitDt, kSweepWarmup));
}

}  // namespace

BENCHMARK_CAPTURE(BM_PhysicsStep, implicit_euler_cholmod, IntegratorKind::implicit_euler_cholmod)
    ->Unit(benchmark::kMicrosecond)->UseRealTime()->MinTime(1.0);
BENCHMARK_CAPTURE(BM_PhysicsStep, implicit_euler_cg, IntegratorKind::implicit_euler_cg)
    ->Unit(benchmark::kMicrosecond)->UseRealTime()->MinTime(1.0);
BENCHMARK_CAPTURE(BM_PhysicsStep, symplectic_euler, IntegratorKind::symplectic_euler)
    ->Unit(benchmark::kMicrosecond)->UseRealTime()->MinTime(1.0);

BENCHMARK_CAPTURE(BM_StepVsRings, implicit_euler_cholmod, IntegratorKind::implicit_euler_cholmod)
    ->Arg(25)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK_CAPTURE(BM_StepVsRings, implicit_euler_cg, IntegratorKind::implicit_euler_cg)
    ->Arg(25)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

BENCHMARK_MAIN();
