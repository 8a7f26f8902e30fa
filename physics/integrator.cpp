#include "physics/integrator.hpp"

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "physics/contact.hpp"
#include "physics/contact_operator.hpp"
#include "physics/forces.hpp"
#include "physics/obstacles.hpp"
#include "physics/block_cholesky.hpp"

namespace lockworm::physics {

namespace {

// The system matrix A = M + dt D + dt^2 K has the same pattern every step
// (the force assembly keeps zeros and inactive muscles), and its entries
// come in the same order. So setFromTriplets runs once, on the first step's
// triplets. From then on the Jacobians skip the triplets altogether (35,292
// entries a step on the default body): the force assembly hands its blocks
// to MatrixBlocks, which add each entry into its slot of A's value array, in
// the order the triplets had and in which setFromTriplets sums duplicates:
// the masses, then each spring's and the drag's dt D + dt^2 K as one block
// per node pair (SpringJacobians::step), then the hex elements' stiffness
// times dt^2. So each stored value is summed from the same numbers in the
// same order: A is the same to the bit. With lower_only, A holds only its
// lower triangle (row >= col), all that the block Cholesky reads of a
// symmetric matrix: half the values to add, and each stored one the same as
// in the full A. The blocks above the diagonal are then not needed at all
// (needs() says so, and the hex elements skip computing them): the step's
// right-hand side uses no product with K or D (Stepper::step).
//
// Every Jacobian block is a dense 3x3 block of nodes (a, b), so in A's
// compressed columns its three rows of each column sit side by side: a
// block is found by one slot per column, and the entries to store follow
// from a and b alone (all nine below the diagonal, none above it, the
// lower six on it). The values are zeroed before the masses are added
// rather than assigned on their first contribution: 0 + x is x for every x
// but -0, so at most the sign of an exact zero could differ from
// setFromTriplets' sums, and only in an entry whose every contribution is a
// zero.
class SystemPattern {
 public:
  // Builds A and its pattern from the triplets.
  // springs: dt D + dt^2 K of the springs and the drag; hexes: K of the hex
  // elements (times dt^2 here).
  void build(const Triplets& mass, const Triplets& springs, const Triplets& hexes, double dt, bool lower_only,
             SparseMatrix& a) {
    lower_only_ = lower_only;
    rebuild(mass, springs, hexes, dt, a);
  }

  // Whether A's pattern is built, with this storage, for the blocks.
  bool takes_blocks(bool lower_only) const { return !mass_slot_.empty() && lower_only == lower_only_; }

  // One part of A's entries as blocks: each stored entry times `scale` into
  // its slot. A kept block's nodes are checked against the pattern (a
  // different node pair would be a different force assembly); the stepper
  // checks that every block came.
  class MatrixBlocks final : public JacobianBlocks {
    using Vec2 = Eigen::Vector2d;

   public:
    MatrixBlocks(const SystemPattern& pattern, std::size_t begin, std::size_t end, double scale, SparseMatrix& a)
        : pattern_(pattern), k_(begin), end_(end), value_(a.valuePtr()), scale_(scale) {}
    bool needs(int a, int b) const override { return !pattern_.lower_only_ || a >= b; }
    void add(int a, int b, const Mat3& block) override {
      if (!needs(a, b)) return;
      add_kept(a, b, block);
    }
    void add_pair(int a, int b, const Mat3& h) override {
      add_kept(a, a, h);
      add_kept(b, b, h);
      const Mat3 minus_h = -h;
      if (needs(a, b)) add_kept(a, b, minus_h);
      if (needs(b, a)) add_kept(b, a, minus_h);
    }
    void add_element(const std::array<int, 8>& nodes, const std::array<Mat3, 64>& blocks) override {
      for (int b = 0; b < 8; ++b)
        for (int a = 0; a < 8; ++a)
          if (needs(nodes[a], nodes[b])) add_kept(nodes[a], nodes[b], blocks[static_cast<std::size_t>(8 * b + a)]);
    }
    bool finished() const { return k_ == end_; }

