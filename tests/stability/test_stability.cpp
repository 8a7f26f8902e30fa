// Stability at the extremes (issue 7): the worm model at the edges of every
// parameter, on every integrator. Each cell either completes with finite
// state, bounded energy (the passive energy balance of stability_cell.hpp)
// and no floor penetration beyond tolerance, or stops with a
// DivergenceError whose step, time and node are consistent with the run.
// Never another exception, never a finite-looking run that broke the checks.
//
// Two suites, run by different ctest labels (tests/stability/CMakeLists.txt):
//  - StabilityFast: every cell cut to 100 steps, without the largest body
//    and the one-hour run (CI, about a minute);
//  - StabilityFull: the whole matrix, the one-hour run and the resolution
//    extremes (`make stability`, ~15 min; docs/tradeoffs.md has its table).
// Every cell states the outcome measured (Expect::completes / diverges), so
// a change of the stable region shows as a failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "physics/model.hpp"
#include "physics/params.hpp"
#include "tests/stability/stability_cell.hpp"

namespace lockworm::stability {
namespace {

using physics::IntegratorKind;

enum class Expect { either, completes, diverges };

struct Case {
  Cell cell;
  Expect expect = Expect::either;
  double penetration_tolerance = 0.0;  // m; 0: kPenetrationTolerance
};

// How far below the floor a node may end a step: 5 % of the 40 um radius.
// The contact stage makes the normal velocity non-penetrating up to its
// sweep tolerance; what a solve stopped at its sweep cap leaves is dt times
// the residual normal velocity: measured up to 0.5 um at dt = 10 ms, below
// 0.07 um everywhere else but the anisotropic friction below.
constexpr double kPenetrationTolerance = 2e-6;  // m
// mu 0.1 along and 10 across: the first step, 42 nodes landing at once,
// stops at the 1000-sweep cap unconverged (complementarity residual 0.14 to
// 0.2) with every linear solver, and what it leaves is at the mercy of
// round-off: 1e-13, 0 and 0.009 um with CHOLMOD's LDL^T (both integrators,
// two versions of the stack), 2.04 um with the block Cholesky on the CG
// integrator. Every later step converges. 10 % of the radius.
constexpr double kAnisotropicPenetrationTolerance = 4e-6;  // m
// E(t) - E(0) - W(t) over the energy scale. The implicit step is linearised
// once per step (docs/physics.md) and drops the geometric stiffness, so it
// is dissipative only up to the linearisation error.
constexpr double kEnergyTolerance = 1e-2;

const char* short_name(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::implicit_euler_cholmod: return "cholmod";
    case IntegratorKind::implicit_euler_cg: return "cg";
    case IntegratorKind::symplectic_euler: return "symplectic";
  }
  return "?";
}

std::string dt_name(double dt) {
  const int e = static_cast<int>(std::lround(std::log10(dt)));
  return "dt1em" + std::to_string(-e);
}

// The seed preset on its belly under the seed's sine driver (C = 2000,
// T = 2 s), at the integrator's own default step: 1 ms implicit, 1 us
// explicit (docs/physics.md: the explicit step cannot be stable at 1 ms).
Cell base(IntegratorKind k, const std::string& name) {
  Cell c;
  c.params = physics::preset_seed2014();
  c.params.integrator = k;
  c.params.dt = k == IntegratorKind::symplectic_euler ? 1e-6 : 1e-3;
  c.name = name + "_" + short_name(k);
  c.duration = 0.2;
  c.max_steps = 200;
  return c;
}

const IntegratorKind kIntegrators[] = {IntegratorKind::implicit_euler_cholmod, IntegratorKind::implicit_euler_cg,
                                       IntegratorKind::symplectic_euler};

bool implicit(IntegratorKind k) { return k != IntegratorKind::symplectic_euler; }

// The whole matrix: every axis, every integrator.
std::vector<Case> full_matrix() {
  std::vector<Case> cases;
  for (IntegratorKind k : kIntegrators) {
    for (double dt : {1e-6, 1e-5, 1e-4, 1e-3, 1e-2}) {
      Case c{base(k, dt_name(dt)), Expect::either};
      c.cell.params.dt = dt;
      c.cell.duration = 1.0;
      c.cell.max_steps = 1000;
      if (implicit(k)) c.expect = Expect::completes;
      cases.push_back(c);
    }
    for (double e : {1e3, 1e5, 1e7, 1e9}) {
      Case c{base(k, "E" + std::to_string(static_cast<long long>(e)) + "Pa"),
             implicit(k) ? Expect::completes : Expect::either};
      c.cell.params.young_modulus = e;
      cases.push_back(c);
    }
    // Stiffness ratios: k2 / k1 of the biphasic springs (the presets use
    // 100), and ring springs over muscle springs (2 in the presets). From
    // 1e4 on, the once-linearised implicit step gains several times the
    // body's energy in its first step (a spring turning or crossing into its
    // stiff branch within the step), and the energy guard stops it there
    // (EnergyGuard below shows the gain it prevents); 1e3 still holds the
    // balance.
    for (double ratio : {1e3, 1e4, 1e6}) {
      const std::string tag = ratio == 1e3 ? "1e3" : ratio == 1e4 ? "1e4" : "1e6";
      const Expect stiff = implicit(k) && ratio >= 1e4 ? Expect::diverges : Expect::either;
      Case c{base(k, "biphasic_ratio_" + tag), stiff};  // k2 = ratio x k1 beyond the threshold
      c.cell.params.ring.k2 = ratio * c.cell.params.ring.k1;
      c.cell.params.muscle.k2 = ratio * c.cell.params.muscle.k1;
      cases.push_back(c);
      Case r{base(k, "ring_over_muscle_" + tag), stiff};  // ring springs ratio x the muscles
      r.cell.params.ring.k1 = ratio * r.cell.params.muscle.k1;
      r.cell.params.ring.k2 = r.cell.params.ring.k1;
      cases.push_back(r);
    }
    {
      Case m{base(k, "muscle_over_ring_1e6"), Expect::either};
      m.cell.params.muscle.k1 = 1e6 * m.cell.params.ring.k1;
      m.cell.params.muscle.k2 = m.cell.params.muscle.k1;
      cases.push_back(m);
    }
    for (double d : {0.0, 1.0, 100.0}) {
      Case c{base(k, d == 0.0 ? "damping0" : "damping" + std::to_string(static_cast<int>(d))), Expect::either};
      c.cell.params.ring.damping = c.cell.params.muscle.damping = d;
      cases.push_back(c);
    }
    for (auto [along, across, name] : {std::tuple{0.0, 0.0, "mu0"}, std::tuple{10.0, 10.0, "mu10"},
                                       std::tuple{0.1, 10.0, "mu0p1_10"}}) {
      Case c{base(k, name), implicit(k) ? Expect::completes : Expect::either};
      c.cell.params.mu_along = along;
      c.cell.params.mu_across = across;
      if (along != across) c.penetration_tolerance = kAnisotropicPenetrationTolerance;
      cases.push_back(c);
    }
    // The media a scene can choose (scene/media.cpp): a liquid of water's
    // viscosity and one of the largest a scene allows (100 Pa s), no floor and
    // no net weight, the drag from slender-body theory as the liquid medium
    // computes it.
    for (double viscosity : {1e-3, 100.0}) {
      Case c{base(k, viscosity < 1.0 ? "liquid_water" : "liquid_100pa_s"),
             implicit(k) ? Expect::completes : Expect::either};
      c.cell.params.floor = false;
      c.cell.params.gravity = physics::Vec3::Zero();
      const auto drag =
          physics::slender_body_drag(viscosity, c.cell.params.body.length, c.cell.params.body.radius);
      c.cell.params.drag_tangential = drag.tangential;
      c.cell.params.drag_normal = drag.normal;
      cases.push_back(c);
    }
    // A contact solve held to one sweep, with solver.on_unconverged "error":
    // the run stops at the first step whose contacts do not converge, naming
    // it (the explicit step may diverge first).
    {
      Case c{base(k, "contact_one_sweep_error"), Expect::diverges};
      c.cell.params.contact_iterations = 1;
      c.cell.params.on_unconverged = physics::ModelParams::Unconverged::error;
      cases.push_back(c);
    }
    for (double gain : {0.0, 10.0}) {
      Case c{base(k, gain == 0.0 ? "gain0" : "gain10x"), implicit(k) ? Expect::completes : Expect::either};
      c.cell.driver.amplitude *= gain;
      cases.push_back(c);
    }
    for (auto [rings, per_ring] : {std::pair{13, 4}, std::pair{201, 4}, std::pair{25, 12}, std::pair{201, 12}}) {
      Case c{base(k, "rings" + std::to_string(rings) + "x" + std::to_string(per_ring)), Expect::either};
      c.cell.params.body.rings = rings;
      c.cell.params.body.nodes_per_ring = per_ring;
      // The large bodies cost up to ~0.3 s per step: a few steps show
      // whether the step is sound.
      if (rings * per_ring > 1000) c.cell.max_steps = 20;
      if (implicit(k)) c.expect = Expect::completes;
      // The largest body is beyond CG's default 2000 iterations: its first
      // solve stops at a relative residual of 2.6e-4 (asked: 1e-10), and the
      // step stops with the error rather than use it.
      if (k == IntegratorKind::implicit_euler_cg && rings * per_ring > 1000) c.expect = Expect::diverges;
      cases.push_back(c);
    }
  }
  // What the matrix measured (docs/tradeoffs.md): every implicit cell
  // completes, every explicit one at dt >= 1 us stops with the error.
  for (Case& c : cases)
    if (c.expect == Expect::either)
      c.expect = implicit(c.cell.params.integrator) ? Expect::completes : Expect::diverges;
  // Where the explicit step does hold: the dashpots' m / c is a few
  // nanoseconds (docs/physics.md), so steps of 1-10 ns, without and with
  // the seed's drive (whose full activation moves the light nodes at
  // metres per second within nanoseconds).
  for (double dt : {1e-8, 1e-9}) {
    for (double gain : {0.0, 1.0}) {
      Case c{base(IntegratorKind::symplectic_euler, dt_name(dt) + (gain == 0.0 ? "_gain0" : "_gain1x")),
             dt < 5e-9 ? Expect::completes : Expect::diverges};
      c.cell.params.dt = dt;
      c.cell.driver.amplitude *= gain;
      c.cell.max_steps = 2000;
      cases.push_back(c);
    }
  }
  // One simulated hour at coarse settings: 13 rings, dt = 10 ms, CHOLMOD.
  // The worm crawls well under a metre in an hour, but the arena guard
  // (1 m from the origin) is not what this cell is about: it is widened.
  {
    Case c{base(IntegratorKind::implicit_euler_cholmod, "one_hour"), Expect::completes};
    c.cell.params.dt = 1e-2;
    c.cell.params.body.rings = 13;
    c.cell.params.max_distance = 100.0;
    c.cell.duration = 3600.0;
    c.cell.max_steps = 360000;
    c.cell.check_every = 100;
    cases.push_back(c);
  }
  return cases;
}

// The CI subset: every cell of the matrix on every integrator, cut to at
// most 100 steps, without the largest body (201 x 12) and the one-hour run
// (about 1 minute on one core).
std::vector<Case> fast_subset() {
  std::vector<Case> cases;
  for (Case c : full_matrix()) {
    if (c.cell.name.starts_with("rings201x12") || c.cell.name.starts_with("one_hour")) continue;
    c.cell.max_steps = std::min<std::int64_t>(c.cell.max_steps, 100);
    cases.push_back(c);
  }
  return cases;
}

void check(const Case& c) {
  const Cell& cell = c.cell;
  CellResult r;
  try {
    r = run_cell(cell);
  } catch (const physics::DivergenceError&) {
    throw;  // run_cell catches these itself; one escaping is a bug of the harness
  } catch (const std::exception& e) {
    FAIL() << cell.name << ": the run failed with an error that is not a DivergenceError: " << e.what();
  }
  // The line the stable-region table in docs/tradeoffs.md is made from.
  std::cout << "STABILITY " << describe(cell, r) << std::endl;
  ASSERT_TRUE(r.all_finite) << "the state went non-finite without the divergence guard tripping";
  if (r.completed) {
    EXPECT_NE(c.expect, Expect::diverges) << "expected a clean divergence";
    EXPECT_LE(r.max_penetration, c.penetration_tolerance > 0.0 ? c.penetration_tolerance : kPenetrationTolerance)
        << "floor penetration beyond tolerance";
    if (r.energy_balance_checked)
      EXPECT_LE(r.max_energy_excess, kEnergyTolerance) << "energy grew beyond the work of the muscles";
    else
      EXPECT_LT(r.energy_growth, 2.0) << "energy grows from the first half of the run to the second";
    return;
  }
  ASSERT_FALSE(r.divergence.empty()) << "stopped early without an error";
  EXPECT_NE(c.expect, Expect::completes) << "expected to complete: " << r.divergence;
  // The error names the step, the time and the node, consistently with the
  // run: the step that threw is the one after the last completed one.
  // (A CHOLMOD failure, node -1, is raised before the step counter moves.)
  const std::int64_t thrown_at = r.divergence_node == -1 ? r.steps : r.steps + 1;
  EXPECT_EQ(r.divergence_step, thrown_at);
  EXPECT_NEAR(r.divergence_time, static_cast<double>(thrown_at) * cell.params.dt, 1e-9 * cell.params.dt + 1e-15);
  EXPECT_GE(r.divergence_node, -1);  // -1: the system matrix as a whole (CHOLMOD)
  EXPECT_NE(r.divergence.find("diverged at step " + std::to_string(thrown_at)), std::string::npos)
      << r.divergence;
  EXPECT_NE(r.divergence.find("node"), std::string::npos) << r.divergence;
}

class StabilityFast : public testing::TestWithParam<Case> {};
class StabilityFull : public testing::TestWithParam<Case> {};
TEST_P(StabilityFast, CompletesBoundedOrDivergesCleanly) { check(GetParam()); }
TEST_P(StabilityFull, CompletesBoundedOrDivergesCleanly) { check(GetParam()); }

// The energy guard against the independent balance: the stiff cells it
// stops really do gain energy when it is switched off (a tolerance no step
// reaches), by far more than the balance's tolerance, so the stop is not a
// false alarm; and with it on, the error names the gain.
TEST(EnergyGuard, StopsOnlyStepsThatGainEnergy) {
  for (IntegratorKind k : {IntegratorKind::implicit_euler_cholmod, IntegratorKind::implicit_euler_cg}) {
    Cell cell = base(k, "ring_over_muscle_1e4");
    cell.params.ring.k1 = 1e4 * cell.params.muscle.k1;
    cell.params.ring.k2 = cell.params.ring.k1;
    cell.max_steps = 20;
    const CellResult guarded = run_cell(cell);
    EXPECT_FALSE(guarded.completed) << cell.name;
    EXPECT_EQ(guarded.divergence_step, 0);
    EXPECT_NE(guarded.divergence.find("the implicit step gained"), std::string::npos) << guarded.divergence;
    EXPECT_NE(guarded.divergence.find("energy_tolerance"), std::string::npos) << guarded.divergence;

    cell.params.energy_tolerance = 1e9;
    const CellResult unguarded = run_cell(cell);
    ASSERT_TRUE(unguarded.completed) << unguarded.divergence;
    EXPECT_GT(unguarded.max_energy_excess, 10 * kEnergyTolerance) << cell.name;
  }
}

// A CG solve cut off by cg_max_iterations stops the step with the error
// (it used to be taken as the solution); with enough iterations the same
// cell completes.
TEST(CgConvergence, ACutOffSolveIsAnError) {
  Cell cell = base(IntegratorKind::implicit_euler_cg, "cg_cap");
  cell.max_steps = 5;
  // On 4 nodes per ring the incomplete-Cholesky preconditioner is close to
  // exact (one iteration); on 12 the first solve takes 580.
  cell.params.body.nodes_per_ring = 12;
  cell.params.cg_max_iterations = 50;
  const CellResult cut = run_cell(cell);
  EXPECT_FALSE(cut.completed);
  EXPECT_EQ(cut.divergence_step, 0);
  EXPECT_NE(cut.divergence.find("conjugate gradients did not converge in 50 iterations"), std::string::npos)
      << cut.divergence;
  cell.params.cg_max_iterations = 2000;
  EXPECT_TRUE(run_cell(cell).completed);
}

std::string case_name(const testing::TestParamInfo<Case>& info) { return info.param.cell.name; }
INSTANTIATE_TEST_SUITE_P(Matrix, StabilityFast, testing::ValuesIn(fast_subset()), case_name);
INSTANTIATE_TEST_SUITE_P(Matrix, StabilityFull, testing::ValuesIn(full_matrix()), case_name);

}  // namespace
}  // namespace lockworm::stability
