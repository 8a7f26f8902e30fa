#include "physics/fem.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace lockworm::physics {

namespace {

using Mat83 = Eigen::Matrix<double, 8, 3>;
using Mat38 = Eigen::Matrix<double, 3, 8>;
using Mat24 = Eigen::Matrix<double, 24, 24>;

// (xi, eta, zeta) sign of each node; the g-th Gauss point sits on the ray to
// node g, so one table serves both.
constexpr std::array<std::array<double, 3>, 8> kCorner = {
    {{-1, -1, -1}, {+1, -1, -1}, {+1, +1, -1}, {-1, +1, -1}, {-1, -1, +1}, {+1, -1, +1}, {+1, +1, +1}, {-1, +1, +1}}};

// A Jacobian determinant below this fraction of (element diameter)^3 means the
// element has collapsed: a unit cube gives 1/(8 * 3^1.5) ~ 0.024 and a square
// slab of relative thickness t about t / 23, so only slivers thinner than a
// few 1e-8 of their size are rejected.
constexpr double kDegenerateTol = 1e-9;

// Floor on |sigma_i + sigma_j| when inverting (tr(S) I - S). The rotation of
// an element that is folded flat (two singular values cancelling) is not
// defined; the floor keeps the exact Hessian finite instead of infinite.
constexpr double kMinSingularSum = 1e-6;

Mat83 reference_gradients(double xi, double eta, double zeta) {
  Mat83 d;
  for (int a = 0; a < 8; ++a) {
    const auto& s = kCorner[a];
    const double fx = 1.0 + s[0] * xi, fy = 1.0 + s[1] * eta, fz = 1.0 + s[2] * zeta;
    d(a, 0) = 0.125 * s[0] * fy * fz;
    d(a, 1) = 0.125 * fx * s[1] * fz;
    d(a, 2) = 0.125 * fx * fy * s[2];
  }
  return d;
}

// dN/dxi at the Gauss points never changes; build it once.
const std::array<Mat83, 8>& gauss_reference_gradients() {
  static const std::array<Mat83, 8> table = [] {
    std::array<Mat83, 8> t{};
    const double q = 1.0 / std::sqrt(3.0);
    for (int g = 0; g < 8; ++g) t[g] = reference_gradients(q * kCorner[g][0], q * kCorner[g][1], q * kCorner[g][2]);
    return t;
  }();
  return table;
}

Mat38 gather(const std::array<int, 8>& nodes, const VecX& x) {
  Mat38 out;
  for (int a = 0; a < 8; ++a) out.col(a) = x.segment<3>(3 * nodes[a]);
  return out;
}

std::string describe(const std::array<int, 8>& nodes) {
  std::ostringstream s;
  s << "hex element (nodes";
  for (int n : nodes) s << ' ' << n;
  s << ')';
  return s.str();
}

// Columns are the cross products of X's columns, so X^-T = cofactor(X) / det X.
Mat3 cofactor(const Mat3& X) {
  Mat3 c;
  c.col(0) = X.col(1).cross(X.col(2));
  c.col(1) = X.col(2).cross(X.col(0));
  c.col(2) = X.col(0).cross(X.col(1));
  return c;
}

// Where F is near a rotation, |F^T F - I| below 1/2 (so every singular
// value lies between 0.70 and 1.23; every Gauss point of the swimming
// connectome worm was, over 2 s), and det F > 0, the Newton-Schulz
// iteration X <- X (3 I - X^T X) / 2 finds the orthogonal polar factor
// with products alone: a singular value 1 + e goes to 1 - 3/2 e^2 + O(e^3),
// so from e = 0.2 five passes reach round-off, each about 45 multiply-adds
// against the Newton pass's 120 with its two square roots and two
// divisions, whose latency bounded the Newton passes even interleaved
// (bench speed, 2026-12-25: the water connectome's loop on hls 13 % faster).
// It converges for singular values below sqrt 3, far outside the gate.
constexpr double kSchulzMaxSq = 0.25;
// |X^T X - I|^2 below this (|X^T X - I| < 1e-8, every singular value
// within 5e-9 of 1): the next pass leaves at most about 4e-17, round-off.
constexpr double kSchulzDoneSq = 1e-16;

// Gates for the Newton path. Shape: det F against (|F|/sqrt 3)^3, which is 1
// for a scaled rotation and tends to 0 as the element flattens; scale: keeps
// tr(S) I - S far from the clamp below, so both paths give the same result.
constexpr double kFastMinShape = 1e-2;
constexpr double kFastMinNormSq = 3e-4;

// Whether F is well enough shaped for the Newton iteration.
bool polar_gate(const Mat3& F) {
  const double norm_sq = F.squaredNorm();
  const double scale = norm_sq / 3.0;
  return norm_sq > kFastMinNormSq && F.determinant() > kFastMinShape * scale * std::sqrt(scale);
}

// The orthogonal polar factor of several matrices at once: Newton-Schulz
// where F is near a rotation (above), else the scaled Newton iteration
// X <- (zeta X + X^-T / zeta) / 2, several times cheaper than a 3x3 SVD and
// quadratic to machine precision, where det F is comfortably positive
// (polar_gate), so that the factor is the rotation we want. Each matrix
// runs its own iterations, operation for operation as alone, so each R is
// the same to the bit however many go together; together, their passes are
// interleaved, so that the processor overlaps their chains of operations.
// ok[p] is false where neither applies, det X stops being positive or the
// iteration does not converge: the caller's SVD handles those.
template <std::size_t N>
void polar_rotations(const std::array<Mat3, N>& F, std::array<Mat3, N>& R, std::array<bool, N>& ok) {
  enum class Way { none, schulz, newton };  // none: not (or no longer) iterating
  std::array<Mat3, N> X = F;
  std::array<double, N> step;
  std::array<Way, N> way;
  step.fill(1.0);
  ok.fill(false);
  std::size_t left = 0;
  for (std::size_t p = 0; p < N; ++p) {
    const bool near_rotation = (F[p].transpose() * F[p] - Mat3::Identity()).squaredNorm() < kSchulzMaxSq &&
                               F[p].determinant() > 0.0;
    way[p] = near_rotation ? Way::schulz : polar_gate(F[p]) ? Way::newton : Way::none;
    left += way[p] == Way::none ? 0 : 1;
  }
  const auto done = [&](std::size_t p, bool converged) {
    if (converged) R[p] = X[p];
    ok[p] = converged;
    way[p] = Way::none;
    --left;
  };
  for (int it = 0; it < 30 && left > 0; ++it)
    for (std::size_t p = 0; p < N; ++p) {
      if (way[p] == Way::schulz) {
        const Mat3 E = X[p].transpose() * X[p] - Mat3::Identity();
        const double e_sq = E.squaredNorm();
        const Mat3 next = X[p] - 0.5 * (X[p] * E);
        X[p] = next;
        if (e_sq < kSchulzDoneSq) done(p, true);
        continue;
      }
      if (way[p] != Way::newton) continue;
      const Mat3 cof = cofactor(X[p]);  // X^-T = cof / det
      const double det = X[p].col(0).dot(cof.col(0));
      if (!(det > 0.0)) {
        done(p, false);
        continue;
      }
      // Frobenius scaling speeds up the first steps; it must be switched
      // off near convergence or it spoils the quadratic rate. The step is
      // next = a X + b cof: two divisions, not one per entry.
      double a = 0.5, b = 0.5 / det;
      if (step[p] > 1e-2) {
        const double zeta = std::sqrt(std::sqrt(cof.squaredNorm() / (det * det * X[p].squaredNorm())));
        a = 0.5 * zeta;
        b = 0.5 / (zeta * det);
      }
      const Mat3 next = a * X[p] + b * cof;
      step[p] = (next - X[p]).norm();
      X[p] = next;
      // The rate is quadratic: the error left in next is about step^2 / 2,
      // below double precision once step < 1e-8. Waiting for step itself to
      // vanish took one more iteration (4.9 a call on the crawling worm)
      // that changed nothing above round-off.
      if (step[p] < 1e-8) done(p, true);
    }
}

// The corotated frame of one Gauss point: F = R S with det R = +1 and S
// symmetric, plus (on request) M = R (tr(S) I - S)^-1 R^T, which maps the
// skew part of a perturbation to the spin of R. M is kept factored as
// B diag(m) B^T because the stiffness only ever needs it in that form.
struct Corotation {
  Mat3 R;
  Mat3 B;
  Vec3 m;
};

Corotation corotate(const Mat3& F, bool want_m) {
  Corotation c;
  std::array<Mat3, 1> r{Mat3::Zero()};
  std::array<bool, 1> ok{};
  polar_rotations<1>({F}, r, ok);
  if (ok[0]) {
    c.R = r[0];
    if (want_m) {
      const Mat3 rt_f = c.R.transpose() * F;
      const Mat3 S = 0.5 * (rt_f + rt_f.transpose());
      // A is positive definite here, and symmetric, so A^-1 = cof(A) / det A.
      const Mat3 A = S.trace() * Mat3::Identity() - S;
      const Mat3 M = c.R * (cofactor(A) / A.determinant()) * c.R.transpose();
      c.B = Eigen::LLT<Mat3>(M).matrixL();
      c.m.setOnes();
    }
    return c;
  }

  // Inverted, flattened or tiny F: the SVD handles these. For det F < 0 the
  // smallest singular value carries the sign, so R stays a rotation (the
  // nearest one) and the energy pushes the element back out instead of
  // treating the mirror image as unstrained.
  const Eigen::JacobiSVD<Mat3> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 U = svd.matrixU();
  const Mat3& V = svd.matrixV();
  Vec3 sigma = svd.singularValues();
  if ((U * V.transpose()).determinant() < 0.0) {
    U.col(2) = -U.col(2);
    sigma(2) = -sigma(2);
  }
  c.R = U * V.transpose();
  if (want_m) {
    // tr(S) I - S = V diag(sigma_j + sigma_k) V^T, and R V = U.
    Vec3 inv;
    for (int i = 0; i < 3; ++i) {
      const double s = sigma.sum() - sigma(i);
      inv(i) = 1.0 / (std::abs(s) >= kMinSingularSum ? s : std::copysign(kMinSingularSum, s));
    }
    c.B = U;
    c.m = inv;
  }
  return c;
}

// corotate(F[g], false).R for each of an element's Gauss points, their
// iterations interleaved (polar_rotations): the same rotations.
void corotate_rotations(const std::array<Mat3, 8>& F, std::array<Mat3, 8>& R) {
  std::array<bool, 8> ok;
  polar_rotations(F, R, ok);
  for (std::size_t g = 0; g < 8; ++g)
    if (!ok[g]) R[g] = corotate(F[g], false).R;  // corotate's own fallback: the SVD
}

Mat3 skew(const Vec3& w) {
  Mat3 m;
  m << 0.0, -w(2), w(1), w(2), 0.0, -w(0), -w(1), w(0), 0.0;
  return m;
}

// The corotational law's energy density for F = R S.
double corotated_energy_density(const Lame& lame, const Mat3& F, const Mat3& R) {
  const double tr = (R.transpose() * F).trace() - 3.0;  // tr(S - I)
  return lame.mu * (F - R).squaredNorm() + 0.5 * lame.lambda * tr * tr;
}

double energy_density(FemMode mode, const Lame& lame, const Mat3& F) {
  if (mode == FemMode::linear) {
    const Mat3 eps = 0.5 * (F + F.transpose()) - Mat3::Identity();
    const double tr = eps.trace();
    return lame.mu * eps.squaredNorm() + 0.5 * lame.lambda * tr * tr;
  }
  return corotated_energy_density(lame, F, corotate(F, false).R);
}

// The corotational stress for F = R S. No dR terms: (F - R) : dR =
// (S - I) : [w]x = 0 as S - I is symmetric, and d tr(S) = tr(R^T dF) for the
// same reason.
Mat3 corotated_piola(const Lame& lame, const Mat3& F, const Mat3& R) {
  return 2.0 * lame.mu * (F - R) + lame.lambda * ((R.transpose() * F).trace() - 3.0) * R;
}

Mat3 first_piola(FemMode mode, const Lame& lame, const Mat3& F) {
  if (mode == FemMode::linear) {
    const Mat3 eps = 0.5 * (F + F.transpose()) - Mat3::Identity();
    return 2.0 * lame.mu * eps + lame.lambda * eps.trace() * Mat3::Identity();
  }
  return corotated_piola(lame, F, corotate(F, false).R);
}

// Fills grad_n/weight from rest positions; returns the Jacobian determinants.
std::array<double, 8> compute_geometry(const Mat38& X, HexElement& e) {
  const auto& ref = gauss_reference_gradients();
  std::array<double, 8> det{};
  for (int g = 0; g < 8; ++g) {
    const Mat3 J = X * ref[g];  // J_ij = dX_i / dxi_j
    det[g] = J.determinant();
    e.grad_n[g] = ref[g] * J.inverse();
    e.weight[g] = det[g];  // the 2-point Gauss weights are all 1
  }
  return det;
}

}  // namespace

