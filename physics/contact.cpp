// Blocked projected Gauss-Seidel for the frictional contact NCP.
//
// Local solver. Each contact's 3x3 problem is split into its normal and its
// tangential part and each part is solved exactly given the other:
//   * normal: the scalar LCP  p_n = max(0, -(b_n + gap/dt + W_nt p_t) / W_nn);
//   * tangential, for that p_n: maximum dissipation over the ellipse is the
//     variational inequality  -u_t in N_E(p_t),  u_t = c + W_tt p_t, which for
//     symmetric W_tt is the convex QP  min 1/2 p' W_tt p + c' p  over the
//     ellipse E. With p = D s, D = diag(mu1, mu2), E becomes the disk |s| <= p_n
//     and the QP a 2D trust-region subproblem, solved exactly through its
//     secular equation.
// The plain "scaled-space radial projection" of the stick candidate was not
// used: it lands on the boundary but, unless D W_tt D is a multiple of the
// identity (e.g. any mu1 != mu2 on a free particle), not at the point that
// opposes the resulting slip velocity, so the slip law would be violated.
// When W_nt != 0 the two parts are alternated a few times per visit; the
// outer sweeps take care of whatever coupling is left.
#include "physics/contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace lockworm::physics {
namespace {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

// Relative size below which an eigenvalue of D W_tt D, or a component of the
// scaled tangential velocity along it, counts as zero. Round-off of a
// rank-deficient W_tt must not be mistaken for a stiff direction with an
// enormous stick impulse.
constexpr double kNegligible = 1e-13;
// Diagonal entries W_nn this far below the largest one belong to contacts
// whose node cannot be moved (pinned or numerically infinite mass); pushing on
// them would only produce huge, meaningless impulses.
constexpr double kInertDiagonal = 1e-12;
// Normal/tangential alternations per contact visit when they are coupled.
constexpr int kLocalPasses = 4;

struct LocalBlock {
  Mat3 w;           // W_ii
  double bias = 0;  // gap / dt, turns the position-level Signorini into velocity form
  Vec2 mu;
  Mat2 basis;       // eigenvectors of D W_tt D
  Vec2 eig;         // its eigenvalues, clamped to >= 0, ascending
  bool inert = false;
  bool frictionless = false;
  bool coupled = false;  // W_nt != 0
};

void validate(const ContactProblem& pr, const NcpSettings& st, const VecX& warm_start) {
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(pr.points.size());
  const std::string want = std::to_string(n) + " (3 x " + std::to_string(pr.points.size()) +
                           " contacts)";
  if (pr.delassus.rows() != n || pr.delassus.cols() != n)
    throw std::invalid_argument("solve_contact_ncp: delassus is " +
                                std::to_string(pr.delassus.rows()) + "x" +
                                std::to_string(pr.delassus.cols()) + ", expected square of size " +
                                want);
  if (pr.free_velocity.size() != n)
    throw std::invalid_argument("solve_contact_ncp: free_velocity has size " +
                                std::to_string(pr.free_velocity.size()) + ", expected " + want);
  if (!(pr.dt > 0.0) || !std::isfinite(pr.dt))
    throw std::invalid_argument("solve_contact_ncp: dt must be positive and finite, got " +
                                std::to_string(pr.dt));
  if (st.max_iterations < 1)
    throw std::invalid_argument("solve_contact_ncp: max_iterations must be >= 1, got " +
                                std::to_string(st.max_iterations));
  if (!(st.tolerance >= 0.0))
    throw std::invalid_argument("solve_contact_ncp: tolerance must be >= 0");
  for (std::size_t i = 0; i < pr.points.size(); ++i) {
    const ContactPoint& c = pr.points[i];
    // Written as !(x >= 0) so that NaN is rejected as well.
    if (!(c.mu_t1 >= 0.0) || !(c.mu_t2 >= 0.0) || !std::isfinite(c.mu_t1) ||
        !std::isfinite(c.mu_t2))
      throw std::invalid_argument("solve_contact_ncp: contact " + std::to_string(i) +
                                  " has a negative or non-finite friction coefficient (mu_t1=" +
                                  std::to_string(c.mu_t1) + ", mu_t2=" + std::to_string(c.mu_t2) +
                                  ")");
    if (!std::isfinite(c.gap))
      throw std::invalid_argument("solve_contact_ncp: contact " + std::to_string(i) +
                                  " has a non-finite gap");
  }
  // A NaN here would silently poison every impulse through u = u_free + W p.
  if (!pr.delassus.allFinite())
    throw std::invalid_argument("solve_contact_ncp: delassus has non-finite entries");
  if (!pr.free_velocity.allFinite())
    throw std::invalid_argument("solve_contact_ncp: free_velocity has non-finite entries");
  if (warm_start.size() == n && !warm_start.allFinite())
    throw std::invalid_argument("solve_contact_ncp: warm_start has non-finite entries");
}

std::vector<LocalBlock> prepare_blocks(const ContactProblem& pr) {
  const int m = static_cast<int>(pr.points.size());
  const double max_diag = pr.delassus.diagonal().cwiseAbs().maxCoeff();
  std::vector<LocalBlock> blocks(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) {
    const ContactPoint& c = pr.points[static_cast<std::size_t>(i)];
    LocalBlock& b = blocks[static_cast<std::size_t>(i)];
    b.w = pr.delassus.block<3, 3>(3 * i, 3 * i);
    b.bias = c.gap / pr.dt;
    b.mu = Vec2(c.mu_t1, c.mu_t2);
    b.inert = !(b.w(0, 0) > kInertDiagonal * max_diag);
    b.frictionless = c.mu_t1 == 0.0 && c.mu_t2 == 0.0;
    b.coupled = b.w(0, 1) != 0.0 || b.w(0, 2) != 0.0 || b.w(1, 0) != 0.0 || b.w(2, 0) != 0.0;
    if (b.inert || b.frictionless) continue;
    // Symmetrised: the maximum-dissipation VI is a QP only for the symmetric
    // part, and W is symmetric up to round-off anyway.
    const Mat2 wtt = 0.5 * (b.w.bottomRightCorner<2, 2>() + b.w.bottomRightCorner<2, 2>().transpose());
    const Mat2 a = b.mu.asDiagonal() * wtt * b.mu.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Mat2> es;
    es.computeDirect(a);
    b.basis = es.eigenvectors();
    b.eig = es.eigenvalues().cwiseMax(0.0);
    if (b.eig(0) <= kNegligible * b.eig(1)) b.eig(0) = 0.0;
  }
  return blocks;
}

// Tangential impulse for a fixed normal impulse: minimises
// 1/2 p' W_tt p + c' p over the ellipse of radius p_n, where c is the
// tangential velocity the contact would have with p_t = 0.
Vec2 solve_friction(const LocalBlock& b, const Vec2& c, double p_n) {
  if (b.frictionless || p_n <= 0.0) return Vec2::Zero();
  // In scaled coordinates s = D^-1 p, with the eigenbasis of A = D W_tt D.
  Vec2 h = b.basis.transpose() * b.mu.cwiseProduct(c);
  const double h_norm = h.norm();
  if (h_norm == 0.0) return Vec2::Zero();
  const Vec2& l = b.eig;
  const double r = p_n;

  bool interior = true;
  Vec2 s;
  for (int k = 0; k < 2; ++k) {
    if (l(k) > 0.0) {
      s(k) = -h(k) / l(k);
    } else if (std::abs(h(k)) <= kNegligible * h_norm) {
      // No friction can change this direction and it barely moves: leave it.
      h(k) = 0.0;
      s(k) = 0.0;
    } else {
      interior = false;  // unbounded descent direction: must slip
    }
  }
  if (interior && s.norm() <= r) return b.mu.cwiseProduct(b.basis * s);

  // Slip: s(lambda) = -(A + lambda I)^-1 h with |s| = r, lambda > 0. The root
  // of psi(lambda) = 1/|s(lambda)| - 1/r is bracketed by the bounds
  // |h|/(l_max + lambda) <= |s| <= |h|/(l_min + lambda); psi is increasing and
  // concave, so safeguarded Newton converges quickly.
  const double hn = h.norm();
  double lo = std::max(0.0, hn / r - l(1));
  double hi = std::max(lo, hn / r - l(0));
  double lambda = hi;
  for (int it = 0; it < 100 && hi > lo; ++it) {
    double phi = 0.0, dphi = 0.0;
    bool finite = true;
    for (int k = 0; k < 2; ++k) {
      if (h(k) == 0.0) continue;
      const double d = l(k) + lambda;
      if (d <= 0.0) {
        finite = false;
        break;
      }
      const double t = h(k) * h(k) / (d * d);
      phi += t;
      dphi += t / d;
    }
    if (!finite) {
      lo = lambda;
      lambda = 0.5 * (lo + hi);
      continue;
    }
    const double norm = std::sqrt(phi);
    const double psi = 1.0 / norm - 1.0 / r;
    if (psi >= 0.0)
      hi = lambda;
    else
      lo = lambda;
    if (std::abs(psi) * r <= 1e-15 || hi - lo <= 1e-15 * hi) break;
    const double dpsi = dphi / (phi * norm);
    double next = lambda - psi / dpsi;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    lambda = next;
  }
  for (int k = 0; k < 2; ++k) s(k) = h(k) == 0.0 ? 0.0 : -h(k) / (l(k) + lambda);
  // Put it exactly on the boundary; the root is accurate to round-off anyway.
  const double sn = s.norm();
  if (sn > 0.0) s *= r / sn;
  return b.mu.cwiseProduct(b.basis * s);
}

// Impulse of one contact given the velocity b it would have with its own
// impulse removed (u_i = b + W_ii p_i).
Vec3 solve_local(const LocalBlock& blk, const Vec3& b, const Vec3& p_start) {
  if (blk.inert) return Vec3::Zero();
  Vec3 q = p_start;
  const int passes = blk.coupled ? kLocalPasses : 1;
  for (int pass = 0; pass < passes; ++pass) {
    const double un_wo_self_n = b(0) + blk.bias + blk.w(0, 1) * q(1) + blk.w(0, 2) * q(2);
    const double pn = std::max(0.0, -un_wo_self_n / blk.w(0, 0));
    const Vec2 c = b.tail<2>() + blk.w.block<2, 1>(1, 0) * pn;
    const Vec2 pt = solve_friction(blk, c, pn);
    const Vec3 next(pn, pt(0), pt(1));
    const double change = (next - q).cwiseAbs().maxCoeff();
    q = next;
    if (change <= 1e-15 * q.cwiseAbs().maxCoeff()) break;
  }
  return q;
}

// The natural-map residual of the NCP at p, with u = u_free + W p: zero
// exactly at a solution, whatever the solver. Per contact, in impulse units
// (rho = 1 / W_nn turns a velocity into the impulse that would cancel it):
//   Signorini: p_n - max(0, p_n - rho (u_n + gap/dt));
//   Coulomb, in the scaled space q = D^-1 p_t where the ellipse is the disk
//   |q| <= p_n: q - proj_disk(q - rho D u_t), which vanishes exactly when
//   p_t is inside the ellipse and -u_t lies in its normal cone there (stick,
//   or slip opposing the motion on the boundary: maximum dissipation).
// The largest over the contacts, over the largest impulse.
double complementarity_residual(const std::vector<LocalBlock>& blocks, const VecX& p, const VecX& u) {
  double worst = 0.0;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const LocalBlock& b = blocks[i];
    if (b.inert) continue;
    const auto k = static_cast<Eigen::Index>(3 * i);
    const double rho = 1.0 / b.w(0, 0);
    const double pn = p(k);
    double r = std::abs(pn - std::max(0.0, pn - rho * (u(k) + b.bias)));
    Vec2 q = Vec2::Zero(), z = Vec2::Zero();
    for (int t = 0; t < 2; ++t) {
      const double pt = p(k + 1 + t);
      if (b.mu(t) > 0.0) {
        q(t) = pt / b.mu(t);
        z(t) = q(t) - rho * b.mu(t) * u(k + 1 + t);
      } else {
        r = std::max(r, std::abs(pt));  // no friction this way: no impulse
      }
    }
    const double radius = std::max(pn, 0.0);
    const double zn = z.norm();
    const Vec2 projected = zn > radius ? Vec2(z * (radius / zn)) : z;
    r = std::max(r, (q - projected).cwiseAbs().maxCoeff());
    worst = std::max(worst, r);
  }
  return worst / (p.cwiseAbs().maxCoeff() + std::numeric_limits<double>::min());
}

}  // namespace

