#include "physics/integrator.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>
#include <cmath>
#include <map>
#include <optional>

#include "physics/contact.hpp"
#include "physics/forces.hpp"

namespace lockworm::physics {

struct Stepper::Workspace {
  ForceAssembly forces;
  Triplets system;
  SparseMatrix matrix;
  Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> cholmod;
  bool analysed = false;
  // Jacobi-preconditioned CG needs thousands of iterations here: the rigid
  // modes of a micrograms-light worm sit at M, five to six orders below the
  // stiffness and damping terms. An incomplete Cholesky preconditioner brings
  // that to tens.
  Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> cg;
  VecX dv_guess;
};

Stepper::Stepper(const Model& model) : model_(model), work_(std::make_unique<Workspace>()) {}
Stepper::~Stepper() = default;

namespace {

// Contact frame of a node on the floor: normal +z, t1 along the body axis at
// the node's ring (projected onto the floor), t2 across it.
Mat3 floor_frame(const Model& model, const std::vector<Vec3>& centres, int node_id) {
  const Vec3 n = Vec3::UnitZ();
  Vec3 t1 = Vec3::UnitX();
  const int r = model.ring_of(node_id);
  if (r >= 0 && centres.size() >= 2) {
    const int last = static_cast<int>(centres.size()) - 1;
    const Vec3 axis = centres[static_cast<std::size_t>(std::max(0, r - 1))] -
                      centres[static_cast<std::size_t>(std::min(last, r + 1))];
    const Vec3 flat = axis - axis.dot(n) * n;
    if (flat.norm() > 0.0) t1 = flat.normalized();
  }
  Mat3 f;
  f.row(0) = n;
  f.row(1) = t1;
  f.row(2) = n.cross(t1);
  return f;
}

void check_state(const Model& model, const State& s) {
  const ModelParams& p = model.params();
  for (int i = 0; i < model.node_count(); ++i) {
    const Vec3 x = node(s.x, i);
    const Vec3 v = node(s.v, i);
    if (!x.allFinite() || !v.allFinite()) throw DivergenceError(s.step, s.time, i, "position or velocity is not finite");
    if (v.norm() > p.max_speed)
      throw DivergenceError(s.step, s.time, i,
                            "speed " + std::to_string(v.norm()) + " m/s exceeds max_speed " +
                                std::to_string(p.max_speed) + " m/s (runaway energy; try a smaller dt)");
    if (x.norm() > p.max_distance)
      throw DivergenceError(s.step, s.time, i, "left the arena (|x| > max_distance)");
  }
}

}  // namespace

void Stepper::step(State& s) {
  const Model& m = model_;
  const ModelParams& p = m.params();
  Workspace& w = *work_;
  const int dofs = 3 * m.node_count();
  const double dt = p.dt;
  const bool implicit = p.integrator != IntegratorKind::symplectic_euler;
  const bool direct = p.integrator == IntegratorKind::implicit_euler_cholmod;

  assemble_forces(m, s.x, s.v, s.theta, implicit, w.forces);

  // Free motion: A dv = rhs.
  VecX dv(dofs);
  if (!implicit) {
    dv = dt * w.forces.force.cwiseQuotient(m.mass());
    s.linear_iterations = 0;
  } else {
    w.system.clear();
    w.system.reserve(w.forces.stiffness.size() + w.forces.damping.size() + dofs);
    for (int i = 0; i < dofs; ++i) w.system.emplace_back(i, i, m.mass()[i]);
    for (const Triplet& t : w.forces.damping) w.system.emplace_back(t.row(), t.col(), dt * t.value());
    for (const Triplet& t : w.forces.stiffness) w.system.emplace_back(t.row(), t.col(), dt * dt * t.value());
    w.matrix.resize(dofs, dofs);
    w.matrix.setFromTriplets(w.system.begin(), w.system.end());
    // K v straight from the triplets: building K as a matrix costs more.
    VecX kv = VecX::Zero(dofs);
    for (const Triplet& t : w.forces.stiffness) kv[t.row()] += t.value() * s.v[t.col()];
    const VecX rhs = dt * (w.forces.force - dt * kv);
    if (direct) {
      if (!w.analysed) {
        w.cholmod.analyzePattern(w.matrix);
        w.analysed = true;
      }
      w.cholmod.factorize(w.matrix);
      if (w.cholmod.info() != Eigen::Success)
        throw DivergenceError(s.step, s.time, -1, "system matrix is not positive definite (CHOLMOD)");
      dv = w.cholmod.solve(rhs);
      s.linear_iterations = 0;
    } else {
      w.cg.setTolerance(p.cg_tolerance);
      w.cg.setMaxIterations(p.cg_max_iterations);
      w.cg.compute(w.matrix);
      if (w.dv_guess.size() != dofs) w.dv_guess = VecX::Zero(dofs);
      dv = w.cg.solveWithGuess(rhs, w.dv_guess);
      w.dv_guess = dv;
      s.linear_iterations = static_cast<int>(w.cg.iterations());
    }
  }

  // Contact with the floor for the nodes whose free motion ends below it.
  ContactProblem contact;
  contact.dt = dt;
  if (p.floor) {
    const std::vector<Vec3> centres = m.is_worm() ? ring_centres(m, s.x) : std::vector<Vec3>{};
    for (int i = 0; i < m.node_count(); ++i) {
      const double gap = s.x[3 * i + 2] - p.floor_height;
      if (gap + dt * (s.v[3 * i + 2] + dv[3 * i + 2]) < 0.0)
        contact.points.push_back({i, floor_frame(m, centres, i), gap, p.mu_along, p.mu_across});
    }
  }
  const int mc = static_cast<int>(contact.points.size());
  std::vector<int> nodes;
  VecX impulse;
  if (mc > 0) {
    // Response of every dof to a unit impulse on each contact node's x, y, z.
    Eigen::MatrixXd unit = Eigen::MatrixXd::Zero(dofs, 3 * mc);
    for (int c = 0; c < mc; ++c)
      for (int d = 0; d < 3; ++d) unit(3 * contact.points[static_cast<std::size_t>(c)].node + d, 3 * c + d) = 1.0;
    Eigen::MatrixXd response(dofs, 3 * mc);
    if (!implicit) {
      response = m.mass().cwiseInverse().asDiagonal() * unit;
    } else if (direct) {
      response = w.cholmod.solve(unit);
    } else {
      for (int c = 0; c < 3 * mc; ++c) {
        response.col(c) = w.cg.solve(unit.col(c));
        s.linear_iterations += static_cast<int>(w.cg.iterations());
      }
    }
    // W = F_i A^-1_(i,j) F_j^T in the contact frames.
    contact.delassus.resize(3 * mc, 3 * mc);
    contact.free_velocity.resize(3 * mc);
    for (int i = 0; i < mc; ++i) {
      const ContactPoint& ci = contact.points[static_cast<std::size_t>(i)];
      contact.free_velocity.segment<3>(3 * i) = ci.frame * (node(s.v, ci.node) + node(dv, ci.node));
      for (int j = 0; j < mc; ++j) {
        const ContactPoint& cj = contact.points[static_cast<std::size_t>(j)];
        contact.delassus.block<3, 3>(3 * i, 3 * j) =
            ci.frame * response.block<3, 3>(3 * ci.node, 3 * j) * cj.frame.transpose();
      }
    }
    // Warm start from last step's impulses on the same nodes.
    std::map<int, Vec3> previous;
    for (std::size_t k = 0; k < s.contact_nodes.size(); ++k)
      previous[s.contact_nodes[k]] = s.contact_impulse.segment<3>(3 * static_cast<Eigen::Index>(k));
    VecX warm = VecX::Zero(3 * mc);
    for (int i = 0; i < mc; ++i) {
      const auto it = previous.find(contact.points[static_cast<std::size_t>(i)].node);
      if (it != previous.end()) warm.segment<3>(3 * i) = it->second;
    }
    NcpSettings settings;
    settings.max_iterations = p.contact_iterations;
    settings.tolerance = p.contact_tolerance;
    const NcpResult result = solve_contact_ncp(contact, settings, warm);
    impulse = result.impulse;
    s.contact_sweeps = result.iterations;
    s.contact_converged = result.converged;
    VecX world(3 * mc);
    for (int i = 0; i < mc; ++i) {
      world.segment<3>(3 * i) = contact.points[static_cast<std::size_t>(i)].frame.transpose() * impulse.segment<3>(3 * i);
      nodes.push_back(contact.points[static_cast<std::size_t>(i)].node);
    }
    dv += response * world;
  } else {
    s.contact_sweeps = 0;
    s.contact_converged = true;
  }
  s.contact_nodes = std::move(nodes);
  s.contact_impulse = std::move(impulse);

  s.v += dv;
  s.x += dt * s.v;
  s.time = static_cast<double>(s.step + 1) * dt;
  s.step += 1;
  check_state(m, s);
}

}  // namespace lockworm::physics