Lame Lame::from_young_poisson(double young_modulus, double poisson_ratio) {
  if (!(young_modulus > 0.0) || !std::isfinite(young_modulus))
    throw std::invalid_argument("Lame: Young's modulus must be positive and finite, got " +
                                std::to_string(young_modulus));
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
    throw std::invalid_argument("Lame: Poisson ratio must lie in (-1, 0.5), got " + std::to_string(poisson_ratio));
  Lame l;
  l.mu = young_modulus / (2.0 * (1.0 + poisson_ratio));
  l.lambda = young_modulus * poisson_ratio / ((1.0 + poisson_ratio) * (1.0 - 2.0 * poisson_ratio));
  return l;
}

HexElement make_hex_element(std::array<int, 8> nodes, const VecX& rest_positions) {
  const Eigen::Index node_count = rest_positions.size() / 3;
  for (int a = 0; a < 8; ++a) {
    if (nodes[a] < 0 || nodes[a] >= node_count)
      throw std::invalid_argument(describe(nodes) + ": node id out of range (have " + std::to_string(node_count) +
                                  " nodes)");
    for (int b = 0; b < a; ++b)
      if (nodes[a] == nodes[b]) throw std::invalid_argument(describe(nodes) + ": repeated node id");
  }

  HexElement e;
  e.nodes = nodes;
  Mat38 X = gather(nodes, rest_positions);
  if (!X.allFinite()) throw std::invalid_argument(describe(nodes) + ": non-finite rest position");

  double diameter = 0.0;
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < a; ++b) diameter = std::max(diameter, (X.col(a) - X.col(b)).norm());
  const double tol = kDegenerateTol * diameter * diameter * diameter;

  auto count = [&](const std::array<double, 8>& det, int sign) {
    int n = 0;
    for (double d : det) n += (sign > 0 ? d > tol : d < -tol) ? 1 : 0;
    return n;
  };

  std::array<double, 8> det = compute_geometry(X, e);
  if (diameter > 0.0 && count(det, -1) == 8) {
    // Mirrored ordering (e.g. the faces listed clockwise): exchanging the
    // zeta = -1 and zeta = +1 faces flips the orientation of the map.
    for (int a = 0; a < 4; ++a) std::swap(e.nodes[a], e.nodes[a + 4]);
    X = gather(e.nodes, rest_positions);
    det = compute_geometry(X, e);
  }
  if (!(diameter > 0.0) || count(det, +1) != 8) {
    std::ostringstream s;
    s << describe(nodes) << " is degenerate or self-intersecting: Jacobian determinants at the Gauss points";
    for (double d : det) s << ' ' << d;
    s << " (need all of one sign with magnitude above " << tol << ")";
    throw std::invalid_argument(s.str());
  }
  e.rest_volume = 0.0;
  for (double w : e.weight) e.rest_volume += w;
  return e;
}

