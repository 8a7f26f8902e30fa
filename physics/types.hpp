// Shared numeric types for the physics core. Positions and velocities of all
// nodes are stored as one flat vector [x0 y0 z0 x1 y1 z1 ...] so that forces
// and Jacobians assemble straight into the sparse system the integrators solve.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <array>
#include <vector>

namespace lockworm::physics {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using VecX = Eigen::VectorXd;
using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;
using Triplets = std::vector<Triplet>;

inline Vec3 node(const VecX& q, int i) { return q.segment<3>(3 * i); }

// Adds a 3x3 block to the triplet list at block position (i, j). Zeros are
// kept so that the sparsity pattern never changes from step to step and the
// direct solver analyses it once.
inline void add_block(Triplets& out, int i, int j, const Mat3& block) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      out.emplace_back(3 * i + r, 3 * j + c, block(r, c));
}

// Where a Jacobian goes, one 3x3 block at a time: the rows of node a and the
// columns of node b. Triplets append each block's nine entries row by row
// (add_block); the implicit stepper adds them straight into its system
// matrix, in the same order, without the triplets.
class JacobianBlocks {
 public:
  virtual void add(int a, int b, const Mat3& block) = 0;
  // Whether block (a, b) is kept: a sink that stores one triangle of a
  // symmetric matrix drops the other, so its blocks need not be computed
  // (they may still be given; they are ignored).
  virtual bool needs(int /*a*/, int /*b*/) const { return true; }
  // A two-node element's Jacobian (a spring's, a dashpot's): h at (a, a)
  // and (b, b), -h at (a, b) and (b, a), given to add() in that order (a
  // sink may add them without a call per block; it must keep the order).
  virtual void add_pair(int a, int b, const Mat3& h) {
    add(a, a, h);
    add(b, b, h);
    add(a, b, -h);
    add(b, a, -h);
  }
  // The 64 blocks of one hex element's nodes, block (nodes[a], nodes[b]) at
  // 8 b + a: add() of each kept one, b then a in 0..7, in one call (a sink
  // may add them without a call per block; it must keep that order).
  virtual void add_element(const std::array<int, 8>& nodes, const std::array<Mat3, 64>& blocks) {
    for (int b = 0; b < 8; ++b)
      for (int a = 0; a < 8; ++a)
        if (needs(nodes[a], nodes[b])) add(nodes[a], nodes[b], blocks[static_cast<std::size_t>(8 * b + a)]);
  }

 protected:
  ~JacobianBlocks() = default;
};

// JacobianBlocks as triplets.
class TripletBlocks final : public JacobianBlocks {
 public:
  explicit TripletBlocks(Triplets& out) : out_(out) {}
  void add(int a, int b, const Mat3& block) override { add_block(out_, a, b, block); }

 private:
  Triplets& out_;
};

}  // namespace lockworm::physics
