// Sparse symmetric positive definite solves with CHOLMOD's simplicial LDL^T
// factorisation, P A P^T = L D L^T, and the one thing Eigen's CHOLMOD wrapper
// cannot give: selected entries of A^-1 (the contact Delassus operator needs
// the dense block of A^-1 on the contact dofs, nothing else). The wrapper keeps
// the factor and every workspace between steps, so a step allocates nothing
// large.
//
// The analysis and factorisation use the settings of
// Eigen::CholmodDecomposition (its automatic mode) except that the factor is
// always simplicial: the selected inverse reads L column by column.
//
// The permutation is this class's, not CHOLMOD's: analyse() lets CHOLMOD
// choose P on A, then keeps the upper triangle of P A P^T with a map from
// each of its entries to A's, and has CHOLMOD analyse that matrix in its
// natural order. factorize() then only gathers A's values through the map;
// given A with P inside its factor, CHOLMOD would build the permuted
// transpose itself on every factorisation (5 % of a worm's step, measured
// with perf). The factor, and every solve, are the same to the bit: the same
// numbers in the same elimination order, the permutations being copies. For the
// worm with 4 nodes a ring (25 to 200 rings) CHOLMOD's automatic choice is
// simplicial anyway, so those solves are the ones Eigen's wrapper made; only
// the largest bodies (e.g. 200 rings of 8 nodes, flops / nnz(L) = 43 against
// CHOLMOD's switch at 40) would have been factored supernodally.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "physics/types.hpp"

struct cholmod_common_struct;
struct cholmod_factor_struct;
struct cholmod_dense_struct;

namespace lockworm::physics {

class SparseLdlt {
 public:
  SparseLdlt();
  ~SparseLdlt();
  SparseLdlt(const SparseLdlt&) = delete;
  SparseLdlt& operator=(const SparseLdlt&) = delete;

  // Fill-reducing ordering and symbolic factorisation of the pattern of a
  // (only its lower triangle is read; a may store both). Throws
  // std::runtime_error when CHOLMOD fails.
  void analyse(const SparseMatrix& a);
  // Numeric factorisation of a, which must have the analysed pattern. Returns
  // false when a is not positive definite (some D_j <= 0, or not finite); the
  // factor is then unusable.
  bool factorize(const SparseMatrix& a);

  int size() const { return n_; }

  // x = A^-1 b.
  void solve(const VecX& b, VecX& x);

  // out = A^-1 restricted to rows and columns `dofs` (distinct indices), as a
  // dense |dofs| x |dofs| matrix in the order given. Exactly symmetric.
  //
  // Column c of A^-1 is P^T L^-T D^-1 L^-1 P e_c. In CHOLMOD's elimination
  // order every parent comes after its children, so the rows at or after
  // c's pivot position k form a set closed under the backward solve: they
  // need only y = L^-1 e_k (zero before k) and each other. Taking the
  // requested dofs in pivot order, the column of the one at position k is
  // therefore solved on rows k..n-1 only and supplies the entries with every
  // requested dof at or after k; symmetry gives the rest. On a long body (the
  // elimination tree is nearly a path) that halves the work of full solves
  // and never forms the dofs x |dofs| matrix A^-1 J^T.
  void inverse_submatrix(const std::vector<int>& dofs, Eigen::MatrixXd& out);

 private:
  void require_factor() const;

  cholmod_common_struct* common_ = nullptr;
  cholmod_factor_struct* factor_ = nullptr;  // of P A P^T, in its natural order
  bool factorized_ = false;
  int n_ = 0;
  std::vector<int> pivot_dof_;  // P: the dof at each pivot position
  std::vector<int> position_;   // pivot position of each dof (P's inverse)
  // triu(P A P^T) in compressed columns, and for each of its
  // entries the index of the same entry in the analysed A's values.
  std::vector<int> permuted_start_;
  std::vector<int> permuted_row_;
  std::vector<double> permuted_value_;
  std::vector<int> value_of_;
  // The analysed A's pattern, which factorize() requires.
  std::vector<int> a_start_;
  std::vector<int> a_row_;
  VecX permuted_b_;
  // cholmod_solve2 reuses these between calls instead of allocating.
  cholmod_dense_struct* solution_ = nullptr;
  cholmod_dense_struct* work_y_ = nullptr;
  cholmod_dense_struct* work_e_ = nullptr;
  // inverse_submatrix: a block of right-hand sides, row-major so that the
  // values of one row sit together, and the pivot order of the dofs.
  std::vector<double> block_;
  std::vector<int> order_;
};

}  // namespace lockworm::physics