double hex_energy(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, const GaussFrames* known,
                  GaussFrames* found) {
  if (mode == FemMode::off) return 0.0;
  double energy = 0.0;
  if (mode != FemMode::corotational) {
    const Mat38 X = gather(e.nodes, x);
    for (std::size_t g = 0; g < 8; ++g) energy += e.weight[g] * energy_density(mode, lame, X * e.grad_n[g]);
    return energy;
  }
  GaussFrames computed;
  if (!known) {
    const Mat38 X = gather(e.nodes, x);
    for (std::size_t g = 0; g < 8; ++g) computed.F[g] = X * e.grad_n[g];
    corotate_rotations(computed.F, computed.R);
  }
  const GaussFrames& frames = known ? *known : computed;
  if (found) *found = frames;
  for (std::size_t g = 0; g < 8; ++g)
    energy += e.weight[g] * corotated_energy_density(lame, frames.F[g], frames.R[g]);
  return energy;
}

void hex_add_force(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, VecX& f) {
  if (mode == FemMode::off) return;
  const Mat38 X = gather(e.nodes, x);
  Mat38 fe = Mat38::Zero();
  for (int g = 0; g < 8; ++g) {
    const Mat3 P = first_piola(mode, lame, X * e.grad_n[g]);
    fe.noalias() -= (e.weight[g] * P) * e.grad_n[g].transpose();
  }
  for (int a = 0; a < 8; ++a) f.segment<3>(3 * e.nodes[a]) += fe.col(a);
}

