// Stability of the closed loop at the neural extremes (issue 7): sensory
// inputs saturated for long stretches, muscle gain from 0 to 10x, an empty
// circuit (every neuron ablated). The body is the physiological preset lying
// on its left side, as in scenes/crawl-neural.json. Checks, independent of
// the stepper's divergence guard: the state stays finite, no node sinks
// below the floor beyond tolerance, the energy of the second half of the run
// does not exceed that of the first by more than a factor (a periodic or
// quiet loop keeps it near 1) or, without any activation, never exceeds its
// start (a passive body only dissipates); and rtl and hls stay bit-identical
// under saturation (their clipping of the V format is the same). Each case
// also runs with several neural steps sharing one physics step (the agar
// scenes' 4 ms under 1 ms, and further, docs/bridge.md).
// A DivergenceError is an accepted outcome only where stated.
#include <gtest/gtest.h>

#include <cstring>
#include <iostream>
#include <memory>
#include <string>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "engine/factory.hpp"
#include "run/run.hpp"
#include "scene/network_file.hpp"
#include "scene/scene.hpp"
#include "bridge/closed_loop.hpp"
#include "physics/forces.hpp"
#include "physics/model.hpp"
#include "physics/params.hpp"

namespace lockworm::neural {

using namespace lockworm::engine;
using namespace lockworm::bridge;
using namespace lockworm::stimuli;

namespace {

constexpr double kPenetrationTolerance = 1e-6;  // m, as in test_stability.cpp

struct LoopCase {
  std::string backend = "hls";
  double seconds = 1.0;
  double muscle_gain = 10.0;      // the physiological preset's
  double stretch_gain_mV = 110.0;
  double command_mV = 60.0;
  bool ablate_all = false;
  // Neural steps per physics step: the physics step is this many times the
  // preset's 1 ms neural step (1: one physics step per neural step).
  int shared = 1;
};

struct LoopResult {
  physics::VecX x;
  std::vector<double> potentials;
  std::int64_t saturations = 0;
  double max_penetration = 0.0;
  double e0 = 0.0;
  double e_max = 0.0;
  double first_half_max = 0.0;
  double second_half_max = 0.0;
};

LoopResult run_loop(const LoopCase& c) {
  physics::ModelParams params = physics::preset_physiological();
  const double neural_dt = params.dt;
  params.dt *= c.shared;
  const physics::Model model = physics::Model::worm(params);
  physics::Pose pose;
  pose.side = physics::LyingSide::left;
  physics::State state = model.initial_state(pose);
  physics::Stepper stepper(model);
  Circuit circuit = motor_circuit();
  if (c.ablate_all) {
    std::vector<std::string> names;
    for (const Neuron& n : circuit.network.neurons) names.push_back(n.name);
    ablate(circuit, names);
  }
  const auto engine = make_backend(c.backend, circuit.network, neural_dt);
  SensoryParams sp;
  sp.stretch_gain_mV = c.stretch_gain_mV;
  sp.command_mV = c.command_mV;
  SensoryEncoder encoder(model, circuit, sp);
  LoopSettings settings;
  settings.muscle_gain = c.muscle_gain;
  settings.neural_steps_per_physics_step = c.shared;
  ClosedLoop loop(model, state, stepper, *engine, encoder, settings);
  LoopResult r;
  r.e0 = physics::kinetic_energy(model, state.v) + physics::potential_energy(model, state.x, state.theta);
  r.e_max = r.e0;
  const auto steps = static_cast<std::int64_t>(std::llround(c.seconds / neural_dt));  // neural steps
  for (std::int64_t k = 0; k < steps; ++k) {
    loop.advance();
    if (!state.x.allFinite() || !state.v.allFinite()) {
      ADD_FAILURE() << "non-finite state at step " << k << " without a DivergenceError";
      break;
    }
    for (int i = 0; i < model.node_count(); ++i)
      r.max_penetration = std::max(r.max_penetration, params.floor_height - state.x[3 * i + 2]);
    if (k % 10 != 9) continue;
    const double e = physics::kinetic_energy(model, state.v) + physics::potential_energy(model, state.x, state.theta);
    r.e_max = std::max(r.e_max, e);
    double& half = 2 * (k + 1) <= steps ? r.first_half_max : r.second_half_max;
    half = std::max(half, e);
  }
  r.x = state.x;
  for (int i = 0; i < engine->neuron_count(); ++i) r.potentials.push_back(engine->potential_mV(i));
  r.saturations = engine->saturations();
  std::cout << "STABILITY neural " << c.backend << " " << c.seconds << " s gain " << c.muscle_gain << " stretch "
            << c.stretch_gain_mV << " mV command " << c.command_mV << " mV" << (c.ablate_all ? " ablated" : "")
            << " physics step " << params.dt * 1e3 << " ms"
            << ": completed; saturations " << r.saturations << ", max penetration " << r.max_penetration * 1e6
            << " um, energy growth " << (r.first_half_max > 0 ? r.second_half_max / r.first_half_max : 0.0)
            << std::endl;
  return r;
}

void expect_bounded(const LoopResult& r) {
  EXPECT_LE(r.max_penetration, kPenetrationTolerance);
  EXPECT_LT(r.second_half_max, 2.0 * r.first_half_max) << "energy grows from the first half of the run to the second";
}

// Drives far beyond the V format (+-128 mV): proprioception at the largest
// gain a scene allows and a 500 mV command, for the whole run. Both
// fixed-point twins clip the same way: the body and every potential stay
// bit-identical, and the loop stays bounded.
void saturated_rtl_equals_hls(double seconds, int shared = 1) {
  LoopCase c;
  c.stretch_gain_mV = 1e5;
  c.command_mV = 500.0;
  c.seconds = seconds;
  c.shared = shared;
  c.backend = "rtl";
  const LoopResult rtl = run_loop(c);
  c.backend = "hls";
  const LoopResult hls = run_loop(c);
  EXPECT_GT(hls.saturations, static_cast<std::int64_t>(seconds * 1000));  // saturated on every step
  EXPECT_EQ(rtl.saturations, hls.saturations);
  ASSERT_EQ(rtl.x.size(), hls.x.size());
  EXPECT_EQ(std::memcmp(rtl.x.data(), hls.x.data(), sizeof(double) * static_cast<std::size_t>(rtl.x.size())), 0);
  EXPECT_EQ(rtl.potentials, hls.potentials);
  expect_bounded(hls);
}

TEST(NeuralStabilityFast, SaturatedInputsRtlEqualsHls) { saturated_rtl_equals_hls(0.5); }
TEST(NeuralStabilityFull, SaturatedInputsRtlEqualsHls) { saturated_rtl_equals_hls(5.0); }
// The same with the agar scenes' 4 ms physics step under the 1 ms neural
// step: the mean theta of saturated steps is clipped alike on both twins.
TEST(NeuralStabilityFast, SaturatedInputsFourNeuralStepsPerPhysicsStepRtlEqualsHls) {
  saturated_rtl_equals_hls(0.5, 4);
}

// Up to ten neural steps per physics step (a 10 ms physics step, the
// largest solver.dt_s a scene allows, under the 1 ms neural step), on every
// backend: the loop either completes bounded or stops with the energy
// guard's error naming the step and the cure (measured: hls and rtl stop
// at physics step 83, 0.83 s, the step's energy error 0.041 of its scale;
// float at step 115, 0.012 of it).
TEST(NeuralStabilityFull, TenNeuralStepsPerPhysicsStepCompleteOrStopWithTheStep) {
  for (const char* backend : {"rtl", "hls", "float"}) {
    LoopCase c;
    c.backend = backend;
    c.shared = 10;
    c.seconds = 3.0;
    try {
      expect_bounded(run_loop(c));
    } catch (const physics::DivergenceError& e) {
      const std::string what = e.what();
      std::cout << "STABILITY neural " << backend << " 10 ms physics step: " << what << std::endl;
      EXPECT_NE(what.find("diverged at step " + std::to_string(e.step)), std::string::npos) << what;
      EXPECT_NE(what.find("smaller dt"), std::string::npos) << what;
    }
  }
}

// Muscle gain 0 (the body never moves by itself) and 10x the default.
TEST(NeuralStabilityFast, MuscleGainZeroIsPassive) {
  LoopCase c;
  c.muscle_gain = 0.0;
  const LoopResult r = run_loop(c);
  EXPECT_LE(r.e_max, r.e0 * (1.0 + 1e-9)) << "a passive body gained energy";
  expect_bounded(r);
}
TEST(NeuralStabilityFull, MuscleGainTenTimes) {
  LoopCase c;
  c.muscle_gain = 100.0;
  c.seconds = 4.0;
  expect_bounded(run_loop(c));
}

// Every neuron ablated: an empty network on every backend; the body gets
// theta = 0 and only settles.
void empty_circuit(const char* backend, double seconds) {
  LoopCase c;
  c.backend = backend;
  c.ablate_all = true;
  c.seconds = seconds;
  const LoopResult r = run_loop(c);
  EXPECT_TRUE(r.potentials.empty());
  EXPECT_LE(r.e_max, r.e0 * (1.0 + 1e-9)) << "a passive body gained energy";
  expect_bounded(r);
}
TEST(NeuralStabilityFast, EmptyCircuitEveryBackend) {
  for (const char* b : {"rtl", "hls", "float"}) empty_circuit(b, 0.2);
}
TEST(NeuralStabilityFull, EmptyCircuitLong) {
  for (const char* b : {"rtl", "hls", "float"}) empty_circuit(b, 5.0);
}

// The shipped crawl with ten times its muscle gain on a 4 ms physics step
// under its 1 ms neural step: the linearised step misses how fast the
// strongly driven springs change, and the energy guard stops the run at
// the step where that happens (measured: step 6, t = 0.024 s), naming it
// and the cure; nothing is left of the run's output.
TEST(NeuralStabilityFast, StrongMusclesOnALongSharedPhysicsStepStopWithTheStep) {
  const std::filesystem::path out = std::filesystem::path(::testing::TempDir()) / "lockworm-stability-shared-4ms";
  std::filesystem::remove_all(out);
  const scene::Scene scene =
      scene::load_scene(std::filesystem::path(LOCKWORM_SCENES_DIR) / "crawl-neural.json",
                        {"solver.dt_s=0.004", "run.trajectory_every=4", "run.duration_s=1", "driver.muscle_gain=20000"});
  ASSERT_EQ(scene::step_ratio(scene).neural_per_physics, 4);
  run::RunOptions options;
  options.backend = "hls";
  try {
    run::run_scene(scene, out, options);
    ADD_FAILURE() << "ten times the muscle gain on a 4 ms step completed: not an extreme any more";
  } catch (const physics::DivergenceError& e) {
    const std::string what = e.what();
    std::cout << "STABILITY neural 4 ms physics step, gain 10x: " << what << std::endl;
    EXPECT_GT(e.step, 0);
    EXPECT_NE(what.find("diverged at step " + std::to_string(e.step)), std::string::npos) << what;
    EXPECT_NE(what.find("smaller dt"), std::string::npos) << what;
  }
  EXPECT_FALSE(std::filesystem::exists(out)) << "a stopped run leaves no output";
}

// Networks that come as files (scene/network_file.hpp, scene/neuroml.hpp)
// run through the whole program, as a user's would.
namespace fs = std::filesystem;

std::string file_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The crawl scene's body with `network` as driver.network, for 0.2 s.
scene::Scene network_scene(const std::string& network) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "worm": {"preset": "physiological", "rings": 25, "nodes_per_ring": 4, "lying_on": "left"},
    "medium": {"floor": true, "drag_normal_pa_s": 128, "drag_ratio": 40},
    "driver": {"type": "neural", "backend": "hls", "command": "forward", "command_mV": 60},
    "run": {"duration_s": 0.2, "trajectory_every": 10}})");
  j["driver"]["network"] = network;
  return scene::parse_scene(j, "network-cell.json");
}

