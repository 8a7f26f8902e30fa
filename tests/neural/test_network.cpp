// The engine's dynamics against analytic references, through the network
// compiler: leak relaxation against the exact forward-Euler recurrence and
// the continuous solution, gap-coupled neurons converging to their mean, a
// chemical synapse's steady state, the bistable neuron's hysteresis, and the
// muscle low-pass. The HLS kernel is the engine here; test_engine.cpp shows
// the RTL is identical to it.
#include <gtest/gtest.h>

#include <cmath>

#include "neural/network.hpp"
#include "tests/neural/single_neuron.hpp"
#include "hls/lw_host_port.hpp"

namespace lockworm::neural {
namespace {

double v_mV(const hls::EngineState& s, int i) { return from_v(s.v[i]); }

// The engine rounds each step's change to 1 LSB of V (1/256 mV), so a neuron
// with leak gain k stops moving once k*|V* - V| < 1/2 LSB: it settles
// anywhere within 1/(2k) LSB of its fixed point. That dead band is the
// format's steady-state precision (docs/neural-engine.md).
double dead_band_mV(double k) { return (0.5 / k + 1.0) / 256.0; }

using test::single_neuron;

TEST(NetworkDynamics, LeakRelaxesLikeForwardEuler) {
  const double dt = 1e-3;  // tau = C/gL = 10 ms
  Network net = single_neuron(1.0, 0.1, -60.0);
  CompiledNetwork img = compile(net, dt);
  img.state->v[0] = to_v(0.0);
  const double k = dt * 0.1 / 1.0 * 1e3;
  double euler = 0.0;
  for (int n = 1; n <= 200; ++n) {
    hls::engine_step(*img.config, *img.state);
    euler += k * (-60.0 - euler);
    const double exact = -60.0 + 60.0 * std::exp(-n * dt / 0.010);
    // Fixed point tracks the double-precision recurrence to its dead band...
    ASSERT_NEAR(v_mV(*img.state, 0), euler, dead_band_mV(k)) << "step " << n;
    // ...and forward Euler at dt = tau/10 stays within its own O(dt) error.
    ASSERT_NEAR(v_mV(*img.state, 0), exact, 2.5) << "step " << n;
  }
  EXPECT_NEAR(v_mV(*img.state, 0), -60.0, dead_band_mV(k));
}

TEST(NetworkDynamics, ExternalDriveShiftsTheRestingPotential) {
  Network net = single_neuron(1.0, 0.1, -60.0);
  CompiledNetwork img = compile(net, 1e-3);
  img.state->i_ext[0] = to_v(25.0);  // I/gL = 25 mV
  for (int n = 0; n < 400; ++n) hls::engine_step(*img.config, *img.state);
  EXPECT_NEAR(v_mV(*img.state, 0), -35.0, dead_band_mV(0.1));
}

TEST(NetworkDynamics, GapJunctionEqualisesToTheMean) {
  Network net;
  net.muscle_count = 0;
  net.neurons = {{"A", NeuronModel::graded, 1.0, 0.0, 0.0}, {"B", NeuronModel::graded, 1.0, 0.0, 0.0}};
  net.gap.push_back({0, 1, 0.05});
  CompiledNetwork img = compile(net, 1e-3);
  img.state->v[0] = to_v(-50.0);
  img.state->v[1] = to_v(10.0);
  // The difference decays by (1 - 2k) per step; the sum is conserved.
  const double k = 0.05;
  for (int n = 1; n <= 60; ++n) {
    hls::engine_step(*img.config, *img.state);
    const double diff = 60.0 * std::pow(1.0 - 2.0 * k, n);
    ASSERT_NEAR(v_mV(*img.state, 1) - v_mV(*img.state, 0), diff, 0.05) << n;
    ASSERT_NEAR(v_mV(*img.state, 1) + v_mV(*img.state, 0), -40.0, 0.05) << n;
  }
}

TEST(NetworkDynamics, ChemicalSynapseSteadyState) {
  // Presynaptic neuron held at a potential where s(V) = 1/2 (the sigmoid's
  // half point), postsynaptic neuron with leak: V* = (gL EL + g s E)/(gL + g s).
  Network net;
  net.muscle_count = 0;
  net.sigmoid_half_mV = -20.0;
  net.neurons = {{"PRE", NeuronModel::graded, 1.0, 0.0, -20.0}, {"POST", NeuronModel::graded, 1.0, 0.1, -60.0}};
  net.excitatory_reversal_mV = 0.0;
  net.chemical.push_back({0, 1, SynapseClass::excitatory, 0.2});
  CompiledNetwork img = compile(net, 1e-3);
  img.state->v[0] = to_v(-20.0);
  for (int n = 0; n < 600; ++n) hls::engine_step(*img.config, *img.state);
  // The table is sampled at bin centres: s at -19.5 mV, not exactly 1/2.
  const double s = 1.0 / (1.0 + std::exp(-(-19.5 + 20.0) / net.sigmoid_slope_mV));
  const double want = (0.1 * -60.0 + 0.2 * s * 0.0) / (0.1 + 0.2 * s);
  EXPECT_NEAR(v_mV(*img.state, 1), want, 0.1);
  EXPECT_NEAR(v_mV(*img.state, 0), -20.0, 1e-9);
}

TEST(NetworkDynamics, InhibitorySynapsePullsTowardsItsReversal) {
  Network net;
  net.muscle_count = 0;
  net.neurons = {{"PRE", NeuronModel::graded, 1.0, 0.0, 40.0}, {"POST", NeuronModel::graded, 1.0, 0.01, -30.0}};
  net.chemical.push_back({0, 1, SynapseClass::inhibitory, 0.5});
  CompiledNetwork img = compile(net, 1e-3);
  for (int n = 0; n < 400; ++n) hls::engine_step(*img.config, *img.state);
  EXPECT_LT(v_mV(*img.state, 1), -65.0);
  EXPECT_GE(v_mV(*img.state, 1), net.inhibitory_reversal_mV - 0.1);
}

TEST(NetworkDynamics, BistableNeuronHasHysteresis) {
  Network net = single_neuron(1.0, 0.5, -40.0);
  net.neurons[0].model = NeuronModel::bistable;
  net.neurons[0].on_mV = -20.0;
  net.neurons[0].off_mV = -30.0;
  CompiledNetwork img = compile(net, 1e-3);
  hls::EngineState& s = *img.state;
  const auto settle = [&](double drive) {
    s.i_ext[0] = to_v(drive);
    for (int n = 0; n < 100; ++n) hls::engine_step(*img.config, s);
    return s.on[0] != 0;
  };
  // V settles at rest + drive; the latch changes only past its thresholds.
  EXPECT_FALSE(settle(5.0));   // -35 mV
  EXPECT_FALSE(settle(15.0));  // -25 mV: between the thresholds, still off
  EXPECT_TRUE(settle(25.0));   // -15 mV: on
  EXPECT_TRUE(settle(15.0));   // -25 mV: between, stays on
  EXPECT_FALSE(settle(5.0));   // -35 mV: off
  // Its synapses see exactly 0 or 1.
  EXPECT_EQ(hls::neuron_output(*img.config, 0, s.v[0], false), 0);
  EXPECT_EQ(hls::neuron_output(*img.config, 0, s.v[0], true), hls::kKOne);
}

TEST(NetworkDynamics, MuscleLowPassAndClamps) {
  Network net = single_neuron(1.0, 0.0, 50.0);  // output s(50 mV) ~ 1
  net.muscle_count = 2;
  net.muscle_tau_s = 0.1;
  net.theta_max = 0.8;
  net.muscle.push_back({0, 0, 0.5});
  net.muscle.push_back({0, 1, -0.5});  // inhibitory: theta never goes negative
  CompiledNetwork img = compile(net, 1e-3);
  const double s = 1.0 / (1.0 + std::exp(-(50.5 + 35.0) / 8.0));
  double theta = 0.0;
  for (int n = 1; n <= 300; ++n) {
    hls::engine_step(*img.config, *img.state);
    theta += 0.01 * (0.5 * s - theta);
    ASSERT_NEAR(from_k(img.state->theta[0]), theta, 2e-3) << n;
    ASSERT_EQ(img.state->theta[1], 0) << n;
  }
  net.muscle[0].weight = 1.5;  // drive above theta_max: clamped
  CompiledNetwork big = compile(net, 1e-3);
  for (int n = 0; n < 2000; ++n) hls::engine_step(*big.config, *big.state);
  EXPECT_EQ(big.state->theta[0], to_k(0.8));
}

TEST(NetworkCompile, RejectsWhatTheFormatsCannotHold) {
  Network net = single_neuron(1.0, 0.1, -60.0);
  EXPECT_THROW(
      {
        try {
          compile(net, 0.05);  // dt*gL/C = 5
        } catch (const NetworkError& e) {
          EXPECT_NE(std::string(e.what()).find("neuron A: leak gain"), std::string::npos) << e.what();
          EXPECT_NE(std::string(e.what()).find("smaller neural dt"), std::string::npos) << e.what();
          throw;
        }
      },
      NetworkError);
  net.neurons[0].rest_mV = -200.0;
  EXPECT_THROW(compile(net, 1e-3), NetworkError);
  net.neurons[0].rest_mV = -60.0;
  net.chemical.push_back({0, 3, SynapseClass::excitatory, 1.0});
  EXPECT_THROW(compile(net, 1e-3), NetworkError);
  net.chemical.clear();
  net.neurons.resize(hls::kMaxNeurons + 1, net.neurons[0]);
  EXPECT_THROW(compile(net, 1e-3), NetworkError);
}

TEST(NetworkCompile, EntriesAreSortedByTargetAndLoadable) {
  Network net;
  net.muscle_count = 3;
  net.neurons = {{"A"}, {"B"}, {"C"}};
  net.chemical = {{0, 2, SynapseClass::excitatory, 0.1}, {1, 0, SynapseClass::inhibitory, 0.1}};
  net.gap = {{0, 1, 0.1}};
  net.muscle = {{2, 1, 0.3}, {0, 1, 0.2}};
  CompiledNetwork img = compile(net, 1e-3);
  const hls::EngineConfig& c = *img.config;
  EXPECT_EQ(c.row_end[0], 2);  // B->A inhibitory, gap B
  EXPECT_EQ(c.row_end[1], 3);  // gap A
  EXPECT_EQ(c.row_end[2], 4);  // A->C
  EXPECT_EQ(c.muscle_row_end[0], 4);
  EXPECT_EQ(c.muscle_row_end[1], 6);
  EXPECT_EQ(c.muscle_row_end[2], 6);
  EXPECT_EQ(hls::entry_kind(c.entry[0]), hls::kKindInh);
  EXPECT_EQ(hls::entry_kind(c.entry[1]), hls::kKindGap);
  EXPECT_EQ(hls::entry_index(c.entry[1]), 1);
  EXPECT_EQ(hls::entries_visited(c), 6);
  // Rows of 2, 1, 1 | 0, 2, 0 entries: one cycle per pair, one marker per
  // row (an odd row's last entry goes with it), and the fixed overhead.
  EXPECT_EQ(hls::step_cycles(c), (1u + 0 + 0) + (0 + 1 + 0) + 3 + 3 + hls::kStepOverheadCycles);
}

}  // namespace
}  // namespace lockworm::neural