// With g_a = dN_a/dX, h_a = R g_a and w the Gauss weight, moving node b by d
// gives dF = d g_b^T and the 3x3 block (a, b) of one Gauss point is
//   linear:         w [mu (g_a.g_b) I + mu g_b g_a^T + lambda g_a g_b^T]
//   fixed rotation: the same with h for g (R = I in the linear law). It is the
//                   Hessian of mu |sym(R^T F) - I|^2 + lambda/2 tr(R^T F - I)^2
//                   with R frozen, an energy whose value and gradient equal
//                   the corotated law's at F = R S; its Hessian is the linear
//                   one rotated (the classic R K0 R^T), so it is symmetric PSD
//                   and exact at rest and under rigid rotation. Freezing R in
//                   mu |F - R|^2 instead (dP = 2 mu dF + ...) would resist
//                   rigid rotation and differ from the true Hessian at rest.
//   exact:          w [2 mu (g_a.g_b) I + lambda h_a h_b^T - c [h_a]x M [h_b]x]
//                   from dP = 2 mu dF + lambda tr(R^T dF) R + c dR with
//                   c = lambda tr(S - I) - 2 mu, dR = R [w]x and
//                   R^T dF - dF^T R = [w]x S + S [w]x = [(tr(S) I - S) w]x.
// Summed over Gauss points, every outer-product term is a slice of
// K1 = sum_g w_g vec(H_g^T) vec(H_g^T)^T (block (a, b) of K1 is
// sum w h_a h_b^T, its trace sum w g_a.g_b), and with M = B diag(m) B^T,
// -[h_a]x M [h_b]x = sum_j m_j (h_a x b_j)(h_b x b_j)^T is another Gram
// matrix. Gram products (K1 by its 36 distinct blocks) replace 512 block
// updates.
namespace {

// The stiffness of the element at nodal positions X. rotations, when given,
// are the corotations of X's Gauss points already computed for the force
// (corotate(F, full), as below).
void add_stiffness(const HexElement& e, FemMode mode, const Lame& lame, const Mat38& X, bool full,
                   const std::array<Corotation, 8>* rotations, JacobianBlocks& stiffness) {
  const double mu = lame.mu, lambda = lame.lambda;

  Eigen::Matrix<double, 24, 8> Z;
  Eigen::Matrix<double, 24, 8> Zw;
  Eigen::Matrix<double, 24, 24> Y;
  Eigen::Matrix<double, 24, 24> Yw;
  for (int g = 0; g < 8; ++g) {
    const Mat83& G = e.grad_n[g];
    Mat38 Ht = G.transpose();  // columns h_a
    if (mode == FemMode::corotational) {
      const Corotation c = rotations ? (*rotations)[static_cast<std::size_t>(g)] : corotate(X * G, full);
      Ht = c.R * Ht;
      if (full) {
        const Mat3 F = X * G;
        const double coef = lambda * ((c.R.transpose() * F).trace() - 3.0) - 2.0 * mu;
        for (int j = 0; j < 3; ++j) {
          const Mat38 cross = -skew(c.B.col(j)) * Ht;  // columns h_a x b_j
          Y.col(3 * g + j) = Eigen::Map<const Eigen::Matrix<double, 24, 1>>(cross.data());
          Yw.col(3 * g + j) = (e.weight[g] * coef * c.m(j)) * Y.col(3 * g + j);
        }
      }
    }
    Z.col(g) = Eigen::Map<const Eigen::Matrix<double, 24, 1>>(Ht.data());
    Zw.col(g) = e.weight[g] * Z.col(g);
  }
  // K1 by its 3x3 blocks, each a fixed-size 3x8x3 product: K1 is
  // symmetric, so block (b, a) is block (a, b) transposed, and 36 products
  // do what a general 24 x 24 product (and its packing) did with 64.
  std::array<Mat3, 64> k1;  // block (a, b) at 8 b + a
  for (int b = 0; b < 8; ++b)
    for (int a = b; a < 8; ++a) {
      k1[static_cast<std::size_t>(8 * b + a)].noalias() =
          Zw.middleRows<3>(3 * a) * Z.middleRows<3>(3 * b).transpose();
      if (a != b) k1[static_cast<std::size_t>(8 * a + b)] = k1[static_cast<std::size_t>(8 * b + a)].transpose();
    }
  Mat24 K3;
  if (full) K3.noalias() = Yw * Y.transpose();

  // Every block, kept or not (one needs() call costs about what a block
  // does), handed over in one call.
  std::array<Mat3, 64> blocks;
  for (int b = 0; b < 8; ++b)
    for (int a = 0; a < 8; ++a) {
      const Mat3& k1_ab = k1[static_cast<std::size_t>(8 * b + a)];
      Mat3& blk = blocks[static_cast<std::size_t>(8 * b + a)];
      if (full) {
        blk = lambda * k1_ab + K3.block<3, 3>(3 * a, 3 * b);
        blk.diagonal().array() += 2.0 * mu * k1_ab.trace();
      } else {
        blk = lambda * k1_ab + mu * k1[static_cast<std::size_t>(8 * a + b)];
        blk.diagonal().array() += mu * k1_ab.trace();
      }
    }
  stiffness.add_element(e.nodes, blocks);
}

}  // namespace

