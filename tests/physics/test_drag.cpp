// Resistive-force drag against closed forms: a straight worm translating
// along or across its axis feels -c L v; the drag is linear in v and its
// damping Jacobian is exact; the slender-body coefficients match Gray &
// Hancock's formulas and the measured anisotropy of a worm in water.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "physics/forces.hpp"
#include "physics/model.hpp"

namespace lockworm::physics {

using namespace lockworm::anatomy;

namespace {

Model drifting_worm() {
  ModelParams p;
  p.floor = false;
  p.gravity = Vec3::Zero();
  p.drag_tangential = 2e-3;
  p.drag_normal = 5e-3;
  return Model::worm(p);
}

Vec3 total_force(const Model& m, const VecX& x, const VecX& v) {
  ForceAssembly f;
  assemble_forces(m, x, v, VecX::Zero(kMuscleCount), true, f);
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < m.node_count(); ++i) sum += node(f.force, i);
  return sum;
}

TEST(Drag, UniformTranslationFeelsCoefficientTimesLength) {
  const Model m = drifting_worm();
  Pose pose;  // head along +x
  const State s = m.initial_state(pose);
  const double L = m.params().body.length;
  VecX v = VecX::Zero(3 * m.node_count());
  for (int i = 0; i < m.node_count(); ++i) v[3 * i] = 1e-4;  // along the axis
  const Vec3 along = total_force(m, s.x, v);
  EXPECT_NEAR(along.x(), -2e-3 * L * 1e-4, 1e-18);
  EXPECT_NEAR(along.y(), 0.0, 1e-18);
  v.setZero();
  for (int i = 0; i < m.node_count(); ++i) v[3 * i + 1] = 1e-4;  // across it
  const Vec3 across = total_force(m, s.x, v);
  EXPECT_NEAR(across.y(), -5e-3 * L * 1e-4, 1e-18);
  EXPECT_NEAR(across.x(), 0.0, 1e-18);
}

TEST(Drag, DampingJacobianIsExact) {
  const Model m = drifting_worm();
  Pose pose;
  pose.heading = 0.3;
  State s = m.initial_state(pose);
  VecX v = VecX::Random(3 * m.node_count()) * 1e-4;
  ForceAssembly a, b;
  assemble_forces(m, s.x, v, VecX::Zero(kMuscleCount), true, a);
  const VecX dv = VecX::Random(3 * m.node_count()) * 1e-5;
  assemble_forces(m, s.x, v + dv, VecX::Zero(kMuscleCount), true, b);
  SparseMatrix d(3 * m.node_count(), 3 * m.node_count());
  d.setFromTriplets(a.damping.begin(), a.damping.end());
  const VecX predicted = -(d * dv);
  EXPECT_LT((b.force - a.force - predicted).norm(), 1e-12 * predicted.norm());
}

TEST(Drag, SlenderBodyCoefficientsInWater) {
  const DragCoefficients c = slender_body_drag(1e-3, 1e-3, 40e-6);
  const double log_term = std::log(50.0);
  EXPECT_DOUBLE_EQ(c.tangential, 2.0 * std::numbers::pi * 1e-3 / (log_term - 0.5));
  EXPECT_DOUBLE_EQ(c.normal, 4.0 * std::numbers::pi * 1e-3 / (log_term + 0.5));
  EXPECT_NEAR(c.normal / c.tangential, 1.5, 0.1);
}

}  // namespace
}  // namespace lockworm::physics
