// The float backend: the engine's equations in double precision. First
// against the analytic recurrences test_network.cpp holds the fixed-point
// engine to, but to 1e-9 instead of a dead band; then against the hls
// backend on random networks, which measures the fixed-point engine's
// quantisation error (the number this backend exists to provide).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/backend.hpp"
#include "tests/neural/single_neuron.hpp"
#include "hls/lw_host_port.hpp"

namespace lockworm::neural {

using namespace lockworm::engine;

namespace {

double logistic(double v, const Network& net) {
  return 1.0 / (1.0 + std::exp(-(v - net.sigmoid_half_mV) / net.sigmoid_slope_mV));
}

using test::single_neuron;

TEST(FloatBackend, IdentityAndInitialState) {
  Network net;
  net.muscle_count = 3;
  net.neurons = {{"A", NeuronModel::graded, 1.0, 0.1, -42.0}, {"B", NeuronModel::bistable, 2.0, 0.1, -10.0}};
  const auto b = make_float_backend(net, 1e-3);
  EXPECT_EQ(b->name(), "float");
  EXPECT_EQ(b->neuron_count(), 2);
  EXPECT_EQ(b->muscle_count(), 3);
  EXPECT_EQ(b->potential_mV(0), -42.0);
  // At rest above its on threshold, but a latch starts off unless initially_on says otherwise.
  EXPECT_EQ(b->potential_mV(1), -10.0);
  EXPECT_FALSE(b->latched(1));
  for (int m = 0; m < 3; ++m) EXPECT_EQ(b->theta(m), 0.0);
  b->set_drive(0, 1e6);  // far beyond the V format: nothing saturates here
  b->step();
  EXPECT_EQ(b->saturations(), 0);
  EXPECT_EQ(b->last_step_cycles(), 0u);
  EXPECT_TRUE(b->latched(1));   // the first step switches it on
  EXPECT_FALSE(b->latched(0));  // graded neurons never latch
}

TEST(FloatBackend, StartsFromTheStateCompileLoads) {
  Network net;
  net.muscle_count = 0;
  net.neurons = {{"A", NeuronModel::graded, 1.0, 0.1, -42.0},
                 {"B", NeuronModel::bistable, 1.0, 0.1, -45.0},
                 {"C", NeuronModel::graded, 1.0, 0.1, -42.0}};
  net.neurons[1].initially_on = true;
  net.neurons[2].initial_mV = 12.5;
  net.neurons[2].initially_on = true;  // ignored: graded neurons have no latch
  const auto b = make_float_backend(net, 1e-3);
  const CompiledNetwork img = compile(net, 1e-3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(b->potential_mV(i), from_v(img.state->v[i])) << i;  // all three are exact in Q7.8
    EXPECT_EQ(b->latched(i), img.state->on[i] != 0) << i;
  }
  EXPECT_EQ(b->potential_mV(2), 12.5);
  EXPECT_TRUE(b->latched(1));
  EXPECT_FALSE(b->latched(2));
  // The initial latch is only a starting point: at -45 mV, below off, the first step clears it.
  b->step();
  EXPECT_FALSE(b->latched(1));
  net.neurons[2].initial_mV = std::numeric_limits<double>::infinity();
  EXPECT_THROW(make_float_backend(net, 1e-3), NetworkError);
}

// Forward Euler with a per-step gain above 2 oscillates with growing
// amplitude: the backend stops with an error naming the neuron instead of
// handing out ever larger potentials.
TEST(FloatBackend, DivergingEulerStepIsAnError) {
  const Network net = single_neuron(1.0, 3.0, -60.0);  // k = dt gL / C = 3 at 1 ms
  const auto b = make_float_backend(net, 1e-3);
  b->set_drive(0, 10.0);
  try {
    for (int i = 0; i < 100; ++i) b->step();
    FAIL() << "no error; V = " << b->potential_mV(0);
  } catch (const NeuralDivergenceError& e) {
    EXPECT_NE(std::string(e.what()).find(net.neurons[0].name + " reached V = "), std::string::npos) << e.what();
  }
  // At k = 0.3 the same neuron settles.
  const auto stable = make_float_backend(single_neuron(1.0, 0.3, -60.0), 1e-3);
  for (int i = 0; i < 1000; ++i) stable->step();
  EXPECT_NEAR(stable->potential_mV(0), -60.0, 1e-9);
}

TEST(FloatBackend, LeakRelaxesByTheExactRecurrence) {
  const double dt = 1e-3;
  const Network net = single_neuron(1.0, 0.1, -60.0);
  const double k = dt * 0.1 / 1.0 * 1e3;  // dt*gL/C
  const auto b = make_float_backend(net, dt);
  double v = -60.0;
  double drive = 45.0;
  b->set_drive(0, drive);
  for (int n = 1; n <= 400; ++n) {
    if (n == 201) {  // relax back down too, from wherever it got to
      drive = -20.0;
      b->set_drive(0, drive);
    }
    b->step();
    v += k * (-60.0 + drive - v);
    ASSERT_NEAR(b->potential_mV(0), v, 1e-9) << "step " << n;
  }
  // Closed form of the second leg: the gap to the new fixed point shrinks by (1 - k).
  const double v200 = -60.0 + 45.0 * (1.0 - std::pow(1.0 - k, 200));
  EXPECT_NEAR(b->potential_mV(0), -80.0 + (v200 + 80.0) * std::pow(1.0 - k, 200), 1e-9);
}

TEST(FloatBackend, GapPairEqualisesByTheExactLaw) {
  // No leak, so each neuron starts at its rest potential and only the gap acts.
  Network net;
  net.muscle_count = 0;
  net.neurons = {{"A", NeuronModel::graded, 1.0, 0.0, -50.0}, {"B", NeuronModel::graded, 1.0, 0.0, 10.0}};
  net.gap.push_back({0, 1, 0.05});
  const double k = 1e-3 * 0.05 / 1.0 * 1e3;
  const auto b = make_float_backend(net, 1e-3);
  for (int n = 1; n <= 200; ++n) {
    b->step();
    ASSERT_NEAR(b->potential_mV(1) - b->potential_mV(0), 60.0 * std::pow(1.0 - 2.0 * k, n), 1e-9) << n;
    ASSERT_NEAR(b->potential_mV(1) + b->potential_mV(0), -40.0, 1e-9) << n;
  }

  // Unequal capacitances: each side moves by its own gain dt*g/C, the
  // difference decays by (1 - kA - kB), and the charge C_A V_A + C_B V_B is conserved.
  net.neurons[1].capacitance_pF = 4.0;
  const double ka = 0.05, kb = 0.05 / 4.0;
  const auto u = make_float_backend(net, 1e-3);
  for (int n = 1; n <= 200; ++n) {
    u->step();
    ASSERT_NEAR(u->potential_mV(1) - u->potential_mV(0), 60.0 * std::pow(1.0 - ka - kb, n), 1e-9) << n;
    ASSERT_NEAR(1.0 * u->potential_mV(0) + 4.0 * u->potential_mV(1), -50.0 + 40.0, 1e-9) << n;
  }
}

TEST(FloatBackend, BistableHysteresisAndExactOutput) {
  Network net = single_neuron(1.0, 0.5, -40.0);
  net.neurons[0].model = NeuronModel::bistable;
  net.neurons[0].on_mV = -20.0;
  net.neurons[0].off_mV = -30.0;
  // a = dt/tau = 1 makes theta the drive itself: theta = 0.5 * out(neuron).
  net.muscle_count = 1;
  net.muscle_tau_s = 1e-3;
  net.muscle.push_back({0, 0, 0.5});
  const auto b = make_float_backend(net, 1e-3);
  const auto settle = [&](double drive) {
    b->set_drive(0, drive);
    for (int n = 0; n < 100; ++n) b->step();
    return b->latched(0);
  };
  EXPECT_FALSE(settle(5.0));   // -35 mV
  EXPECT_EQ(b->theta(0), 0.0);
  EXPECT_FALSE(settle(15.0));  // -25 mV: between the thresholds, still off
  EXPECT_EQ(b->theta(0), 0.0);  // s(-25 mV) would be 0.78: the latch, not s(V), is seen
  EXPECT_TRUE(settle(25.0));   // -15 mV: on
  EXPECT_EQ(b->theta(0), 0.5);
  EXPECT_TRUE(settle(15.0));   // -25 mV: between, stays on
  EXPECT_EQ(b->theta(0), 0.5);
  EXPECT_FALSE(settle(5.0));   // -35 mV: off
  EXPECT_EQ(b->theta(0), 0.0);

  // The thresholds are inclusive. With k_L = 1 a step lands exactly on
  // rest + drive, so V can be put exactly on a threshold.
  Network edge = single_neuron(1.0, 1.0, -40.0);
  edge.neurons[0].model = NeuronModel::bistable;
  edge.neurons[0].on_mV = -20.0;
  edge.neurons[0].off_mV = -30.0;
  const auto e = make_float_backend(edge, 1e-3);
  const auto land = [&](double drive, double want) {
    e->set_drive(0, drive);
    e->step();
    EXPECT_EQ(e->potential_mV(0), want);
    return e->latched(0);
  };
  EXPECT_TRUE(land(20.0, -20.0));   // at on: on
  EXPECT_TRUE(land(15.0, -25.0));
  EXPECT_FALSE(land(10.0, -30.0));  // at off: off
  EXPECT_FALSE(land(15.0, -25.0));
}

TEST(FloatBackend, GradedOutputIsTheExactLogistic) {
  // Not the engine's table: that would give s at the bin centre, -19.5 mV.
  Network net = single_neuron(1.0, 0.1, -20.0);
  net.muscle_count = 1;
  net.muscle_tau_s = 1e-3;
  net.muscle.push_back({0, 0, 1.0});
  const auto b = make_float_backend(net, 1e-3);
  b->step();
  EXPECT_NEAR(b->theta(0), logistic(-20.0, net), 1e-12);
}

TEST(FloatBackend, MuscleLowPassFollowsTheRecurrenceAndClamps) {
  Network net = single_neuron(1.0, 0.0, 50.0);
  net.neurons.push_back({"B", NeuronModel::graded, 1.0, 0.0, -60.0});
  net.muscle_count = 3;
  net.muscle_tau_s = 0.1;
  net.theta_max = 0.8;
  net.muscle = {{0, 0, 0.5}, {0, 1, -0.5}, {0, 2, 1.5}, {1, 2, -0.4}};
  const auto b = make_float_backend(net, 1e-3);
  const double a = 1e-3 / 0.1;
  const double sa = logistic(50.0, net), sb = logistic(-60.0, net);
  double t0 = 0.0, t2 = 0.0;
  bool clamped = false;
  for (int n = 1; n <= 2000; ++n) {
    b->step();
    t0 += a * (0.5 * sa - t0);
    t2 = std::min(std::max(t2 + a * (1.5 * sa - 0.4 * sb - t2), 0.0), 0.8);
    clamped = clamped || t2 == 0.8;
    ASSERT_NEAR(b->theta(0), t0, 1e-12) << n;
    ASSERT_EQ(b->theta(1), 0.0) << n;  // inhibitory only: never below 0
    ASSERT_NEAR(b->theta(2), t2, 1e-12) << n;
  }
  EXPECT_TRUE(clamped);
  EXPECT_EQ(b->theta(2), 0.8);

  // Clamp order: 0 first, then theta_max, so theta_max = 0 holds theta at 0.
  net.theta_max = 0.0;
  const auto z = make_float_backend(net, 1e-3);
  for (int n = 0; n < 10; ++n) z->step();
  EXPECT_EQ(z->theta(0), 0.0);
}

TEST(FloatBackend, NeuronsReadTheOldStateAndMusclesTheNew) {
  // A and B excite each other; C's leak is driven. One step by hand, every
  // term from the old state; then theta from the new one.
  Network net;
  net.muscle_count = 1;
  net.muscle_tau_s = 1e-3;  // theta = drive
  net.neurons = {{"A", NeuronModel::graded, 1.0, 0.1, -30.0},
                 {"B", NeuronModel::graded, 2.0, 0.2, -50.0},
                 {"C", NeuronModel::graded, 1.0, 0.05, -40.0}};
  net.chemical = {{0, 1, SynapseClass::excitatory, 0.3}, {1, 0, SynapseClass::inhibitory, 0.2},
                  {2, 0, SynapseClass::excitatory, 0.1}};
  net.gap = {{1, 2, 0.04}};
  net.muscle = {{0, 0, 0.7}, {2, 0, 0.2}};
  const auto b = make_float_backend(net, 1e-3);
  b->set_drive(2, 12.0);
  b->step();
  const double a0 = -30.0, b0 = -50.0, c0 = -40.0;
  const double sa = logistic(a0, net), sb = logistic(b0, net), sc = logistic(c0, net);
  const double a1 = a0 + 0.1 * 0.0 + 0.2 * sb * (-70.0 - a0) + 0.1 * sc * (0.0 - a0);
  const double b1 = b0 + 0.1 * 0.0 + 0.15 * sa * (0.0 - b0) + 0.02 * (c0 - b0);
  const double c1 = c0 + 0.05 * 12.0 + 0.04 * (b0 - c0);
  EXPECT_NEAR(b->potential_mV(0), a1, 1e-12);
  EXPECT_NEAR(b->potential_mV(1), b1, 1e-12);
  EXPECT_NEAR(b->potential_mV(2), c1, 1e-12);
  EXPECT_NEAR(b->theta(0), 0.7 * logistic(a1, net) + 0.2 * logistic(c1, net), 1e-12);
}

TEST(FloatBackend, RejectsInvalidModelsButNotFormatLimits) {
  const Network ok = single_neuron(1.0, 0.1, -60.0);
  EXPECT_THROW(make_float_backend(ok, 0.0), NetworkError);
  EXPECT_THROW(make_float_backend(ok, -1e-3), NetworkError);
  Network bad = ok;
  bad.neurons[0].capacitance_pF = 0.0;
  EXPECT_THROW(make_float_backend(bad, 1e-3), NetworkError);
  bad = ok;
  bad.muscle_tau_s = 0.0;
  EXPECT_THROW(make_float_backend(bad, 1e-3), NetworkError);
  bad = ok;
  bad.neurons[0].model = NeuronModel::bistable;
  bad.neurons[0].on_mV = bad.neurons[0].off_mV = -25.0;
  EXPECT_THROW(make_float_backend(bad, 1e-3), NetworkError);
  bad = ok;
  bad.chemical.push_back({0, 3, SynapseClass::excitatory, 1.0});
  EXPECT_THROW(make_float_backend(bad, 1e-3), NetworkError);
  bad = ok;
  bad.gap.push_back({-1, 0, 1.0});
  EXPECT_THROW(make_float_backend(bad, 1e-3), NetworkError);
  bad = ok;
  bad.muscle_count = 2;
  bad.muscle.push_back({0, 2, 0.5});
  EXPECT_THROW(make_float_backend(bad, 1e-3), NetworkError);
  bad = ok;
  bad.muscle.push_back({1, 0, 0.5});
  EXPECT_THROW(make_float_backend(bad, 1e-3), NetworkError);

  // What only the fixed formats cannot hold is accepted: the reference must
  // be able to run the networks whose saturation it is used to study.
  Network wide = single_neuron(1.0, 0.1, -200.0);  // beyond Q7.8
  wide.neurons.resize(hls::kMaxNeurons + 1, wide.neurons[0]);
  EXPECT_THROW(compile(wide, 1e-3), NetworkError);
  const auto b = make_float_backend(wide, 1e-3);
  EXPECT_EQ(b->neuron_count(), hls::kMaxNeurons + 1);
  EXPECT_EQ(b->potential_mV(hls::kMaxNeurons), -200.0);
}

// A random network in physical units with modest conductances: every
// neuron's summed per-step gain stays below ~0.6, well inside K and well
// inside forward Euler's stability, so any difference from the fixed-point
// engine is quantisation rather than saturation or instability.
Network random_network(std::mt19937_64& rng, int neurons, int muscles, double bistable_fraction) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  const auto pick = [&](int n) { return static_cast<int>(u(rng) * n) % n; };
  Network net;
  net.muscle_count = muscles;
  for (int i = 0; i < neurons; ++i) {
    Neuron nr;
    nr.name = "N" + std::to_string(i);
    nr.capacitance_pF = in(1.0, 3.0);
    nr.leak_nS = in(0.05, 0.2) * nr.capacitance_pF;  // k_L 0.05 .. 0.2 at dt = 1 ms
    nr.rest_mV = in(-60.0, -30.0);
    if (u(rng) < bistable_fraction) {
      nr.model = NeuronModel::bistable;
      nr.on_mV = in(-30.0, -15.0);
      nr.off_mV = nr.on_mV - in(5.0, 15.0);
    }
    net.neurons.push_back(nr);
  }
  // About three chemical inputs and one gap partner per neuron, each gain
  // at most 0.05 on its target.
  for (int i = 0; i < 3 * neurons; ++i) {
    const int post = pick(neurons);
    const double c = net.neurons[static_cast<std::size_t>(post)].capacitance_pF;
    net.chemical.push_back({pick(neurons), post, u(rng) < 0.3 ? SynapseClass::inhibitory : SynapseClass::excitatory,
                            in(0.005, 0.05) * c});
  }
  for (int i = 0; i < neurons / 2; ++i) {
    const int a = pick(neurons), b = pick(neurons);
    if (a == b) continue;
    net.gap.push_back({a, b, in(0.005, 0.03)});  // gain 0.002 .. 0.03 on a 1 .. 3 pF neuron
  }
  for (int i = 0; i < 3 * muscles; ++i) net.muscle.push_back({pick(neurons), pick(muscles), in(-0.4, 0.8)});
  return net;
}

struct Difference {
  double v_max = 0.0, v_rms = 0.0, theta_max = 0.0, theta_rms = 0.0;
  double v_lo = 1e300, v_hi = -1e300;  // the float run's range of V
  int latch_mismatches = 0;            // neuron-steps whose latches disagree
  int64_t fixed_saturations = 0;
};

// Both backends through the same drive sequence: each neuron gets a new
// random drive with probability 1/3 every 20 steps.
Difference compare(const Network& net, uint64_t seed, int steps) {
  const double dt = 1e-3;
  auto ref = make_float_backend(net, dt);
  FixedPointBackend hls("hls", std::make_unique<hls::HlsHostPort>(), net, dt);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Difference d;
  double v_sq = 0.0, theta_sq = 0.0;
  const int n = ref->neuron_count(), m = ref->muscle_count();
  for (int s = 0; s < steps; ++s) {
    if (s % 20 == 0)
      for (int i = 0; i < n; ++i)
        if (u(rng) < 1.0 / 3.0) {
          const double drive = -10.0 + 40.0 * u(rng);
          ref->set_drive(i, drive);
          hls.set_drive(i, drive);
        }
    ref->step();
    hls.step();
    for (int i = 0; i < n; ++i) {
      const double v = ref->potential_mV(i);
      const double e = std::abs(hls.potential_mV(i) - v);
      d.v_max = std::max(d.v_max, e);
      v_sq += e * e;
      d.v_lo = std::min(d.v_lo, v);
      d.v_hi = std::max(d.v_hi, v);
      d.latch_mismatches += ref->latched(i) != hls.latched(i);
    }
    for (int j = 0; j < m; ++j) {
      const double e = std::abs(hls.theta(j) - ref->theta(j));
      d.theta_max = std::max(d.theta_max, e);
      theta_sq += e * e;
    }
  }
  d.v_rms = std::sqrt(v_sq / (double(n) * steps));
  d.theta_rms = m > 0 ? std::sqrt(theta_sq / (double(m) * steps)) : 0.0;
  d.fixed_saturations = hls.saturations();
  return d;
}

void record(const std::string& tag, const Network& net, const Difference& d) {
  char line[256];
  std::snprintf(line, sizeof line,
                "%s: %zu neurons, V range %.1f .. %.1f mV: |dV| max %.4f rms %.5f mV; |dtheta| max %.5f rms %.6f; "
                "latch mismatches %d",
                tag.c_str(), net.neurons.size(), d.v_lo, d.v_hi, d.v_max, d.v_rms, d.theta_max, d.theta_rms,
                d.latch_mismatches);
  testing::Test::RecordProperty(tag, line);
  std::printf("%s\n", line);
}

// Error budget of the fixed-point engine against this reference, from the
// formats (docs/neural-engine.md):
//  - s(V) is read from a table of 1 mV bins sampled at their centres, which
//    is the exact logistic of a presynaptic V rounded to the nearest bin
//    centre: an input error of up to 0.5 mV (RMS 1/sqrt(12) = 0.29 mV) on
//    every synapse. With these modest gains a neuron's V moves by less than
//    its inputs' V do (a sensitivity below 1), so this stays under 0.5 mV.
//    It is the dominant term: with a 4x flatter sigmoid the measured maximum
//    falls about 4x.
//  - V rounds each step's change to 1 LSB = 1/256 mV, so a neuron whose
//    summed gain is k stops within 1/(2k) LSB of its fixed point: with
//    k >= k_L >= 0.05 here, at most 10 LSB = 0.04 mV.
//  - Gains round to 1 LSB of K (2^-14, 0.1 % of a 0.05 gain) and drives to
//    1/256 mV: both far below the two above.
// So a graded network stays within a fraction of a mV of a ~60 mV range:
// assert 0.5 mV at worst (half a table bin) and 0.1 mV RMS (measured
// ~0.04 mV, about the dead band plus a small share of the table's 0.29 mV).
// theta is a sum of |w| < 0.8 weights times s, so it carries the table error
// 0.016 (half a bin times the logistic's steepest slope 1/(4*8 mV)) per
// junction, mostly cancelling across junctions and smoothed by the low-pass
// a = 0.01, plus that filter's dead band 1/(2a) = 50 LSB of K = 0.003:
// assert 0.02 at worst and 0.005 RMS of its 0 .. 1 range.
TEST(FloatBackend, MatchesTheHlsEngineToItsQuantisation) {
  std::mt19937_64 rng(20240611);
  for (int trial = 0; trial < 4; ++trial) {
    const int neurons = 20 + static_cast<int>(rng() % 41);
    const Network net = random_network(rng, neurons, 12, 0.0);
    ASSERT_EQ(compile(net, 1e-3).saturating_targets, 0);
    const Difference d = compare(net, rng(), 2000);
    record("graded_" + std::to_string(trial), net, d);
    EXPECT_EQ(d.fixed_saturations, 0);
    EXPECT_LT(d.v_max, 0.5) << trial;
    EXPECT_LT(d.v_rms, 0.1) << trial;
    EXPECT_LT(d.theta_max, 0.02) << trial;
    EXPECT_LT(d.theta_rms, 0.005) << trial;
  }
}

// With bistable neurons a quantisation error near a threshold can flip a
// latch a step early or late (or, in a neuron settling right at it, not at
// all until its drive changes), and every target then sees an output of 0
// instead of 1: a real divergence of several mV, not a rounding error, so
// the maximum is only reported. What stays tight is the agreement of the
// latches (under 1 % of neuron-steps; 0.4 % at worst over 40 random
// networks) and the bulk of V (RMS under 1 mV; 0.63 mV at worst there).
TEST(FloatBackend, BistableNetworksMostlyAgreeWithTheHlsEngine) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 2; ++trial) {
    const int neurons = 20 + static_cast<int>(rng() % 41);
    const Network net = random_network(rng, neurons, 12, 0.25);
    const Difference d = compare(net, rng(), 2000);
    record("bistable_" + std::to_string(trial), net, d);
    EXPECT_LT(d.latch_mismatches, neurons * 2000 / 100) << trial;  // under 1 % of neuron-steps
    EXPECT_LT(d.v_rms, 1.0) << trial;
  }
}

TEST(FloatBackend, IsDeterministic) {
  std::mt19937_64 rng(99);
  const Network net = random_network(rng, 40, 12, 0.25);
  const auto a = make_float_backend(net, 1e-3);
  const auto b = make_float_backend(net, 1e-3);
  std::mt19937_64 drives(5);
  for (int s = 0; s < 1000; ++s) {
    if (s % 20 == 0)
      for (int i = 0; i < 40; ++i) {
        const double v = std::uniform_real_distribution<double>(-10.0, 30.0)(drives);
        a->set_drive(i, v);
        b->set_drive(i, v);
      }
    a->step();
    b->step();
    for (int i = 0; i < 40; ++i) {
      ASSERT_EQ(a->potential_mV(i), b->potential_mV(i)) << s << " " << i;  // bit for bit, not near
      ASSERT_EQ(a->latched(i), b->latched(i)) << s << " " << i;
    }
    for (int j = 0; j < 12; ++j) ASSERT_EQ(a->theta(j), b->theta(j)) << s << " " << j;
  }
}

}  // namespace
}  // namespace lockworm::neural