void hex_add_stiffness(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, bool exact,
                       Triplets& stiffness) {
  if (mode == FemMode::off) return;
  TripletBlocks blocks(stiffness);
  add_stiffness(e, mode, lame, gather(e.nodes, x), exact && mode == FemMode::corotational, nullptr, blocks);
}

void hex_add_force_and_stiffness(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, bool exact,
                                 VecX& f, Triplets& stiffness, const GaussFrames* known) {
  TripletBlocks blocks(stiffness);
  hex_add_force_and_stiffness(e, mode, lame, x, exact, f, blocks, known);
}

void hex_add_force_and_stiffness(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, bool exact,
                                 VecX& f, JacobianBlocks& stiffness, const GaussFrames* known) {
  if (mode == FemMode::off) return;
  if (mode != FemMode::corotational) {
    hex_add_force(e, mode, lame, x, f);
    add_stiffness(e, mode, lame, gather(e.nodes, x), false, nullptr, stiffness);
    return;
  }
  // hex_add_force and hex_add_stiffness, with one polar decomposition per
  // Gauss point instead of two (the same R, so the same numbers).
  const bool full = exact;
  const Mat38 X = gather(e.nodes, x);
  std::array<Corotation, 8> rotations;
  Mat38 fe = Mat38::Zero();
  const bool reuse = known && !full;
  for (int g = 0; g < 8; ++g) {
    const std::size_t gi = static_cast<std::size_t>(g);
    const Mat3 F = reuse ? known->F[gi] : Mat3(X * e.grad_n[g]);
    if (reuse)
      rotations[gi].R = known->R[gi];
    else
      rotations[gi] = corotate(F, full);
    const Mat3 P = corotated_piola(lame, F, rotations[gi].R);
    fe.noalias() -= (e.weight[g] * P) * e.grad_n[g].transpose();
  }
  for (int a = 0; a < 8; ++a) f.segment<3>(3 * e.nodes[a]) += fe.col(a);
  add_stiffness(e, mode, lame, X, full, &rotations, stiffness);
}

}  // namespace lockworm::physics
