// Spring elements (seed eqs. 1-3), each as energy, force and Jacobian so the
// same code serves every integrator and is checked against finite
// differences.
#pragma once

#include "physics/params.hpp"
#include "physics/types.hpp"

namespace lockworm::physics {

// Passive biphasic spring between nodes a and b (seed eq. 1), continuous form:
//   E(l) = k1/2 (l - l0)^2                                for l <= lt
//        = k1/2 (lt - l0)^2 + k1 (lt - l0)(l - lt) + k2/2 (l - lt)^2   beyond
// with lt = (1 + threshold_strain) l0.
struct BiphasicLaw {
  double k1, k2, rest, threshold;  // threshold is the length lt
  double energy(double l) const;
  double tension(double l) const;    // dE/dl
  double stiffness(double l) const;  // d2E/dl2
};

// Active muscle (seed eq. 3): E = theta ks / 2 (l - lr)^2, theta >= 0.
inline BiphasicLaw active_law(double theta, double ks, double active_rest) {
  const double k = theta * ks;
  return {k, k, active_rest, 1e300};
}

// The unit vector from node a to node b and the distance between them: all
// that the spring and dashpot terms below need of the positions. A spring
// with a dashpot and a muscle on it computes it once for all of them.
struct SpringAxis {
  Vec3 u;
  double length;
};
SpringAxis spring_axis(const VecX& x, int a, int b);

// The terms of one element on a given axis. A two-node element's force on a
// is minus its force on b, and its 3x3 Jacobian blocks are h on (a, a) and
// (b, b), -h on (a, b) and (b, a) (JacobianBlocks::add_pair, in that order).
Vec3 spring_force_on_b(const BiphasicLaw& law, const SpringAxis& s);
Mat3 spring_hessian_block(const BiphasicLaw& law, const SpringAxis& s, bool definite);
Vec3 damper_force_on_b(double c, const SpringAxis& s, const VecX& v, int a, int b);
Mat3 damper_jacobian_block(double c, const SpringAxis& s);
void add_two_node_force(VecX& f, int a, int b, const Vec3& on_b);

// A spring's energy along its length; force and Hessian blocks on its nodes.
double spring_energy(const BiphasicLaw& law, const VecX& x, int a, int b);
void spring_add_force(const BiphasicLaw& law, const VecX& x, int a, int b, VecX& f);
// K += d2E/dx2. With definite = true the transverse (geometric) term of a
// compressed spring is dropped so that K stays positive semi-definite, which
// conjugate gradients needs; definite = false is the exact Hessian.
void spring_add_stiffness(const BiphasicLaw& law, const VecX& x, int a, int b, bool definite, JacobianBlocks& k);
void spring_add_stiffness(const BiphasicLaw& law, const VecX& x, int a, int b, bool definite, Triplets& k);

// Dashpot along the spring (seed eq. 2): f_b = -c ((v_b - v_a) . u) u,
// the gradient of the Rayleigh function R = c/2 ((v_b - v_a) . u)^2.
double damper_rayleigh(double c, const VecX& x, const VecX& v, int a, int b);
void damper_add_force(double c, const VecX& x, const VecX& v, int a, int b, VecX& f);
// D += -df/dv (the direction u is held fixed, the usual implicit treatment).
void damper_add_jacobian(double c, const VecX& x, int a, int b, JacobianBlocks& d);
void damper_add_jacobian(double c, const VecX& x, int a, int b, Triplets& d);

}  // namespace lockworm::physics