   private:
    void add_kept(int a, int b, const Mat3& block) {
      if (k_ == end_ || pattern_.block_node_[k_] != std::pair{a, b})
        throw std::logic_error("system matrix: a Jacobian block outside the pattern built on the first step");
      // Column c's stored rows of the block are r0..2, in consecutive slots
      // from column[c] (which is where row r0 sits, less r0). The members
      // are read into locals first: a store through a double* may alias
      // them, so the compiler would read them again after every entry.
      const int column[3] = {pattern_.block_column_[3 * k_], pattern_.block_column_[3 * k_ + 1],
                             pattern_.block_column_[3 * k_ + 2]};
      ++k_;
      double* const value = value_;
      const double scale = scale_;
      if (a != b) {
        // Rows 0 and 1 of a column as one SSE2 pair: the same products and
        // sums, entry by entry, as three scalar updates.
        for (int c = 0; c < 3; ++c) {
          double* slot = value + column[c];
          const double* in = block.data() + 3 * c;
          Eigen::Map<Vec2>(slot) += scale * Eigen::Map<const Vec2>(in);
          slot[2] += scale * in[2];
        }
      } else {
        // Only its lower six entries are stored (and all nine without
        // lower_only, where column[c] is the slot of row 0).
        const int first_row = pattern_.lower_only_ ? 1 : 0;
        for (int c = 0; c < 3; ++c) {
          double* slot = value + column[c];
          for (int r = first_row * c; r < 3; ++r) slot[r] += scale * block(r, c);
        }
      }
    }

    const SystemPattern& pattern_;
    std::size_t k_, end_;
    double* value_;
    double scale_;
  };

  // After takes_blocks: zeroes A's values and adds the masses, then returns
  // the springs' and the hex elements' blocks, to be given in that order.
  MatrixBlocks springs(const Triplets& mass, SparseMatrix& a) const {
    std::fill(a.valuePtr(), a.valuePtr() + a.nonZeros(), 0.0);
    if (!add(mass, a.valuePtr()))
      throw std::logic_error("system matrix: masses outside the pattern built on the first step");
    return MatrixBlocks(*this, 0, hexes_begin_, 1.0, a);
  }
  MatrixBlocks hexes(double dt, SparseMatrix& a) const {
    return MatrixBlocks(*this, hexes_begin_, block_node_.size(), dt * dt, a);
  }

 private:
  // Adds the masses while each one's position follows the pattern; false at
  // the first that does not.
  bool add(const Triplets& mass, double* value) const {
    if (mass.size() != mass_slot_.size()) return false;
    for (std::size_t k = 0; k < mass.size(); ++k) {
      const Triplet& t = mass[k];
      if (t.row() != t.col() || t.row() != mass_row_[k]) return false;
      value[mass_slot_[k]] += t.value();
    }
    return true;
  }