fs::path fresh(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("lockworm-stability-" + name);
  fs::remove_all(p);
  return p;
}

// A network file can hold conductances that make forward Euler overshoot:
// here every synapse and junction of the motor circuit at 1.5 nS on 1 pF,
// so a neuron's per-step gain dt (gL + sum g) / C reaches about 3. Each
// entry fits the engine's K format, so the file is accepted. float stops
// with an error naming the step and the neuron, leaving no output; the
// fixed-point engines saturate V at the format's limits and complete,
// bit-identical to each other.
TEST(NeuralStabilityFast, OvershootingNetworkFileStopsOnFloatAndSaturatesTheEngines) {
  Circuit c = motor_circuit();
  for (ChemicalSynapse& syn : c.network.chemical) syn.conductance_nS = 1.5;
  for (GapJunction& g : c.network.gap) g.conductance_nS = 1.5;
  const fs::path file = fs::path(::testing::TempDir()) / "lockworm-stability-overshoot.json";
  {
    std::ofstream out(file);
    scene::write_network(c, "the motor circuit with every conductance at 1.5 nS", out);
  }
  const scene::Scene scene = network_scene(file.string());
  run::RunOptions options;
  options.backend = "float";
  const fs::path float_out = fresh("overshoot-float");
  try {
    run::run_scene(scene, float_out, options);
    ADD_FAILURE() << "the float backend completed a diverging network";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("neural step "), std::string::npos) << what;
    EXPECT_NE(what.find("forward Euler diverged"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(float_out)) << "a stopped run leaves no output";
  std::string neurons[2];
  int k = 0;
  for (const char* backend : {"rtl", "hls"}) {
    options.backend = backend;
    const fs::path out = fresh(std::string("overshoot-") + backend);
    run::run_scene(scene, out, options);
    neurons[k++] = file_bytes(out / "neurons.csv");
    const std::string trajectory = file_bytes(out / "trajectory.csv");
    EXPECT_EQ(trajectory.find("nan"), std::string::npos) << backend;
    EXPECT_EQ(trajectory.find("inf"), std::string::npos) << backend;
    fs::remove_all(out);
  }
  EXPECT_NE(neurons[1].find(",-128,"), std::string::npos) << "no neuron reached the V format's limit: not an extreme";
  EXPECT_EQ(neurons[0], neurons[1]) << "rtl and hls saturate the same way";
  fs::remove(file);
}

// A NeuroML2 import (two cells and a muscle, c302's shape) in closed loop on
// every backend: each completes, and rtl and hls agree bit for bit.
TEST(NeuralStabilityFast, ImportedNeuromlNetworkEveryBackend) {
  const scene::Scene scene = network_scene(LOCKWORM_TEST_DATA "/neuroml/two-cells.nml");
  std::string neurons[3];
  int k = 0;
  for (const char* backend : {"rtl", "hls", "float"}) {
    run::RunOptions options;
    options.backend = backend;
    const fs::path out = fresh(std::string("neuroml-") + backend);
    run::run_scene(scene, out, options);
    neurons[k++] = file_bytes(out / "neurons.csv");
    fs::remove_all(out);
  }
  EXPECT_EQ(neurons[0], neurons[1]);
  EXPECT_FALSE(neurons[2].empty());
}

}  // namespace
}  // namespace lockworm::neural
