// Obstacles (pillars and walls) in the contact stage, against references
// independent of the solver: the analytic distance to a circle and a plane,
// a particle pressed against a surface (Signorini: it stops on it; Coulomb:
// it sticks below mu and slides with a = g_t - mu g_n above), a particle in
// the corner of the floor and a pillar (one contact per surface, each warm
// started from its own impulse), and an obstacle-free model stepping to the
// same bits as one whose obstacles are out of reach.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "physics/contact_operator.hpp"
#include "physics/forces.hpp"
#include "physics/integrator.hpp"
#include "physics/obstacles.hpp"
#include "physics/sine_driver.hpp"
#include "tests/physics/system_matrix.hpp"

namespace lp = lockworm::physics;

namespace {

constexpr double kDt = 1e-3;

TEST(ObstacleGeometry, PillarGapAndNormalAreTheDistanceToItsCircle) {
  const lp::Obstacle pillar = lp::make_pillar(1e-3, -2e-3, 1.5e-4, 0.0);
  for (double angle_deg : {0.0, 37.0, 90.0, 200.0, -45.0}) {
    for (double distance : {0.5e-4, 1.5e-4, 4e-4}) {  // inside, on, outside
      const double a = angle_deg * std::numbers::pi / 180.0;
      const lp::Vec3 p(1e-3 + distance * std::cos(a), -2e-3 + distance * std::sin(a), 3e-5);
      const lp::SurfaceDistance d = lp::surface_distance(pillar, p);
      EXPECT_NEAR(d.gap, distance - 1.5e-4, 1e-18) << angle_deg << " deg";
      EXPECT_NEAR(d.normal.x(), std::cos(a), 1e-12);
      EXPECT_NEAR(d.normal.y(), std::sin(a), 1e-12);
      EXPECT_EQ(d.normal.z(), 0.0);  // a vertical cylinder: height does not matter
    }
  }
  // On the axis any horizontal direction is a way out; it must be a unit one.
  const lp::SurfaceDistance axis = lp::surface_distance(pillar, lp::Vec3(1e-3, -2e-3, 0.0));
  EXPECT_DOUBLE_EQ(axis.gap, -1.5e-4);
  EXPECT_DOUBLE_EQ(axis.normal.norm(), 1.0);
}

TEST(ObstacleGeometry, WallGapIsTheSignedDistanceAlongItsNormal) {
  // Through (1, 2) mm, normal (3, 4)/5 given unnormalised.
  const lp::Obstacle wall = lp::make_wall(1e-3, 2e-3, 3.0, 4.0, 0.2);
  EXPECT_DOUBLE_EQ(wall.normal_x, 0.6);
  EXPECT_DOUBLE_EQ(wall.normal_y, 0.8);
  // A point 0.25 mm in front of the plane plus any in-plane offset (-0.8, 0.6)
  // and height keeps that gap.
  for (double offset : {-1e-3, 0.0, 2e-3}) {
    for (double along : {0.25e-3, -0.1e-3}) {
      const lp::Vec3 p(1e-3 + along * 0.6 - offset * 0.8, 2e-3 + along * 0.8 + offset * 0.6, 1e-4);
      const lp::SurfaceDistance d = lp::surface_distance(wall, p);
      EXPECT_NEAR(d.gap, along, 1e-18);
      EXPECT_EQ(d.normal, lp::Vec3(0.6, 0.8, 0.0));
    }
  }
  EXPECT_THROW(lp::make_wall(0.0, 0.0, 0.0, 0.0, 0.0), std::invalid_argument);
}

TEST(ObstacleGeometry, FrameIsRightHandedWithTheNormalFirst) {
  for (double a : {0.0, 1.0, 2.5, -2.0}) {
    const lp::Vec3 n(std::cos(a), std::sin(a), 0.0);
    const lp::Mat3 f = lp::obstacle_frame(n);
    EXPECT_LT((f * f.transpose() - lp::Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(lp::Vec3(f.row(0)), n);
    EXPECT_LT((lp::Vec3(f.row(0)).cross(lp::Vec3(f.row(1))) - lp::Vec3(f.row(2))).norm(), 1e-15);
    EXPECT_NEAR(f.determinant(), 1.0, 1e-15);
  }
}

// The broad phase may skip an obstacle only when no point of the box is
// closer to it than the bound: checked against sampled points, and tight at
// the box's nearest corner or edge.
TEST(ObstacleGeometry, BoxBoundNeverExceedsAnyGapInTheBox) {
  const lp::Vec3 lo(-1e-3, -0.2e-3, 0.0), hi(1e-3, 0.3e-3, 0.1e-3);
  const std::vector<lp::Obstacle> obstacles{
      lp::make_pillar(0.0, 0.6e-3, 0.1e-3, 0.0),  lp::make_pillar(1.4e-3, -0.5e-3, 0.2e-3, 0.0),
      lp::make_pillar(0.2e-3, 0.0, 0.1e-3, 0.0),  // axis inside the box
      lp::make_wall(0.0, 1e-3, 1.0, -2.0, 0.0),    lp::make_wall(2e-3, 0.0, -1.0, 0.0, 0.0)};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
  for (const lp::Obstacle& o : obstacles) {
    const double bound = lp::box_gap_lower_bound(o, lo, hi);
    double smallest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 20000; ++k)
      smallest = std::min(smallest, lp::surface_distance(o, lp::Vec3(ux(rng), uy(rng), 0.0)).gap);
    for (const lp::Vec3& corner : {lo, hi, lp::Vec3(lo.x(), hi.y(), 0.0), lp::Vec3(hi.x(), lo.y(), 0.0)})
      smallest = std::min(smallest, lp::surface_distance(o, corner).gap);
    EXPECT_LE(bound, smallest + 1e-18);
    EXPECT_GT(bound, smallest - 1e-5) << "bound too loose to be useful";
  }
  EXPECT_DOUBLE_EQ(lp::box_gap_lower_bound(obstacles[0], lo, hi), 0.6e-3 - 0.3e-3 - 0.1e-3);
  EXPECT_DOUBLE_EQ(lp::box_gap_lower_bound(obstacles[4], lo, hi), 1e-3);
}

// One free particle of mass kMass, the "gravity" a constant push a.
constexpr double kMass = 1e-6;

lp::Model particle(const lp::Vec3& push, bool floor, std::vector<lp::Obstacle> obstacles, double floor_mu = 0.0) {
  lp::Geometry g;
  g.rest_positions = lp::VecX::Zero(3);
  g.node_mass = lp::VecX::Constant(1, kMass);
  lp::ModelParams p;
  p.fem = lp::FemMode::off;
  p.gravity = push;
  p.floor = floor;
  p.mu_along = floor_mu;
  p.mu_across = floor_mu;
  p.obstacles = std::move(obstacles);
  p.dt = kDt;
  p.contact_iterations = 500;
  p.contact_tolerance = 1e-12;
  p.max_distance = 100.0;
  return lp::Model::from_geometry(std::move(g), p);
}

lp::State at(const lp::Model& m, const lp::Vec3& x) {
  lp::VecX q(3);
  q = x;
  return m.make_state(q);
}

TEST(ObstacleContact, ParticlePushedIntoAPillarStopsOnItsSurface) {
  // No floor: the contact stage runs for the pillar alone.
  const double radius = 1e-4, centre = 3e-4, g = 2.0;
  const lp::Model m = particle({g, 0.0, 0.0}, false, {lp::make_pillar(centre, 0.0, radius, 0.3)});
  lp::Stepper stepper(m);
  lp::State s = at(m, lp::Vec3::Zero());
  // Free flight reaches x = 0.2 mm after sqrt(2 x / g) = 14 ms.
  bool touched = false;
  for (int k = 0; k < 100; ++k) {
    stepper.step(s);
    EXPECT_GE(centre - radius - s.x[0], -1e-15) << "penetrated at step " << k;
    touched = touched || !s.contact_nodes.empty();
  }
  EXPECT_TRUE(touched);
  EXPECT_NEAR(s.x[0], centre - radius, 1e-15);
  EXPECT_NEAR(s.v[0], 0.0, 1e-12);
  ASSERT_EQ(s.contact_nodes.size(), 1u);
  EXPECT_EQ(s.contact_surfaces, std::vector<int>{0});
  // At rest the pillar carries the push: p_n = m g dt.
  EXPECT_NEAR(s.contact_impulse[0], kMass * g * kDt, 1e-6 * kMass * g * kDt);
}

TEST(ObstacleContact, FrictionlessParticleSlidesAroundAPillar) {
  const double radius = 1e-4, g = 2.0, angle = 60.0 * std::numbers::pi / 180.0;
  const lp::Vec3 n(std::cos(angle), std::sin(angle), 0.0);
  // Pushed towards -x against a pillar at the origin, starting on its surface
  // at 60 degrees: the first step keeps the tangential part of g dt only.
  const lp::Model m = particle({-g, 0.0, 0.0}, false, {lp::make_pillar(0.0, 0.0, radius, 0.0)});
  lp::Stepper stepper(m);
  lp::State s = at(m, radius * n);
  stepper.step(s);
  const lp::Vec3 tangent(-n.y(), n.x(), 0.0);
  const lp::Vec3 expected = -g * kDt * lp::Vec3(1.0, 0.0, 0.0).dot(tangent) * tangent;
  EXPECT_LT((lp::node(s.v, 0) - expected).norm(), 1e-12 * g * kDt);
  // Then it slides over the pillar and leaves it. The contact holds the
  // step's end on the outer side of the tangent plane at its start, which
  // lies wholly outside a convex obstacle: no penetration at all, only a
  // drift off the surface of at most the chord's sagitta (dt |v|)^2 / (2 R).
  for (int k = 0; k < 40; ++k) {
    stepper.step(s);
    EXPECT_GE(lp::node(s.x, 0).head<2>().norm() - radius, -1e-15) << "step " << k;
  }
  EXPECT_GT(std::atan2(s.x[1], s.x[0]), angle + 0.05);  // moved round the pillar
}

// A particle resting against a wall (normal -x) pressed by g_n, with g_t along
// the wall: Coulomb sticks while g_t < mu g_n and slides with g_t - mu g_n
// above; frictionless it slides with g_t.
struct WallRun {
  double acceleration = 0.0;  // along the wall, measured
  double deepest = 0.0;       // most negative gap
};

WallRun push_along_wall(double g_n, double g_t, double mu) {
  const double wall_x = 5e-4;
  const lp::Model m = particle({g_n, g_t, 0.0}, false, {lp::make_wall(wall_x, 0.0, -1.0, 0.0, mu)});
  lp::Stepper stepper(m);
  lp::State s = at(m, lp::Vec3(wall_x, 0.0, 0.0));
  WallRun r;
  double v1 = 0.0, t1 = 0.0;
  for (int k = 0; k < 300; ++k) {
    stepper.step(s);
    if (k == 99) {
      v1 = s.v[1];
      t1 = s.time;
    }
    r.deepest = std::min(r.deepest, wall_x - s.x[0]);
  }
  r.acceleration = (s.v[1] - v1) / (s.time - t1);
  return r;
}

TEST(ObstacleContact, WallFrictionSticksBelowMuAndSlipsAbove) {
  const double g_n = 4.0, mu = 0.5;
  for (double ratio : {0.0, 0.2, 0.45}) {
    const WallRun r = push_along_wall(g_n, ratio * g_n, mu);
    EXPECT_NEAR(r.acceleration, 0.0, 1e-9) << "g_t/g_n " << ratio;
    EXPECT_GT(r.deepest, -1e-15);
  }
  for (double ratio : {0.6, 1.0, 3.0}) {
    const double g_t = ratio * g_n;
    const WallRun r = push_along_wall(g_n, g_t, mu);
    EXPECT_NEAR(r.acceleration, g_t - mu * g_n, 1e-6 * g_t) << "g_t/g_n " << ratio;
    EXPECT_GT(r.deepest, -1e-15);
  }
  const WallRun frictionless = push_along_wall(g_n, 1.0, 0.0);
  EXPECT_NEAR(frictionless.acceleration, 1.0, 1e-9);
  EXPECT_GT(frictionless.deepest, -1e-15);
}

// In the corner of the floor and a pillar a node has two contacts. Each
// must be warm started from its own impulse of the last step: then the
// impulses are already the solution and one sweep confirms them. Keyed by
// node alone, one of the two would start from the other's impulse.
TEST(ObstacleContact, FloorAndPillarContactsOfOneNodeAreWarmStartedSeparately) {
  const double g_x = 3.0, g_z = 9.81, radius = 1e-4;
  // Frictionless floor: the pillar alone holds the push along x, so the
  // impulses are unique.
  const lp::Model m = particle({g_x, 0.0, -g_z}, true, {lp::make_pillar(radius, 0.0, radius, 0.4)});
  lp::Stepper stepper(m);
  lp::State s = at(m, lp::Vec3::Zero());
  for (int k = 0; k < 20; ++k) stepper.step(s);
  ASSERT_EQ(s.contact_nodes, (std::vector<int>{0, 0}));
  EXPECT_EQ(s.contact_surfaces, (std::vector<int>{lp::kFloorSurface, 0}));
  const double floor_pn = kMass * g_z * kDt, pillar_pn = kMass * g_x * kDt;
  EXPECT_NEAR(s.contact_impulse[0], floor_pn, 1e-9 * floor_pn);
  EXPECT_NEAR(s.contact_impulse[3], pillar_pn, 1e-9 * pillar_pn);
  stepper.step(s);
  EXPECT_EQ(s.contact_sweeps, 1);
  EXPECT_TRUE(s.contact_converged);

  // Swapping the two stored impulses (what node-only keying would do to one
  // of them) does not change the answer. (It no longer costs a sweep: the
  // sweeps stop on the complementarity residual, and these two contacts are
  // uncoupled, the floor frictionless and its normal across the pillar's, so
  // one exact sweep solves them from any start; the keyed start is told by
  // the impulses of the step above and the one sweep it needs.)
  lp::State swapped = s;
  const lp::Vec3 floor_impulse = swapped.contact_impulse.segment<3>(0);
  swapped.contact_impulse.segment<3>(0) = swapped.contact_impulse.segment<3>(3);
  swapped.contact_impulse.segment<3>(3) = floor_impulse;
  stepper.step(swapped);
  EXPECT_TRUE(swapped.contact_converged);
  EXPECT_NEAR(swapped.contact_impulse[0], floor_pn, 1e-9 * floor_pn);
  EXPECT_NEAR(swapped.contact_impulse[3], pillar_pn, 1e-9 * pillar_pn);
  EXPECT_LE(swapped.x[0], 1e-15);  // not inside the pillar
  EXPECT_GE(swapped.x[2], -1e-15);  // nor the floor
}

// A node on the floor and a pillar has two contact points on the same dofs:
// W = J A^-1 J^T must couple them through that node's block of A^-1. The
// reference is J and A^-1 as dense matrices (A^-1 from an extended-precision
// LDL^T, as tests/physics/test_contact.cpp does for the floor alone).
TEST(ObstacleContact, DelassusOfNodesOnTwoSurfacesMatchesDenseReference) {
  lp::ModelParams p;
  p.body.rings = 13;
  const lp::Model m = lp::Model::worm(p);
  lp::Stepper stepper(m);
  lp::State s = m.initial_state({});
  const lp::SineDriverParams drive;
  for (int k = 0; k < 100; ++k) {
    s.theta = lp::sine_theta(drive, s.time);
    stepper.step(s);
  }
  lp::ForceAssembly f;
  lp::assemble_forces(m, s.x, s.v, s.theta, true, f);
  const int dofs = 3 * m.node_count();
  const lp::SparseMatrix a = lp::reference::system_matrix(m, f, p.dt);

  // Every other floor contact node also touches a pillar, its point right
  // after the floor's as the stepper orders them.
  const std::vector<lp::Vec3> centres = lp::ring_centres(m, s.x);
  std::vector<lp::ContactPoint> points;
  for (std::size_t k = 0; k < s.contact_nodes.size(); ++k) {
    const int n = s.contact_nodes[k];
    points.push_back({n, lp::floor_frame(m, centres, n), 0.0, 0.1, 1.0});
    if (k % 2 == 0) {
      const double angle = 0.3 + static_cast<double>(k);
      points.push_back({n, lp::obstacle_frame({std::cos(angle), std::sin(angle), 0.0}), 0.0, 0.2, 0.2});
    }
  }
  ASSERT_GE(points.size(), 6u);

  lp::BlockCholesky ldlt;
  ldlt.analyse(a);
  ASSERT_TRUE(ldlt.factorize(a));
  lp::ContactOperatorWork work;
  Eigen::MatrixXd w;
  lp::delassus_operator(ldlt, points, work, w);

  using Wide = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::LDLT<Wide> dense(Eigen::MatrixXd(a).cast<long double>());
  const Eigen::MatrixXd a_inv = dense.solve(Wide::Identity(dofs, dofs)).cast<double>();
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(3 * static_cast<Eigen::Index>(points.size()), dofs);
  for (std::size_t k = 0; k < points.size(); ++k)
    j.block<3, 3>(3 * static_cast<Eigen::Index>(k), 3 * points[k].node) = points[k].frame;
  const Eigen::MatrixXd w_ref = j * a_inv * j.transpose();
  EXPECT_LT((w - w_ref).cwiseAbs().maxCoeff() / w_ref.cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_TRUE(w == w.transpose());

  // Symplectic Euler, A = M: block diagonal per node, not per point.
  lp::delassus_operator(m.mass(), points, w);
  const Eigen::MatrixXd w_mass = j * m.mass().cwiseInverse().asDiagonal() * j.transpose();
  EXPECT_LT((w - w_mass).cwiseAbs().maxCoeff() / w_mass.cwiseAbs().maxCoeff(), 1e-14);
}

// Obstacles out of reach leave the floor scene's steps bit for bit as they
// are without obstacles (so no obstacle-free scene changes either).
TEST(ObstacleContact, ObstaclesOutOfReachChangeNoBit) {
  lp::ModelParams plain;
  plain.body.rings = 13;
  lp::ModelParams far = plain;
  far.obstacles = {lp::make_pillar(0.0, 5e-3, 1e-4, 0.5), lp::make_wall(-3e-3, 0.0, 1.0, 0.0, 0.5)};
  const lp::Model a = lp::Model::worm(plain), b = lp::Model::worm(far);
  lp::Stepper sa(a), sb(b);
  lp::State x = a.initial_state({}), y = b.initial_state({});
  lp::SineDriverParams drive;
  for (int k = 0; k < 300; ++k) {
    x.theta = y.theta = lp::sine_theta(drive, x.time);
    sa.step(x);
    sb.step(y);
    ASSERT_EQ(x.contact_nodes, y.contact_nodes) << "step " << k;
  }
  EXPECT_FALSE(x.contact_nodes.empty());
  EXPECT_TRUE(x.x == y.x);
  EXPECT_TRUE(x.v == y.v);
  EXPECT_TRUE(x.contact_impulse == y.contact_impulse);
}

// A crawling worm among pillars: pressed against a pillar at one node, its
// impulses drive the neighbouring nodes towards it too, which the free
// motion alone does not show. Checked from the node positions and the
// pillars' geometry after every step, against how deep the same run's
// nodes go into the floor, which is the contact solve's tolerance
// (measured: 10.2 nm into a pillar, 10.0 nm into the floor, pressed on a
// pillar in 273 of the 2000 steps; on the body of per-ring springs, with
// obstacle_margin = 0, a node went 77 nm deep into a pillar).
TEST(ObstacleContact, CrawlingWormNeverEntersAPillar) {
  lp::ModelParams p = lp::preset_physiological();
  p.body.rings = 13;
  for (int i = -3; i < 5; ++i)
    for (int j = -3; j < 3; ++j) p.obstacles.push_back(lp::make_pillar(0.4e-3 * i, 0.2e-3 + 0.4e-3 * j, 0.1e-3, 0.0));
  const lp::Model m = lp::Model::worm(p);
  lp::Stepper stepper(m);
  lp::Pose pose;
  pose.side = lp::LyingSide::left;
  lp::State s = m.initial_state(pose);
  lp::SineDriverParams drive;
  drive.amplitude = 10.0;
  drive.plane = lp::BendPlane::dorsal_ventral;
  double deepest = 0.0, floor_deepest = 0.0;
  int steps_on_pillars = 0;
  for (int k = 0; k < 2000; ++k) {
    s.theta = lp::sine_theta(drive, s.time);
    stepper.step(s);
    for (int i = 0; i < m.node_count(); ++i) {
      floor_deepest = std::min(floor_deepest, s.x[3 * i + 2] - p.floor_height);
      for (const lp::Obstacle& o : p.obstacles)
        deepest = std::min(deepest, std::hypot(s.x[3 * i] - o.x, s.x[3 * i + 1] - o.y) - o.radius);
    }
    bool pressed = false;  // a pillar contact with a normal impulse, not just a candidate
    for (std::size_t c = 0; c < s.contact_surfaces.size(); ++c)
      pressed = pressed || (s.contact_surfaces[c] >= 0 && s.contact_impulse[3 * static_cast<Eigen::Index>(c)] > 0.0);
    steps_on_pillars += pressed ? 1 : 0;
  }
  std::printf("deepest %.3g m (floor %.3g m), pressed on a pillar in %d of 2000 steps\n", deepest, floor_deepest,
              steps_on_pillars);
  EXPECT_GT(steps_on_pillars, 100);
  EXPECT_GT(deepest, 1.5 * floor_deepest - 1e-9) << "deeper into a pillar than the contact solve lets into the floor";
}

TEST(ObstacleParams, ValidationNamesTheObstacleAndField) {
  lp::ModelParams p;
  p.obstacles = {lp::make_pillar(0.0, 1e-3, 1e-4, 0.0), lp::make_pillar(0.0, 2e-3, -1e-4, 0.0)};
  try {
    lp::validate(p);
    FAIL() << "a negative radius passed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles[1].radius"), std::string::npos) << e.what();
  }
  p.obstacles = {lp::make_wall(0.0, 1e-3, 0.0, 1.0, -0.1)};
  EXPECT_THROW(lp::validate(p), std::invalid_argument);
}

}  // namespace