  void rebuild(const Triplets& mass, const Triplets& springs, const Triplets& hexes, double dt, SparseMatrix& a) {
    const Eigen::Index n = a.rows();
    Triplets all;
    all.reserve(mass.size() + springs.size() + hexes.size());
    for (const Triplet& t : mass) all.emplace_back(t.row(), t.col(), t.value());
    for (const Triplet& t : springs) all.emplace_back(t.row(), t.col(), t.value());
    for (const Triplet& t : hexes) all.emplace_back(t.row(), t.col(), dt * dt * t.value());
    if (lower_only_)
      all.erase(std::remove_if(all.begin(), all.end(), [](const Triplet& t) { return t.row() < t.col(); }), all.end());
    a.resize(n, n);
    a.setFromTriplets(all.begin(), all.end());
    a.makeCompressed();

    const int* outer = a.outerIndexPtr();
    const int* inner = a.innerIndexPtr();
    auto slot = [&](int row, int col) {
      const int* begin = inner + outer[col];
      const int* end = inner + outer[col + 1];
      const int* found = std::lower_bound(begin, end, row);
      if (found == end || *found != row) throw std::logic_error("system matrix: an entry missing from its pattern");
      return static_cast<int>(found - inner);
    };
    mass_row_.clear();
    mass_slot_.clear();
    for (const Triplet& t : mass) {
      if (t.row() != t.col()) throw std::logic_error("system matrix: the mass matrix is not diagonal");
      mass_row_.push_back(t.row());
      mass_slot_.push_back(slot(t.row(), t.col()));
    }
    // The blocks, nine triplets each as add_block writes them; for each
    // column of a block, the slot its first stored row would have, less that
    // row, so that row r is at column + r.
    block_node_.clear();
    block_column_.clear();
    for (const Triplets* part : {&springs, &hexes}) {
      if (part == &hexes) hexes_begin_ = block_node_.size();
      if (part->size() % 9 != 0) throw std::logic_error("system matrix: a Jacobian that is not in 3x3 blocks");
      for (std::size_t k = 0; k < part->size(); k += 9) {
        const Triplet& t = (*part)[k];
        const int a_node = t.row() / 3, b_node = t.col() / 3;
        for (int e = 0; e < 9; ++e)
          if ((*part)[k + e].row() != 3 * a_node + e / 3 || (*part)[k + e].col() != 3 * b_node + e % 3)
            throw std::logic_error("system matrix: a Jacobian block not in add_block's order");
        if (lower_only_ && a_node < b_node) continue;  // nothing stored, and not given (needs)
        block_node_.emplace_back(a_node, b_node);
        const bool all_rows = !lower_only_ || a_node > b_node;
        for (int c = 0; c < 3; ++c) {
          const int col = 3 * b_node + c;
          const int r0 = all_rows ? 0 : c;
          const int first = slot(3 * a_node + r0, col);
          // The block's rows must be consecutive in the column.
          for (int r = r0 + 1; r < 3; ++r)
            if (slot(3 * a_node + r, col) != first + (r - r0))
              throw std::logic_error("system matrix: a block's rows are not consecutive in its column");
          block_column_.push_back(first - r0);
        }
      }
    }
  }

