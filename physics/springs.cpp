#include "physics/springs.hpp"

#include <algorithm>

namespace lockworm::physics {

double BiphasicLaw::energy(double l) const {
  if (l <= threshold) return 0.5 * k1 * (l - rest) * (l - rest);
  const double at = threshold - rest;
  const double beyond = l - threshold;
  return 0.5 * k1 * at * at + k1 * at * beyond + 0.5 * k2 * beyond * beyond;
}

double BiphasicLaw::tension(double l) const {
  if (l <= threshold) return k1 * (l - rest);
  return k1 * (threshold - rest) + k2 * (l - threshold);
}

double BiphasicLaw::stiffness(double l) const { return l <= threshold ? k1 : k2; }

SpringAxis spring_axis(const VecX& x, int a, int b) {
  const Vec3 d = node(x, b) - node(x, a);
  const double l = d.norm();
  // A zero-length spring has no direction; any unit vector keeps the force
  // finite (its magnitude is then |tension(0)|, pushing the nodes apart).
  return {l > 0.0 ? Vec3(d / l) : Vec3::UnitX(), l};
}

Vec3 spring_force_on_b(const BiphasicLaw& law, const SpringAxis& s) { return -law.tension(s.length) * s.u; }

Mat3 spring_hessian_block(const BiphasicLaw& law, const SpringAxis& s, bool definite) {
  const Mat3 uu = s.u * s.u.transpose();
  double geometric = s.length > 0.0 ? law.tension(s.length) / s.length : 0.0;
  if (definite) geometric = std::max(0.0, geometric);
  return law.stiffness(s.length) * uu + geometric * (Mat3::Identity() - uu);
}

Vec3 damper_force_on_b(double c, const SpringAxis& s, const VecX& v, int a, int b) {
  return -c * (node(v, b) - node(v, a)).dot(s.u) * s.u;
}

Mat3 damper_jacobian_block(double c, const SpringAxis& s) { return c * s.u * s.u.transpose(); }

void add_two_node_force(VecX& f, int a, int b, const Vec3& on_b) {
  f.segment<3>(3 * b) += on_b;
  f.segment<3>(3 * a) -= on_b;
}

double spring_energy(const BiphasicLaw& law, const VecX& x, int a, int b) {
  return law.energy((node(x, b) - node(x, a)).norm());
}

void spring_add_force(const BiphasicLaw& law, const VecX& x, int a, int b, VecX& f) {
  add_two_node_force(f, a, b, spring_force_on_b(law, spring_axis(x, a, b)));
}

void spring_add_stiffness(const BiphasicLaw& law, const VecX& x, int a, int b, bool definite, JacobianBlocks& k) {
  k.add_pair(a, b, spring_hessian_block(law, spring_axis(x, a, b), definite));
}

void spring_add_stiffness(const BiphasicLaw& law, const VecX& x, int a, int b, bool definite, Triplets& k) {
  TripletBlocks blocks(k);
  spring_add_stiffness(law, x, a, b, definite, blocks);
}

double damper_rayleigh(double c, const VecX& x, const VecX& v, int a, int b) {
  const SpringAxis s = spring_axis(x, a, b);
  const double rate = (node(v, b) - node(v, a)).dot(s.u);
  return 0.5 * c * rate * rate;
}

void damper_add_force(double c, const VecX& x, const VecX& v, int a, int b, VecX& f) {
  add_two_node_force(f, a, b, damper_force_on_b(c, spring_axis(x, a, b), v, a, b));
}

void damper_add_jacobian(double c, const VecX& x, int a, int b, JacobianBlocks& d) {
  d.add_pair(a, b, damper_jacobian_block(c, spring_axis(x, a, b)));
}

void damper_add_jacobian(double c, const VecX& x, int a, int b, Triplets& d) {
  TripletBlocks blocks(d);
  damper_add_jacobian(c, x, a, b, blocks);
}

}  // namespace lockworm::physics
