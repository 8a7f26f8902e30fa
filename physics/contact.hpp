// Frictional contact as a nonlinear complementarity problem (seed eqs. 4-6),
// solved at the velocity level after the free motion of the implicit step.
//
// For m contact points the integrator hands over, in each point's contact
// frame (n, t1, t2):
//   u = u_free + W p
// where p are the contact impulses (force x dt) and W = J A^-1 J^T is the
// Delassus operator of the step's system matrix A. The solver finds p with
//   Signorini:  gap + dt u_n >= 0,  p_n >= 0,  (gap + dt u_n) p_n = 0
//   Coulomb:    stick  u_t = 0      and  |(p_t1/mu1, p_t2/mu2)| <= p_n
//               slip   u_t != 0 and p_t on the boundary of that ellipse,
//                      opposing the slip.
// Anisotropic friction (along the body versus across it) is an ellipse with
// semi-axes mu1 p_n and mu2 p_n; mu1 == mu2 is isotropic Coulomb.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "physics/types.hpp"

namespace lockworm::physics {

struct ContactPoint {
  int node = -1;          // body node in contact
  Mat3 frame;             // rows: normal n (pointing out of the obstacle), t1, t2
  double gap = 0.0;       // signed distance to the surface now (negative: penetrating)
  double mu_t1 = 0.0;     // friction coefficient along t1
  double mu_t2 = 0.0;     // friction coefficient along t2
};

struct ContactProblem {
  std::vector<ContactPoint> points;
  Eigen::MatrixXd delassus;  // W, 3m x 3m, blocks ordered as points, rows (n, t1, t2)
  VecX free_velocity;        // u_free, 3m, contact-frame velocities without contact
  double dt = 0.0;
};

struct NcpSettings {
  int max_iterations = 200;
  // Stop when the complementarity residual (NcpResult::complementarity) is
  // at most this.
  double tolerance = 1e-10;
};

struct NcpResult {
  VecX impulse;          // p, 3m, same layout as free_velocity
  int iterations = 0;    // sweeps done
  double residual = 0.0; // last relative impulse change
  // How far p is from solving the NCP: the natural-map residual, largest
  // over the contacts, over the largest impulse (see contact.cpp). Zero
  // exactly at a solution, whatever the solver.
  double complementarity = 0.0;
  bool converged = false;  // complementarity <= tolerance within max_iterations
};

// Projected Gauss-Seidel over the contact points, started from warm_start
// (the previous step's impulses for the same (node, surface) pairs; zeros
// when new). An empty or wrongly sized warm_start starts from zero.
// Per contact, the normal part (a scalar LCP) and the tangential part (the
// maximum-dissipation ellipse problem, a 2D trust-region subproblem) are each
// solved exactly given the other; see contact.cpp. Contacts whose W_nn is
// negligible against the largest diagonal entry cannot be pushed and get zero
// impulse. Throws std::invalid_argument for mismatched sizes, dt <= 0,
// negative mu, non-finite input, max_iterations < 1 or a negative tolerance.
NcpResult solve_contact_ncp(const ContactProblem& problem, const NcpSettings& settings,
                            const VecX& warm_start);

}  // namespace lockworm::physics