  std::vector<int> mass_row_, mass_slot_;
  std::vector<std::pair<int, int>> block_node_;  // (a, b) of each kept block, springs then hexes
  std::vector<int> block_column_;                // 3 per block: column c's slot of row 0 (see rebuild)
  bool lower_only_ = false;
  std::size_t hexes_begin_ = 0;  // the first hex element block in block_node_
};

}  // namespace

// The implicit Euler step's equation, R(dv) = dt f(x + dt v', v') - M dv = 0
// with v' = v + dv, solved from the once-linearised dv by the fixed-point
// iteration dv <- dv + A^-1 R(dv) on the step's own factor of A (a chord
// iteration: A is the Jacobian of -R but for the terms the assembly leaves
// out, mainly the dashpots' and the drag's dependence on their axes).
// Alone it contracts by only about half per pass on the swim at 2 ms;
// Anderson mixing over the last kDepth passes (Walker & Ni 2011, "Anderson
// acceleration for fixed-point iterations", their type-II form) takes the
// combination of the recent passes whose correction is least. The
// iteration stops once the last correction is at most newton_tolerance of
// the step's end velocity v'. It is an error, the step's state unchanged,
// if that takes more than newton_iterations passes or the iterate stops
// being finite.
struct ImplicitIteration {
  static constexpr int kDepth = 5;
  ForceAssembly forces;
  VecX residual, correction, g_last, f_last;
  Eigen::MatrixXd dg, df;  // columns: differences of G(dv) = dv + A^-1 R and of F = A^-1 R
};

struct Stepper::Workspace {
  ForceAssembly forces;
  Triplets mass;  // M as triplets, the first part of A's pattern
  // The first step's springs' dt D + dt^2 K and hex elements' K, from which
  // A's pattern is built.
  Triplets spring_triplets, hex_triplets;
  SystemPattern pattern;
  SparseMatrix matrix;
  // Free motion (implicit-euler-cholmod), and the contact operator of both
  // implicit integrators.
  BlockCholesky factor;
  bool analysed = false;
  // Jacobi-preconditioned CG needs thousands of iterations here: the rigid
  // modes of a micrograms-light worm sit at M, five to six orders below the
  // stiffness and damping terms. An incomplete Cholesky preconditioner brings
  // that to tens.
  Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> cg;
  VecX rhs, dv;
  VecX x_end, v_end;  // the step's end, for the energy guard
  // The hex elements' rotations and energies at rotations_x: the energy
  // guard finds them at the step's end, which is where the next step
  // starts, so its force, stiffness and starting energy need no polar
  // decomposition of their own, and its starting energy no hex energy.
  // end_rotations receives the guard's until the step succeeds; a failed
  // step leaves rotations as they were, valid for its unchanged state.
  HexStates rotations, end_rotations;
  VecX rotations_x;
  bool rotations_valid = false;
  double weight = 0.0;  // N: the body's, for the energy guard's floor
  double muscle_capacity = 0.0;  // J: the energy guard's smallest scale (muscle_energy_capacity)
  ContactProblem contact;
  ContactOperatorWork contact_work;
  std::vector<int> warm_slot;  // per node: its first index in last step's contact list, or -1
  std::vector<int> surfaces;        // per contact point: kFloorSurface or its obstacle
  std::vector<int> near_obstacles;  // obstacles the body can reach this step
  ImplicitIteration implicit;
};

Stepper::Stepper(const Model& model) : model_(model), work_(std::make_unique<Workspace>()) {
  work_->weight = model.mass().sum() / 3.0 * model.params().gravity.norm();
  work_->muscle_capacity = model.is_worm() ? muscle_energy_capacity(model) : 0.0;
}
Stepper::~Stepper() = default;

namespace {

// Obstacles that some node could come within the margin of by the end of
// this step. A node's first-order end gap, gap + dt n.u, is at least the gap
// of the box around all nodes minus dt max |u_xy| (obstacle normals are
// horizontal), so an obstacle whose box gap exceeds that plus the margin
// cannot produce a candidate and is skipped; the slack only absorbs
// round-off.
void select_near_obstacles(const std::vector<Obstacle>& obstacles, const VecX& x, const VecX& v, const VecX& dv,
                           double dt, double margin, std::vector<int>& near) {
  near.clear();
  if (obstacles.empty()) return;
  constexpr double kSlack = 1e-9;  // m
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double reach = 0.0;
  for (Eigen::Index i = 0; 3 * i < x.size(); ++i) {
    lo = lo.cwiseMin(x.segment<3>(3 * i));
    hi = hi.cwiseMax(x.segment<3>(3 * i));
    reach = std::max(reach, (v.segment<2>(3 * i) + dv.segment<2>(3 * i)).norm());
  }
  reach *= dt;
  for (std::size_t k = 0; k < obstacles.size(); ++k)
    if (box_gap_lower_bound(obstacles[k], lo, hi) <= reach + margin + kSlack) near.push_back(static_cast<int>(k));
}

// A nanometre: far below the contact stage's resolution (penetration up to
// ~1 um, tests/stability), far above round-off.
constexpr double kEnergyGuardFloor = 1e-9;  // m

std::string scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

// Below any motion of a body (the swim's nodes move at about 1e-4 m/s), above
// round-off: a body at rest converges at once.
constexpr double kVelocityFloor = 1e-12;  // m/s

int converge_step(const Model& m, const State& s, BlockCholesky& factor, ImplicitIteration& it, VecX& dv) {
  const ModelParams& p = m.params();
  const double dt = p.dt;
  const Eigen::Index n = dv.size();
  it.dg.resize(n, ImplicitIteration::kDepth);
  it.df.resize(n, ImplicitIteration::kDepth);
  int stored = 0, next = 0;
  double ratio = std::numeric_limits<double>::infinity();
  for (int pass = 1; pass <= p.newton_iterations; ++pass) {
    const VecX v_end = s.v + dv;
    assemble_forces(m, s.x + dt * v_end, v_end, s.theta, false, it.forces);
    it.residual = dt * it.forces.force - m.mass().cwiseProduct(dv);
    factor.solve(it.residual, it.correction);  // F(dv) = A^-1 R(dv)
    const double size = v_end.norm() + kVelocityFloor;
    ratio = it.correction.norm() / size;
    if (!std::isfinite(ratio))
      throw DivergenceError(s.step, s.time, -1,
                            "the implicit step's iteration (solver.newton_iterations) diverged at pass " +
                                std::to_string(pass) + "; try a smaller dt");
    if (ratio <= p.newton_tolerance) {
      dv += it.correction;
      return pass;
    }
    const VecX g = dv + it.correction;  // G(dv)
    if (pass > 1) {
      it.dg.col(next) = g - it.g_last;
      it.df.col(next) = it.correction - it.f_last;
      next = (next + 1) % ImplicitIteration::kDepth;
      stored = std::min(stored + 1, ImplicitIteration::kDepth);
    }
    it.g_last = g;
    it.f_last = it.correction;
    if (stored == 0) {
      dv = g;
    } else {
      const Eigen::VectorXd gamma = it.df.leftCols(stored).colPivHouseholderQr().solve(it.correction);
      dv = g - it.dg.leftCols(stored) * gamma;
    }
  }
  throw DivergenceError(s.step, s.time, -1,
                        "the implicit step did not converge in " + std::to_string(p.newton_iterations) +
                            " passes (last correction " + scientific(ratio) + " of the end velocity > "
                            "solver.newton_tolerance " + scientific(p.newton_tolerance) +
                            "); raise solver.newton_iterations or newton_tolerance, or try a smaller dt");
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

  // The energy guard's start: total energy at this step's activations. The
  // rotations at s.x are the last step's when the state is (bit for bit)
  // where that step left it, else the energy finds them here.
  double energy_start = 0.0;
  const HexStates* rotations = nullptr;
  if (implicit) {
    const bool kept = w.rotations_valid && w.rotations_x.size() == s.x.size() &&
                      std::memcmp(w.rotations_x.data(), s.x.data(), sizeof(double) * s.x.size()) == 0;
    if (kept) {
      energy_start = potential_energy(m, s.x, s.theta, &w.rotations) + kinetic_energy(m, s.v);
    } else {
      w.rotations_valid = false;
      energy_start = potential_energy(m, s.x, s.theta, nullptr, &w.rotations) + kinetic_energy(m, s.v);
      w.rotations_x = s.x;
      w.rotations_valid = true;
    }
    rotations = &w.rotations;
    s.energy_scale = std::max(s.energy_scale, energy_start - gravity_energy(m, s.x));
  }
  // The forces, and A = M + dt D + dt^2 K: the springs' and the drag's
  // dt D + dt^2 K as one block per node pair, then the hex elements'
  // stiffness. On the first step the blocks are triplets, from which A's
  // pattern is built; from then on they go straight into A, in the same
  // order. The implicit step needs the forces but for the dashpots' and the
  // drag's (below), so those are left out.
  const bool blocks = implicit && w.pattern.takes_blocks(direct);
  auto assemble_step = [&](JacobianBlocks& spring_blocks, JacobianBlocks& hex_blocks) {
    SpringJacobians springs;
    springs.step = &spring_blocks;
    springs.dt = dt;
    assemble_forces_but_hexes(m, s.x, s.v, s.theta, w.forces.force, springs, false);
    assemble_hex_forces(m, s.x, w.forces.force, &hex_blocks, rotations);
  };
  if (blocks) {
    SystemPattern::MatrixBlocks spring_blocks = w.pattern.springs(w.mass, w.matrix);
    SystemPattern::MatrixBlocks hex_blocks = w.pattern.hexes(dt, w.matrix);
    assemble_step(spring_blocks, hex_blocks);
    if (!spring_blocks.finished() || !hex_blocks.finished())
      throw std::logic_error("system matrix: fewer Jacobian entries than the pattern built on the first step");
  } else if (implicit) {
    w.spring_triplets.clear();
    w.hex_triplets.clear();
    TripletBlocks spring_blocks(w.spring_triplets), hex_blocks(w.hex_triplets);
    assemble_step(spring_blocks, hex_blocks);
  } else {
    assemble_forces(m, s.x, s.v, s.theta, false, w.forces, rotations);
  }

  // Free motion. The linearised step A dv = dt (f - dt K v) is, with
  // v' = v + dv and f = f_e - D v (the dashpots and the drag are linear in v,
  // their axes held over the step), A v' = M v + dt f_e: f_e, the forces
  // but the dashpots' and the drag's, is all it needs, with no product with
  // K or D (so A's blocks above its diagonal are not needed either).
  VecX& dv = w.dv;
  // The sparse factor of A, once it is needed this step (the direct solver
  // always; CG only when there are contacts).
  bool factored = false;
  auto factor = [&] {
    if (factored) return;
    if (!w.analysed) {
      w.factor.analyse(w.matrix);
      w.analysed = true;
    }
    // A's pattern is the analysed one until the next build, which clears
    // analysed: only the values need to go to the factorisation.
    if (!w.factor.factorize_values(w.matrix.valuePtr()))
      throw DivergenceError(s.step, s.time, -1,
                            "system matrix is not positive definite (its block Cholesky factorisation failed)");
    factored = true;
  };
  if (!implicit) {
    dv = dt * w.forces.force.cwiseQuotient(m.mass());
    s.linear_iterations = 0;
  } else {
    if (!blocks) {
      if (w.mass.empty())
        for (int i = 0; i < dofs; ++i) w.mass.emplace_back(i, i, m.mass()[i]);
      if (w.matrix.rows() != dofs) w.matrix.resize(dofs, dofs);
      // A new pattern (only ever the first step) needs a new analysis.
      // CG multiplies by the whole of A; the factorisation reads its lower triangle.
      w.pattern.build(w.mass, w.spring_triplets, w.hex_triplets, dt, direct, w.matrix);
      w.analysed = false;
    }
    w.rhs = m.mass().cwiseProduct(s.v) + dt * w.forces.force;
    if (direct) {
      factor();
      w.factor.solve(w.rhs, dv);
      dv -= s.v;
      s.linear_iterations = p.newton_iterations > 0 ? converge_step(m, s, w.factor, w.implicit, dv) : 0;
    } else {
      w.cg.setTolerance(p.cg_tolerance);
      w.cg.setMaxIterations(p.cg_max_iterations);
      w.cg.compute(w.matrix);
      if (s.free_motion_guess.size() != dofs) s.free_motion_guess = VecX::Zero(dofs);
      // For dv itself, so that the tolerance is relative to the step's
      // change (A stores both triangles here).
      w.rhs -= w.matrix * s.v;
      dv = w.cg.solveWithGuess(w.rhs, s.free_motion_guess);
      // A solve stopped by the iteration cap is not the step's solution.
      if (w.cg.info() != Eigen::Success)
        throw DivergenceError(s.step, s.time, -1,
                              "conjugate gradients did not converge in " + std::to_string(w.cg.iterations()) +
                                  " iterations (relative residual " + scientific(w.cg.error()) +
                                  " > cg_tolerance " + scientific(p.cg_tolerance) +
                                  "); raise cg_max_iterations or use implicit-euler-cholmod");
      s.free_motion_guess = dv;
      s.linear_iterations = static_cast<int>(w.cg.iterations());
    }
  }

  // Contacts: each node whose free motion ends below the floor, or inside an
  // obstacle or within obstacle_margin of it, against each such surface,
  // node by node and per node the floor first, then the obstacles in index
  // order (the warm start relies on it). The end of the free motion is
  // judged to first order, as the NCP's Signorini condition is: gap + dt u_n,
  // with the normal at the start. The margin is there because the free
  // motion does not show where the other contacts' impulses will push a
  // node: a worm pressed against a pillar at one node drives its neighbours
  // into it (measured: 0.2 to 2 um per step without a margin). A candidate
  // that stays clear gets exactly zero impulse and changes nothing.
  ContactProblem& contact = w.contact;
  contact.dt = dt;
  contact.points.clear();
  w.surfaces.clear();
  if (p.floor || !p.obstacles.empty()) {
    const std::vector<Vec3> centres = p.floor && m.is_worm() ? ring_centres(m, s.x) : std::vector<Vec3>{};
    select_near_obstacles(p.obstacles, s.x, s.v, dv, dt, p.obstacle_margin, w.near_obstacles);
    for (int i = 0; i < m.node_count(); ++i) {
      if (p.floor) {
        const double gap = s.x[3 * i + 2] - p.floor_height;
        if (gap + dt * (s.v[3 * i + 2] + dv[3 * i + 2]) < 0.0) {
          contact.points.push_back({i, floor_frame(m, centres, i), gap, p.mu_along, p.mu_across});
          w.surfaces.push_back(kFloorSurface);
        }
      }
      for (const int k : w.near_obstacles) {
        const Obstacle& o = p.obstacles[static_cast<std::size_t>(k)];
        const SurfaceDistance d = surface_distance(o, node(s.x, i));
        if (d.gap + dt * d.normal.dot(node(s.v, i) + node(dv, i)) < p.obstacle_margin) {
          contact.points.push_back({i, obstacle_frame(d.normal), d.gap, o.mu, o.mu});
          w.surfaces.push_back(k);
        }
      }
    }
  }
  const int mc = static_cast<int>(contact.points.size());
  std::vector<int> nodes;
  VecX impulse;
  if (mc > 0) {
    // The conjugate-gradient integrator uses the same exact factor for the
    // contact operator: W from 3m CG solves (one per contact dof) cost more
    // than a factorisation and were exact only to the CG tolerance.
    if (implicit) {
      factor();
      delassus_operator(w.factor, contact.points, w.contact_work, contact.delassus);
    } else {
      delassus_operator(m.mass(), contact.points, contact.delassus);
    }
    contact.free_velocity.resize(3 * mc);
    for (int i = 0; i < mc; ++i) {
      const ContactPoint& ci = contact.points[static_cast<std::size_t>(i)];
      contact.free_velocity.segment<3>(3 * i) = ci.frame * (node(s.v, ci.node) + node(dv, ci.node));
    }
    // Warm start from last step's impulse on the same (node, surface) pair.
    // Last step's pairs are grouped by node, so the slot of a node's first
    // pair leads to all of its pairs. A state without surfaces (built by
    // hand) counts every stored impulse as a floor contact.
    const bool keyed = s.contact_surfaces.size() == s.contact_nodes.size();
    const int stored = static_cast<int>(s.contact_nodes.size());
    w.warm_slot.assign(static_cast<std::size_t>(m.node_count()), -1);
    for (int k = stored - 1; k >= 0; --k) w.warm_slot[static_cast<std::size_t>(s.contact_nodes[static_cast<std::size_t>(k)])] = k;
    VecX warm = VecX::Zero(3 * mc);
    for (int i = 0; i < mc; ++i) {
      const int node_id = contact.points[static_cast<std::size_t>(i)].node;
      const int surface = w.surfaces[static_cast<std::size_t>(i)];
      for (int k = w.warm_slot[static_cast<std::size_t>(node_id)];
           k >= 0 && k < stored && s.contact_nodes[static_cast<std::size_t>(k)] == node_id; ++k) {
        if ((keyed ? s.contact_surfaces[static_cast<std::size_t>(k)] : kFloorSurface) != surface) continue;
        warm.segment<3>(3 * i) = s.contact_impulse.segment<3>(3 * k);
        break;
      }
    }
    NcpSettings settings;
    settings.max_iterations = p.contact_iterations;
    settings.tolerance = p.contact_tolerance;
    const NcpResult result = solve_contact_ncp(contact, settings, warm);
    impulse = result.impulse;
    s.contact_sweeps = result.iterations;
    s.contact_converged = result.converged;
    s.contact_residual = result.complementarity;
    if (!result.converged && p.on_unconverged == ModelParams::Unconverged::error)
      throw DivergenceError(s.step, s.time, -1,
                            "the contact solve did not converge in " + std::to_string(result.iterations) +
                                " sweeps (complementarity residual " + scientific(result.complementarity) +
                                " > contact_tolerance " + scientific(p.contact_tolerance) +
                                "); raise solver.contact_iterations or contact_tolerance, or set "
                                "solver.on_unconverged to warn");
    nodes.reserve(static_cast<std::size_t>(mc));
    for (const ContactPoint& c : contact.points) nodes.push_back(c.node);
    if (implicit)
      add_contact_response(w.factor, contact.points, impulse, w.contact_work, dv);
    else
      add_contact_response(m.mass(), contact.points, impulse, dv);
  } else {
    s.contact_sweeps = 0;
    s.contact_converged = true;
    s.contact_residual = 0.0;
  }
  // The energy guard. Over the step theta is fixed; springs, FEM and gravity
  // conserve energy, dashpots and drag dissipate it, and the contact
  // impulses cannot do positive work, so an exact backward-Euler step does
  // not gain energy. The linearised one can, when a force changes sharply
  // within the step: a stiff spring turning or entering its stiff branch
  // (at a stiffness ratio of 1e4 the first step gains 3x the body's energy;
  // everywhere else in tests/stability at most 5e-4 of it).
  // - The scale is at least the muscles' energy at full activation: a run
  //   starts from a relaxed body whose energy is all but zero, and a body
  //   settling onto the floor then moves a few 1e-14 J (measured with FEM
  //   off, against 1e-10 J once it crawls).
  // - The allowance adds the round-off of the energies and the body's
  //   weight times kEnergyGuardFloor: the contact impulses meet their
  //   conditions only to the solver's tolerance, and on a body with no
  //   elastic energy (a lone particle against a pillar: 1.7e-26 J) that
  //   residue is all there is.
  // A step that fails leaves positions, velocities and contacts unchanged.
  if (implicit) {
    w.v_end = s.v + dv;
    w.x_end = s.x + dt * w.v_end;
    const double energy_end =
        potential_energy(m, w.x_end, s.theta, nullptr, &w.end_rotations) + kinetic_energy(m, w.v_end);
    const double gain = energy_end - energy_start;
    const double round_off = 1e-12 * (std::abs(gravity_energy(m, w.x_end)) + std::abs(energy_end)) +
                             w.weight * kEnergyGuardFloor;
    const double scale = std::max(s.energy_scale, w.muscle_capacity);
    if (!(gain <= p.energy_tolerance * scale + round_off))
      throw DivergenceError(s.step, s.time, -1,
                            "the implicit step gained " + scientific(gain) + " J of energy, " +
                                scientific(gain / scale) +
                                " times its scale (the run's largest elastic and kinetic energy, at least the "
                                "muscles' at full activation; solver.energy_tolerance " +
                                scientific(p.energy_tolerance) +
                                "): the step is linearised once and missed forces that changed sharply within it, "
                                "such as a stiff spring turning or entering its stiff branch; try a smaller dt or "
                                "softer springs");
  }

  s.contact_nodes = std::move(nodes);
  s.contact_surfaces = w.surfaces;
  s.contact_impulse = std::move(impulse);

  if (implicit) {
    std::swap(w.rotations, w.end_rotations);
    w.rotations_x = w.x_end;  // the new s.x below, if it is the same to the bit
  }
  s.v += dv;
  s.x += dt * s.v;
  s.time = static_cast<double>(s.step + 1) * dt;
  s.step += 1;
  check_state(m, s);
}

}  // namespace lockworm::physics
