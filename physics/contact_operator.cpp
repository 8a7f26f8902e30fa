#include "physics/contact_operator.hpp"

#include <algorithm>
#include <stdexcept>

namespace lockworm::physics {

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

namespace {

void check_impulse(const std::vector<ContactPoint>& points, const VecX& impulse) {
  if (impulse.size() != 3 * static_cast<Eigen::Index>(points.size()))
    throw std::invalid_argument("add_contact_response: impulse size differs from 3 x contacts");
}

// J^T p: F_a^T p_a on node a's dofs.
Vec3 world_impulse(const ContactPoint& c, const VecX& impulse, std::size_t k) {
  return c.frame.transpose() * impulse.segment<3>(3 * static_cast<Eigen::Index>(k));
}

// The node each point's dofs come from as a slot among the distinct contact
// nodes (first appearance order). A node touching two surfaces at once, the
// floor and a pillar, has two points on the same dofs. Returns true when
// every point has a node of its own.
bool distinct_nodes(const std::vector<ContactPoint>& points, ContactOperatorWork& work) {
  int max_node = -1;
  for (const ContactPoint& c : points) max_node = std::max(max_node, c.node);
  work.slot_of_node.assign(static_cast<std::size_t>(max_node + 1), -1);
  work.nodes.clear();
  work.point_slot.resize(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    int& slot = work.slot_of_node[static_cast<std::size_t>(points[k].node)];
    if (slot < 0) {
      slot = static_cast<int>(work.nodes.size());
      work.nodes.push_back(points[k].node);
    }
    work.point_slot[k] = slot;
  }
  return work.nodes.size() == points.size();
}

}  // namespace

void delassus_operator(BlockCholesky& a, const std::vector<ContactPoint>& points, ContactOperatorWork& work,
                       Eigen::MatrixXd& w) {
  const std::size_t m = points.size();
  // inverse_submatrix takes each dof once: with shared nodes, the block of
  // A^-1 on the distinct nodes is read first and each point's rows taken
  // from its node's.
  const bool distinct = distinct_nodes(points, work);
  work.dofs.resize(3 * work.nodes.size());
  for (std::size_t k = 0; k < work.nodes.size(); ++k)
    for (int d = 0; d < 3; ++d) work.dofs[3 * k + static_cast<std::size_t>(d)] = 3 * work.nodes[k] + d;
  // (A^-1) on the contact dofs, then into the contact frames block by block;
  // with distinct nodes in place: block (a, b), a <= b, is read once and both
  // (a, b) and its mirror written, so W stays exactly symmetric.
  Eigen::MatrixXd& inverse = distinct ? w : work.node_inverse;
  a.inverse_submatrix(work.dofs, inverse);
  if (!distinct) w.resize(3 * static_cast<Eigen::Index>(m), 3 * static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i) {
    const Eigen::Index bi = 3 * static_cast<Eigen::Index>(i);
    const Eigen::Index si = 3 * static_cast<Eigen::Index>(work.point_slot[i]);
    for (std::size_t j = i; j < m; ++j) {
      const Eigen::Index bj = 3 * static_cast<Eigen::Index>(j);
      const Eigen::Index sj = 3 * static_cast<Eigen::Index>(work.point_slot[j]);
      const Mat3 g = inverse.block<3, 3>(si, sj);
      Mat3 wij = points[i].frame * g * points[j].frame.transpose();
      if (j == i) {
        // F g F^T is symmetric only up to round-off; keep its upper half.
        for (int r = 1; r < 3; ++r)
          for (int c = 0; c < r; ++c) wij(r, c) = wij(c, r);
      }
      w.block<3, 3>(bi, bj) = wij;
      if (j != i) w.block<3, 3>(bj, bi) = wij.transpose();
    }
  }
}

void delassus_operator(const VecX& diagonal, const std::vector<ContactPoint>& points, Eigen::MatrixXd& w) {
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(points.size());
  w.setZero(n, n);
  // A^-1 couples only the dofs of one node: W has a block for each pair of
  // points on the same node (the diagonal, and a node on two surfaces).
  for (std::size_t i = 0; i < points.size(); ++i) {
    const ContactPoint& c = points[i];
    Mat3 g = Mat3::Zero();
    g.diagonal() = diagonal.segment<3>(3 * c.node).cwiseInverse();
    for (std::size_t j = i; j < points.size(); ++j) {
      if (points[j].node != c.node) continue;
      const Mat3 wij = c.frame * g * points[j].frame.transpose();
      w.block<3, 3>(3 * static_cast<Eigen::Index>(i), 3 * static_cast<Eigen::Index>(j)) = wij;
      if (j != i) w.block<3, 3>(3 * static_cast<Eigen::Index>(j), 3 * static_cast<Eigen::Index>(i)) = wij.transpose();
    }
  }
}

void add_contact_response(BlockCholesky& a, const std::vector<ContactPoint>& points, const VecX& impulse,
                          ContactOperatorWork& work, VecX& dv) {
  check_impulse(points, impulse);
  work.rhs.setZero(a.size());
  for (std::size_t k = 0; k < points.size(); ++k)
    work.rhs.segment<3>(3 * points[k].node) += world_impulse(points[k], impulse, k);
  a.solve(work.rhs, work.response);
  dv += work.response;
}

void add_contact_response(const VecX& diagonal, const std::vector<ContactPoint>& points, const VecX& impulse,
                          VecX& dv) {
  check_impulse(points, impulse);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const int node = points[k].node;
    dv.segment<3>(3 * node) += diagonal.segment<3>(3 * node).cwiseInverse().cwiseProduct(world_impulse(points[k], impulse, k));
  }
}

}  // namespace lockworm::physics
