// The contact-space view of one step's linear system A dv = rhs, for the
// contact points handed to the NCP (contact.hpp):
//   W = J A^-1 J^T         the Delassus operator, 3m x 3m
//   dv_c = A^-1 J^T p      the velocity response to the impulses p.
// J (3m x dofs) has one nonzero 3x3 block per contact: the contact's frame F
// (rows n, t1, t2) on its node's three dofs. It is used in that compact form,
// (node, frame) per point; a sparse matrix would only add indexing. Then
//   W_ab = F_a (A^-1)_(node a, node b) F_b^T,
// so W needs exactly the dense block of A^-1 on the contact nodes, which the
// sparse factor supplies directly (BlockCholesky::inverse_submatrix), and J^T p
// is F_a^T p_a scattered on node a's dofs.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "physics/contact.hpp"
#include "physics/model.hpp"
#include "physics/block_cholesky.hpp"

namespace lockworm::physics {

// Contact frame of a node on the floor: normal +z, t1 along the body axis at
// the node's ring (projected onto the floor), t2 = n x t1 across it. centres
// are the ring centres (ring_centres()), empty for a body without rings
// (then t1 = +x).
Mat3 floor_frame(const Model& model, const std::vector<Vec3>& centres, int node_id);

// Scratch space kept between steps so that the contact stage does not
// allocate per step (beyond resizing W when the number of contacts changes).
struct ContactOperatorWork {
  std::vector<int> dofs;
  // Points sharing a node (a node on the floor and on a pillar): the
  // distinct nodes, each point's slot among them, and A^-1 on their dofs.
  std::vector<int> nodes;
  std::vector<int> point_slot;
  std::vector<int> slot_of_node;
  Eigen::MatrixXd node_inverse;
  VecX rhs;
  VecX response;
};

// W for A given by its factorisation. Exactly symmetric. Points may share a
// node (then their blocks couple through that node's block of A^-1).
void delassus_operator(BlockCholesky& a, const std::vector<ContactPoint>& points, ContactOperatorWork& work,
                       Eigen::MatrixXd& w);
// W for a diagonal A (symplectic Euler: A = M, per dof): block diagonal per node.
void delassus_operator(const VecX& diagonal, const std::vector<ContactPoint>& points, Eigen::MatrixXd& w);

// dv += A^-1 J^T p, p in the contact frames (3m, blocks ordered as points).
void add_contact_response(BlockCholesky& a, const std::vector<ContactPoint>& points, const VecX& impulse,
                          ContactOperatorWork& work, VecX& dv);
void add_contact_response(const VecX& diagonal, const std::vector<ContactPoint>& points, const VecX& impulse,
                          VecX& dv);

}  // namespace lockworm::physics
