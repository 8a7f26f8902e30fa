#include "physics/sparse_ldlt.hpp"

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lockworm::physics {

namespace {

// Right-hand sides solved together by inverse_submatrix. The requested dofs
// are taken in pivot order, so a block's columns start within a few rows of
// each other (the three dofs of a node are adjacent pivots) and every entry
// of L read is used kBlock times. Measured on the worm: 8 is 15-20 % faster
// than 4, 12 no better than 8.
constexpr int kBlock = 8;
// One row of that block, held in registers (a local copy also tells the
// compiler that the updates of other rows cannot change it).
using Row = Eigen::Array<double, 1, kBlock>;

[[noreturn]] void fail(const char* what, const cholmod_common& c) {
  throw std::runtime_error(std::string("SparseLdlt: ") + what + " failed (CHOLMOD status " +
                           std::to_string(c.status) + ")");
}

// A dense column vector as CHOLMOD sees it, sharing the data.
cholmod_dense view(const VecX& b) {
  cholmod_dense d{};
  d.nrow = static_cast<std::size_t>(b.size());
  d.ncol = 1;
  d.nzmax = d.nrow;
  d.d = d.nrow;
  d.x = const_cast<double*>(b.data());  // CHOLMOD reads B only
  d.z = nullptr;
  d.xtype = CHOLMOD_REAL;
  d.dtype = CHOLMOD_DOUBLE;
  return d;
}

// triu(P A P^T) as CHOLMOD reads it (stype +1, rows unsorted), sharing the
// vectors' data.
cholmod_sparse view_upper(int n, std::vector<int>& start, std::vector<int>& row, std::vector<double>& value) {
  cholmod_sparse c{};
  c.nrow = c.ncol = static_cast<std::size_t>(n);
  c.nzmax = value.size();
  c.p = start.data();
  c.i = row.data();
  c.x = value.data();
  c.stype = 1;
  c.itype = CHOLMOD_INT;
  c.xtype = CHOLMOD_REAL;
  c.dtype = CHOLMOD_DOUBLE;
  c.sorted = 0;
  c.packed = 1;
  return c;
}

}  // namespace

SparseLdlt::SparseLdlt() : common_(new cholmod_common) {
  cholmod_start(common_);
  // Eigen::CholmodDecomposition's settings (final_asis: keep LDL^T as
  // computed), but always simplicial: see the header.
  common_->final_asis = 1;
  common_->supernodal = CHOLMOD_SIMPLICIAL;
  // Failures are reported to the caller (a thrown error, or factorize()
  // returning false); CHOLMOD's own messages would go to stdout.
  common_->print = 0;
}

SparseLdlt::~SparseLdlt() {
  cholmod_free_dense(&solution_, common_);
  cholmod_free_dense(&work_y_, common_);
  cholmod_free_dense(&work_e_, common_);
  cholmod_free_factor(&factor_, common_);
  cholmod_finish(common_);
  delete common_;
}

void SparseLdlt::analyse(const SparseMatrix& a) {
  if (a.rows() != a.cols()) throw std::invalid_argument("SparseLdlt::analyse: matrix is not square");
  cholmod_free_factor(&factor_, common_);
  factorized_ = false;
  n_ = static_cast<int>(a.rows());
  const std::size_t n = static_cast<std::size_t>(n_);

  // CHOLMOD's choice of P (its fill-reducing ordering, postordered) on A.
  {
    cholmod_sparse view_a = Eigen::viewAsCholmod(a.selfadjointView<Eigen::Lower>());
    cholmod_factor* chosen = cholmod_analyze(&view_a, common_);
    if (chosen == nullptr) fail("analysis", *common_);
    const int* perm = static_cast<const int*>(chosen->Perm);
    pivot_dof_.assign(perm, perm + n);
    cholmod_free_factor(&chosen, common_);
  }
  position_.assign(n, 0);
  for (int k = 0; k < n_; ++k) position_[static_cast<std::size_t>(pivot_dof_[static_cast<std::size_t>(k)])] = k;

  // triu(P A P^T) from A's lower triangle: entry (i, j), i >= j, moves to
  // (min, max) of their pivot positions. Each column's entries are in the
  // order CHOLMOD's own permuted transpose puts them (pivot by pivot, then
  // A's order): the factorisation's sums follow that order.
  a_start_.assign(a.outerIndexPtr(), a.outerIndexPtr() + n + 1);
  a_row_.assign(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros());
  std::vector<std::vector<std::pair<int, int>>> columns(n);  // (row, index in A's values)
  for (int pj = 0; pj < n_; ++pj) {
    const int j = pivot_dof_[static_cast<std::size_t>(pj)];
    for (int k = a_start_[static_cast<std::size_t>(j)]; k < a_start_[static_cast<std::size_t>(j) + 1]; ++k) {
      const int i = a_row_[static_cast<std::size_t>(k)];
      if (i < j) continue;  // the upper triangle, when A stores both
      const int pi = position_[static_cast<std::size_t>(i)];
      columns[static_cast<std::size_t>(std::max(pi, pj))].emplace_back(std::min(pi, pj), k);
    }
  }
  permuted_start_.assign(1, 0);
  permuted_row_.clear();
  value_of_.clear();
  for (const auto& column : columns) {
    for (const auto& [row, k] : column) {
      permuted_row_.push_back(row);
      value_of_.push_back(k);
    }
    permuted_start_.push_back(static_cast<int>(permuted_row_.size()));
  }
  permuted_value_.assign(permuted_row_.size(), 0.0);
  permuted_b_.resize(n_);

  // Its symbolic factorisation in the natural order: no reordering and no
  // postorder, P being postordered already.
  const int methods = common_->nmethods, ordering = common_->method[0].ordering, postorder = common_->postorder;
  common_->nmethods = 1;
  common_->method[0].ordering = CHOLMOD_NATURAL;
  common_->postorder = 0;
  cholmod_sparse c = view_upper(n_, permuted_start_, permuted_row_, permuted_value_);
  factor_ = cholmod_analyze(&c, common_);
  common_->nmethods = methods;
  common_->method[0].ordering = ordering;
  common_->postorder = postorder;
  if (factor_ == nullptr) fail("analysis", *common_);
  if (factor_->is_super) throw std::logic_error("SparseLdlt: CHOLMOD returned a supernodal factor");
  if (factor_->ordering != CHOLMOD_NATURAL) throw std::logic_error("SparseLdlt: CHOLMOD reordered the permuted matrix");
}

bool SparseLdlt::factorize(const SparseMatrix& a) {
  if (factor_ == nullptr) throw std::logic_error("SparseLdlt::factorize before analyse");
  if (a.rows() != n_ || a.cols() != n_) throw std::invalid_argument("SparseLdlt::factorize: size differs from the analysed matrix");
  if (!a.isCompressed() || a.nonZeros() != static_cast<Eigen::Index>(a_row_.size()) ||
      !std::equal(a_start_.begin(), a_start_.end(), a.outerIndexPtr()) ||
      !std::equal(a_row_.begin(), a_row_.end(), a.innerIndexPtr()))
    throw std::invalid_argument("SparseLdlt::factorize: pattern differs from the analysed matrix");
  factorized_ = false;
  const double* value = a.valuePtr();
  for (std::size_t k = 0; k < permuted_value_.size(); ++k) permuted_value_[k] = value[value_of_[k]];
  cholmod_sparse c = view_upper(n_, permuted_start_, permuted_row_, permuted_value_);
  // A zero pivot is a warning for CHOLMOD (status CHOLMOD_NOT_POSDEF,
  // factor->minor < n), not a failure.
  if (!cholmod_factorize(&c, factor_, common_) && common_->status < CHOLMOD_OK) fail("factorisation", *common_);
  if (factor_->minor != factor_->n) return false;
  // inverse_submatrix relies on CHOLMOD's layout of a simplicial LDL^T factor:
  // D_j is the first entry of column j, the rest of the column lies below it.
  if (factor_->is_super || factor_->is_ll || factor_->xtype != CHOLMOD_REAL)
    throw std::logic_error("SparseLdlt: expected a real simplicial LDL^T factor");
  // CHOLMOD's LDL^T stops only at a zero pivot and happily factors an
  // indefinite matrix; positive definite means every D_j > 0.
  const int* lp = static_cast<const int*>(factor_->p);
  const double* lx = static_cast<const double*>(factor_->x);
  for (int j = 0; j < n_; ++j)
    if (!(lx[lp[j]] > 0.0) || !std::isfinite(lx[lp[j]])) return false;
  factorized_ = true;
  return true;
}

void SparseLdlt::require_factor() const {
  if (!factorized_) throw std::logic_error("SparseLdlt: no valid factorisation");
}

void SparseLdlt::solve(const VecX& b, VecX& x) {
  require_factor();
  if (b.size() != n_) throw std::invalid_argument("SparseLdlt::solve: right-hand side has the wrong size");
  for (int k = 0; k < n_; ++k) permuted_b_[k] = b[pivot_dof_[static_cast<std::size_t>(k)]];
  cholmod_dense view_b = view(permuted_b_);
  if (!cholmod_solve2(CHOLMOD_A, factor_, &view_b, nullptr, &solution_, nullptr, &work_y_, &work_e_, common_))
    fail("solve", *common_);
  const double* y = static_cast<const double*>(solution_->x);
  x.resize(n_);
  for (int k = 0; k < n_; ++k) x[pivot_dof_[static_cast<std::size_t>(k)]] = y[k];
}

void SparseLdlt::inverse_submatrix(const std::vector<int>& dofs, Eigen::MatrixXd& out) {
  require_factor();
  const int q = static_cast<int>(dofs.size());
  out.resize(q, q);
  if (q == 0) return;
  for (int d : dofs)
    if (d < 0 || d >= n_) throw std::invalid_argument("SparseLdlt::inverse_submatrix: dof " + std::to_string(d) + " out of range");

  const int* lp = static_cast<const int*>(factor_->p);
  const int* li = static_cast<const int*>(factor_->i);
  const int* lnz = static_cast<const int*>(factor_->nz);
  const double* lx = static_cast<const double*>(factor_->x);
  const auto pos = [&](int k) { return position_[static_cast<std::size_t>(dofs[static_cast<std::size_t>(k)])]; };

  order_.resize(static_cast<std::size_t>(q));
  for (int k = 0; k < q; ++k) order_[static_cast<std::size_t>(k)] = k;
  // Pivot positions are distinct for distinct dofs, so this order is unique.
  std::sort(order_.begin(), order_.end(), [&](int a, int b) { return pos(a) < pos(b); });
  for (int k = 1; k < q; ++k)
    if (pos(order_[static_cast<std::size_t>(k)]) == pos(order_[static_cast<std::size_t>(k - 1)]))
      throw std::invalid_argument("SparseLdlt::inverse_submatrix: repeated dof");

  block_.resize(static_cast<std::size_t>(n_) * kBlock);
  double* y = block_.data();
  for (int first = 0; first < q; first += kBlock) {
    const int width = std::min(kBlock, q - first);
    const int start = pos(order_[static_cast<std::size_t>(first)]);
    std::fill(y + static_cast<std::ptrdiff_t>(start) * kBlock, y + static_cast<std::ptrdiff_t>(n_) * kBlock, 0.0);
    for (int c = 0; c < width; ++c) y[static_cast<std::ptrdiff_t>(pos(order_[static_cast<std::size_t>(first + c)])) * kBlock + c] = 1.0;

    // L Y = E on rows start..n-1 (column-oriented: each finished row of Y
    // updates the rows below it in L's column).
    for (int j = start; j < n_; ++j) {
      const Row yj = Row::Map(y + static_cast<std::ptrdiff_t>(j) * kBlock);
      if ((yj == 0.0).all()) continue;  // rows outside every column's reach
      for (int p = lp[j] + 1; p < lp[j] + lnz[j]; ++p)
        Row::Map(y + static_cast<std::ptrdiff_t>(li[p]) * kBlock) -= lx[p] * yj;
    }
    // D L^T Z = Y from row n-1 up to row start (row-oriented: each row needs
    // only the rows below it, all at or after start).
    for (int j = n_ - 1; j >= start; --j) {
      const double* row = y + static_cast<std::ptrdiff_t>(j) * kBlock;
      Row z = Row::Map(row) / lx[lp[j]];
      for (int p = lp[j] + 1; p < lp[j] + lnz[j]; ++p) z -= lx[p] * Row::Map(y + static_cast<std::ptrdiff_t>(li[p]) * kBlock);
      Row::Map(y + static_cast<std::ptrdiff_t>(j) * kBlock) = z;
    }
    // Entries of these columns with every requested dof at or after them in
    // pivot order; within the block only the lower triangle, so that each
    // entry is computed once and out is exactly symmetric.
    for (int r = first; r < q; ++r) {
      const int row_dof = order_[static_cast<std::size_t>(r)];
      const double* row = y + static_cast<std::ptrdiff_t>(pos(row_dof)) * kBlock;
      for (int c = 0; c < width && first + c <= r; ++c) {
        const int col_dof = order_[static_cast<std::size_t>(first + c)];
        out(row_dof, col_dof) = row[c];
        out(col_dof, row_dof) = row[c];
      }
    }
  }
}

}  // namespace lockworm::physics