NcpResult solve_contact_ncp(const ContactProblem& problem, const NcpSettings& settings,
                            const VecX& warm_start) {
  validate(problem, settings, warm_start);
  const int m = static_cast<int>(problem.points.size());
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(m);
  NcpResult res;
  if (m == 0) {
    res.impulse.resize(0);
    res.converged = true;
    return res;
  }

  const std::vector<LocalBlock> blocks = prepare_blocks(problem);
  const Eigen::MatrixXd& W = problem.delassus;

  VecX& p = res.impulse;
  if (warm_start.size() == n)
    p = warm_start;
  else
    p = VecX::Zero(n);
  // Kept equal to u_free + W p by rank-3 column updates after every contact
  // visit, so a visit costs O(m) instead of the O(m^2) of recomputing it.
  VecX u = problem.free_velocity;
  u.noalias() += W * p;

  constexpr double kTiny = std::numeric_limits<double>::min();
  for (int sweep = 0; sweep < settings.max_iterations; ++sweep) {
    double max_change = 0.0;
    for (int i = 0; i < m; ++i) {
      const LocalBlock& blk = blocks[static_cast<std::size_t>(i)];
      const Vec3 p_old = p.segment<3>(3 * i);
      const Vec3 b = u.segment<3>(3 * i) - blk.w * p_old;
      const Vec3 p_new = solve_local(blk, b, p_old);
      const Vec3 dp = p_new - p_old;
      for (int k = 0; k < 3; ++k) {
        if (dp(k) != 0.0) u.noalias() += W.col(3 * i + k) * dp(k);
      }
      p.segment<3>(3 * i) = p_new;
      max_change = std::max(max_change, dp.cwiseAbs().maxCoeff());
    }
    res.iterations = sweep + 1;
    res.residual = max_change / (p.cwiseAbs().maxCoeff() + kTiny);
    res.complementarity = complementarity_residual(blocks, p, u);
    if (res.complementarity <= settings.tolerance) {
      res.converged = true;
      break;
    }
  }
  return res;
}

}  // namespace lockworm::physics
