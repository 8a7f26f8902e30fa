// Checks of the hexahedral finite elements against references that do not
// share code with them: finite differences of the energy and force, the
// closed-form uniaxial-stress solution, rigid motions, and element geometry.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "physics/fem.hpp"

namespace lockworm::physics {
namespace {

using Dense = Eigen::MatrixXd;

constexpr double kLx = 40e-6, kLy = 80e-6, kLz = 80e-6;

// Corner (xi, eta, zeta) signs in the documented node order.
constexpr int kSign[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                             {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

VecX box_positions(double lx, double ly, double lz) {
  VecX x(24);
  for (int a = 0; a < 8; ++a)
    x.segment<3>(3 * a) = Vec3(kSign[a][0] > 0 ? lx : 0.0, kSign[a][1] > 0 ? ly : 0.0, kSign[a][2] > 0 ? lz : 0.0);
  return x;
}

constexpr std::array<int, 8> kIdentityOrder = {0, 1, 2, 3, 4, 5, 6, 7};

Mat3 random_rotation(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
  return Eigen::AngleAxisd(3.0 * u(rng), axis).toRotationMatrix();
}

// A box with every corner nudged so the element is a general trilinear hex,
// not a parallelepiped (whose shape gradients would be constant).
VecX irregular_rest(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX x = box_positions(kLx, kLy, kLz);
  for (int i = 0; i < 24; ++i) x(i) += 0.1 * kLx * u(rng);
  return x;
}

// Moderate random deformation, a random rotation, a translation and some
// per-node noise on top.
VecX random_deformation(const VecX& rest, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mat3 stretch = Mat3::Identity();
  for (int i = 0; i < 9; ++i) stretch(i) += 0.2 * u(rng);
  const Mat3 A = random_rotation(rng) * stretch;
  const Vec3 t(3 * kLx, -2 * kLx, kLx);
  VecX x(rest.size());
  for (int a = 0; a < rest.size() / 3; ++a) {
    const Vec3 noise(u(rng), u(rng), u(rng));
    x.segment<3>(3 * a) = A * rest.segment<3>(3 * a) + t + 0.05 * kLx * noise;
  }
  return x;
}

VecX force(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x) {
  VecX f = VecX::Zero(x.size());
  hex_add_force(e, mode, lame, x, f);
  return f;
}

Dense stiffness(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, bool exact) {
  Triplets t;
  hex_add_stiffness(e, mode, lame, x, exact, t);
  SparseMatrix k(x.size(), x.size());
  k.setFromTriplets(t.begin(), t.end());
  return Dense(k);
}

Lame soft() { return Lame::from_young_poisson(5e3, 0.45); }

// ---------------------------------------------------------------- Lame

TEST(FemLame, FromYoungPoissonMatchesClosedForm) {
  const Lame l = Lame::from_young_poisson(1e3, 0.25);
  EXPECT_NEAR(l.mu, 400.0, 1e-12);
  EXPECT_NEAR(l.lambda, 400.0, 1e-12);  // E nu / ((1 + nu)(1 - 2 nu)) = 250 / 0.625
  const Lame a = Lame::from_young_poisson(5e3, -0.5);
  EXPECT_NEAR(a.mu, 5e3, 1e-9);
  EXPECT_NEAR(a.lambda, 5e3 * -0.5 / (0.5 * 2.0), 1e-9);
}

TEST(FemLame, RejectsBadModulusAndPoissonRatio) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Lame::from_young_poisson(0.0, 0.3), std::invalid_argument);
  EXPECT_THROW(Lame::from_young_poisson(-1.0, 0.3), std::invalid_argument);
  EXPECT_THROW(Lame::from_young_poisson(kNaN, 0.3), std::invalid_argument);
  EXPECT_THROW(Lame::from_young_poisson(kInf, 0.3), std::invalid_argument);
  EXPECT_THROW(Lame::from_young_poisson(1e3, 0.5), std::invalid_argument);
  EXPECT_THROW(Lame::from_young_poisson(1e3, 0.6), std::invalid_argument);
  EXPECT_THROW(Lame::from_young_poisson(1e3, -1.0), std::invalid_argument);
  EXPECT_THROW(Lame::from_young_poisson(1e3, kNaN), std::invalid_argument);
  EXPECT_NO_THROW(Lame::from_young_poisson(1e3, 0.499));
}

// ---------------------------------------------------------------- geometry

TEST(FemElement, RestVolumeAndShapeGradientsOfParallelepiped) {
  // A sheared box: trilinear map is affine, so det J and dN/dX are exact.
  Mat3 A;
  A << kLx, 0.3 * kLy, 0.1 * kLz, 0.0, kLy, -0.2 * kLz, 0.05 * kLx, 0.0, kLz;
  const VecX unit = box_positions(1, 1, 1);
  VecX rest(24);
  for (int a = 0; a < 8; ++a) rest.segment<3>(3 * a) = A * unit.segment<3>(3 * a);
  const HexElement e = make_hex_element(kIdentityOrder, rest);
  EXPECT_NEAR(e.rest_volume, A.determinant(), 1e-12 * A.determinant());
  for (int g = 0; g < 8; ++g) {
    EXPECT_NEAR(e.weight[g], A.determinant() / 8.0, 1e-12 * A.determinant());
    // Partition of unity: gradients sum to zero; they reproduce X exactly.
    EXPECT_LT(e.grad_n[g].colwise().sum().norm(), 1e-9 / kLx);
    Mat3 dxdx = Mat3::Zero();
    for (int a = 0; a < 8; ++a) dxdx += rest.segment<3>(3 * a) * e.grad_n[g].row(a);
    EXPECT_LT((dxdx - Mat3::Identity()).norm(), 1e-12);
  }
}

TEST(FemElement, RestVolumeOfIrregularHexMatchesTetrahedralDecomposition) {
  std::mt19937 rng(7);
  const VecX rest = irregular_rest(rng);
  const HexElement e = make_hex_element(kIdentityOrder, rest);
  // Independent volume: six tetrahedra around the 0-6 diagonal. Exact only for
  // planar faces, so the nudged element allows a small discrepancy.
  auto p = [&](int a) { return Vec3(rest.segment<3>(3 * a)); };
  const int fan[6][2] = {{1, 2}, {2, 3}, {3, 7}, {7, 4}, {4, 5}, {5, 1}};
  double tet = 0.0;
  for (const auto& f : fan) tet += (p(f[0]) - p(0)).cross(p(f[1]) - p(0)).dot(p(6) - p(0)) / 6.0;
  EXPECT_NEAR(e.rest_volume, tet, 0.03 * tet);
  EXPECT_NEAR(e.rest_volume, kLx * kLy * kLz, 0.3 * kLx * kLy * kLz);
}

TEST(FemElement, MirroredNodeOrderIsRepairedWithSameEnergy) {
  std::mt19937 rng(11);
  const VecX rest = irregular_rest(rng);
  const VecX x = random_deformation(rest, rng);
  const Lame lame = soft();
  const HexElement good = make_hex_element(kIdentityOrder, rest);

  // Faces listed in the wrong order: the repair restores the original.
  const HexElement swapped = make_hex_element({4, 5, 6, 7, 0, 1, 2, 3}, rest);
  EXPECT_EQ(swapped.nodes, kIdentityOrder);
  // xi and eta exchanged: another mirror, repaired to a different but valid
  // ordering of the same element.
  const HexElement transposed = make_hex_element({0, 3, 2, 1, 4, 7, 6, 5}, rest);
  for (const HexElement* e : {&swapped, &transposed}) {
    EXPECT_NEAR(e->rest_volume, good.rest_volume, 1e-12 * good.rest_volume);
    for (double w : e->weight) EXPECT_GT(w, 0.0);
    for (FemMode mode : {FemMode::linear, FemMode::corotational}) {
      const double ref = hex_energy(good, mode, lame, x);
      EXPECT_GT(ref, 0.0);
      EXPECT_NEAR(hex_energy(*e, mode, lame, x), ref, 1e-10 * ref);
    }
  }
}

TEST(FemElement, DegenerateOrInvalidElementThrows) {
  VecX flat = box_positions(kLx, kLy, kLz);
  for (int a = 0; a < 8; ++a) flat(3 * a + 2) = 0.0;
  EXPECT_THROW(make_hex_element(kIdentityOrder, flat), std::invalid_argument);

  // Node 6 pulled through the bottom face: some Gauss points see a positive
  // Jacobian, the one next to node 6 a negative one.
  VecX folded = box_positions(kLx, kLy, kLz);
  folded.segment<3>(18) = Vec3(kLx, kLy, -3.0 * kLz);
  EXPECT_THROW(make_hex_element(kIdentityOrder, folded), std::invalid_argument);

  const VecX point = VecX::Constant(24, 1e-6);
  EXPECT_THROW(make_hex_element(kIdentityOrder, point), std::invalid_argument);

  const VecX box = box_positions(kLx, kLy, kLz);
  EXPECT_THROW(make_hex_element({0, 1, 2, 3, 4, 5, 6, 6}, box), std::invalid_argument);
  EXPECT_THROW(make_hex_element({0, 1, 2, 3, 4, 5, 6, 8}, box), std::invalid_argument);
  EXPECT_THROW(make_hex_element({-1, 1, 2, 3, 4, 5, 6, 7}, box), std::invalid_argument);
  EXPECT_NO_THROW(make_hex_element(kIdentityOrder, box));
}

// ---------------------------------------------------------------- derivatives

// The element references a shuffled subset of a larger node set, so the test
// also catches indexing mistakes in the scatter.
struct Scene {
  VecX rest;
  VecX x;
  HexElement e;
};

// inverted = true mirrors the deformed shape, so det F < 0 at every Gauss
// point and the corotational law has to work with a signed polar
// decomposition.
Scene scattered_scene(std::uint32_t seed, bool inverted = false) {
  std::mt19937 rng(seed);
  const VecX local_rest = irregular_rest(rng);
  VecX local_x = random_deformation(local_rest, rng);
  if (inverted)
    for (int a = 0; a < 8; ++a) local_x(3 * a + 2) = -local_x(3 * a + 2);
  const std::array<int, 8> ids = {9, 2, 5, 0, 7, 3, 10, 4};
  Scene s;
  s.rest = VecX::Zero(33);
  s.x = VecX::Zero(33);
  for (int i = 0; i < 11; ++i) s.x.segment<3>(3 * i) = Vec3(i, -i, 2 * i) * kLx;  // unused nodes
  for (int a = 0; a < 8; ++a) {
    s.rest.segment<3>(3 * ids[a]) = local_rest.segment<3>(3 * a);
    s.x.segment<3>(3 * ids[a]) = local_x.segment<3>(3 * a);
  }
  s.e = make_hex_element(ids, s.rest);
  return s;
}

double relative_error(const Dense& a, const Dense& ref) { return (a - ref).norm() / ref.norm(); }

TEST(FemDerivatives, ForceMatchesFiniteDifferenceOfEnergy) {
  const Lame lame = soft();
  const double h = 1e-6 * kLx;
  for (bool inverted : {false, true})
    for (FemMode mode : {FemMode::linear, FemMode::corotational}) {
      SCOPED_TRACE(::testing::Message() << (mode == FemMode::linear ? "linear" : "corotational")
                                        << (inverted ? " inverted" : ""));
      const Scene s = scattered_scene(1234, inverted);
      const VecX f = force(s.e, mode, lame, s.x);
      VecX fd(s.x.size());
      for (int i = 0; i < s.x.size(); ++i) {
        VecX xp = s.x, xm = s.x;
        xp(i) += h;
        xm(i) -= h;
        fd(i) = -(hex_energy(s.e, mode, lame, xp) - hex_energy(s.e, mode, lame, xm)) / (2 * h);
      }
      ASSERT_GT(f.norm(), 0.0);
      EXPECT_LT(relative_error(f, fd), 1e-6);
      // Nodes outside the element receive nothing.
      for (int n : {1, 6, 8}) EXPECT_EQ(f.segment<3>(3 * n).norm(), 0.0);
    }
}

Dense finite_difference_stiffness(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x) {
  const double h = 1e-6 * kLx;
  Dense k(x.size(), x.size());
  for (int i = 0; i < x.size(); ++i) {
    VecX xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    k.col(i) = -(force(e, mode, lame, xp) - force(e, mode, lame, xm)) / (2 * h);
  }
  return k;
}

TEST(FemDerivatives, LinearStiffnessMatchesFiniteDifferenceOfForce) {
  const Scene s = scattered_scene(99);
  const Lame lame = soft();
  const Dense fd = finite_difference_stiffness(s.e, FemMode::linear, lame, s.x);
  EXPECT_LT(relative_error(stiffness(s.e, FemMode::linear, lame, s.x, true), fd), 1e-5);
  EXPECT_LT(relative_error(stiffness(s.e, FemMode::linear, lame, s.x, false), fd), 1e-5);
}

TEST(FemDerivatives, CorotationalExactStiffnessMatchesFiniteDifferenceOfForce) {
  const Lame lame = Lame::from_young_poisson(1e6, 0.45);
  for (bool inverted : {false, true})
    for (std::uint32_t seed : {99u, 100u}) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << (inverted ? " inverted" : ""));
      const Scene s = scattered_scene(seed, inverted);
      const Dense fd = finite_difference_stiffness(s.e, FemMode::corotational, lame, s.x);
      const Dense exact = stiffness(s.e, FemMode::corotational, lame, s.x, true);
      EXPECT_LT(relative_error(exact, fd), 1e-5);
      // The fixed-rotation approximation is a genuinely different matrix here.
      EXPECT_GT(relative_error(stiffness(s.e, FemMode::corotational, lame, s.x, false), fd), 1e-3);
    }
}

TEST(FemDerivatives, FixedRotationStiffnessEqualsExactAtRestAndUnderRigidRotation) {
  std::mt19937 rng(5);
  const VecX rest = irregular_rest(rng);
  const HexElement e = make_hex_element(kIdentityOrder, rest);
  const Lame lame = soft();
  const Mat3 R = random_rotation(rng);
  VecX rotated(24);
  for (int a = 0; a < 8; ++a) rotated.segment<3>(3 * a) = R * rest.segment<3>(3 * a) + Vec3(1e-5, 2e-5, -3e-5);
  for (const VecX* x : std::array<const VecX*, 2>{&rest, &rotated}) {
    const Dense exact = stiffness(e, FemMode::corotational, lame, *x, true);
    const Dense fixed = stiffness(e, FemMode::corotational, lame, *x, false);
    EXPECT_LT(relative_error(fixed, exact), 1e-10);
  }
  // At rest both reduce to the linear stiffness.
  EXPECT_LT(relative_error(stiffness(e, FemMode::corotational, lame, rest, false),
                           stiffness(e, FemMode::linear, lame, rest, false)),
            1e-10);
}

TEST(FemDerivatives, FixedRotationStiffnessIsSymmetricPsdWhenDeformed) {
  for (std::uint32_t seed : {3u, 4u}) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    const VecX rest = irregular_rest(rng);
    const HexElement e = make_hex_element(kIdentityOrder, rest);
    VecX x = random_deformation(rest, rng);
    // Squash it hard along one axis so the exact Hessian loses definiteness.
    for (int a = 0; a < 8; ++a) x(3 * a) *= 0.3;
    for (double nu : {0.45, -0.3}) {
      const Lame lame = Lame::from_young_poisson(5e3, nu);
      const Dense k = stiffness(e, FemMode::corotational, lame, x, false);
      EXPECT_LT((k - k.transpose()).norm(), 1e-12 * k.norm());
      const Eigen::SelfAdjointEigenSolver<Dense> eig(k);
      EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9 * eig.eigenvalues().maxCoeff());
      // The exact Hessian is symmetric as well.
      const Dense ke = stiffness(e, FemMode::corotational, lame, x, true);
      EXPECT_LT((ke - ke.transpose()).norm(), 1e-12 * ke.norm());
      // ...but indefinite here, so the PSD check above is not vacuous.
      const Eigen::SelfAdjointEigenSolver<Dense> eig_exact(ke);
      EXPECT_LT(eig_exact.eigenvalues().minCoeff(), -1e-3 * eig_exact.eigenvalues().maxCoeff());
    }
  }
}

TEST(FemDerivatives, StiffnessStaysFiniteForInvertedAndFlattenedElements) {
  const VecX rest = box_positions(kLx, kLy, kLz);
  const HexElement e = make_hex_element(kIdentityOrder, rest);
  const Lame lame = soft();
  std::vector<VecX> shapes;
  VecX mirrored = rest;  // F = diag(1, 1, -1): two singular values cancel
  for (int a = 0; a < 8; ++a) mirrored(3 * a + 2) = -mirrored(3 * a + 2);
  shapes.push_back(mirrored);
  VecX flat = rest;
  for (int a = 0; a < 8; ++a) flat(3 * a + 2) = 0.0;
  shapes.push_back(flat);
  shapes.push_back(VecX::Constant(24, 3e-5));  // all nodes on one point
  VecX needle = rest;
  for (int a = 0; a < 8; ++a) needle.segment<2>(3 * a).setConstant(1e-5);
  shapes.push_back(needle);
  for (const VecX& x : shapes)
    for (FemMode mode : {FemMode::linear, FemMode::corotational}) {
      EXPECT_TRUE(std::isfinite(hex_energy(e, mode, lame, x)));
      EXPECT_TRUE(force(e, mode, lame, x).allFinite());
      EXPECT_TRUE(stiffness(e, mode, lame, x, true).allFinite());
      EXPECT_TRUE(stiffness(e, mode, lame, x, false).allFinite());
    }
  // The mirror image is a reflection, not a rotation: with the sign carried by
  // one singular value, sigma = (1, 1, -1) and psi = 4 mu + 2 lambda, whereas
  // an unsigned polar decomposition would call it unstrained.
  EXPECT_NEAR(hex_energy(e, FemMode::corotational, lame, mirrored), e.rest_volume * (4.0 * lame.mu + 2.0 * lame.lambda),
              1e-9 * e.rest_volume * lame.mu);
}

// Independent reference for the quadrature: on a box the linear-law energy
// density is a polynomial of degree <= 2 in each reference coordinate, so a
// 3-point Gauss-Legendre rule (written here from scratch) integrates it
// exactly, and the element's 2-point rule must agree.
TEST(FemQuadrature, LinearEnergyMatchesThreePointRuleOnBox) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const VecX rest = box_positions(kLx, kLy, kLz);
  const HexElement e = make_hex_element(kIdentityOrder, rest);
  const Lame lame = soft();
  VecX disp(24);
  for (int i = 0; i < 24; ++i) disp(i) = 0.01 * kLx * u(rng);
  const double half[3] = {kLx / 2, kLy / 2, kLz / 2};
  const double pts[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  const double wts[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  double ref = 0.0;
  for (int p = 0; p < 3; ++p)
    for (int q = 0; q < 3; ++q)
      for (int r = 0; r < 3; ++r) {
        const double xi[3] = {pts[p], pts[q], pts[r]};
        Mat3 grad_u = Mat3::Zero();
        for (int a = 0; a < 8; ++a) {
          Vec3 dn;  // dN_a/dX for the box
          for (int d = 0; d < 3; ++d) {
            double v = kSign[a][d] / (8.0 * half[d]);
            for (int o = 0; o < 3; ++o)
              if (o != d) v *= 1.0 + kSign[a][o] * xi[o];
            dn(d) = v;
          }
          grad_u += disp.segment<3>(3 * a) * dn.transpose();
        }
        const Mat3 eps = 0.5 * (grad_u + grad_u.transpose());
        const double psi = lame.mu * eps.squaredNorm() + 0.5 * lame.lambda * eps.trace() * eps.trace();
        ref += wts[p] * wts[q] * wts[r] * psi * half[0] * half[1] * half[2];
      }
  EXPECT_NEAR(hex_energy(e, FemMode::linear, lame, rest + disp), ref, 1e-10 * ref);
}

// Full 2x2x2 integration leaves no hourglass modes: the only zero-energy
// motions of a free element are the six rigid ones.
TEST(FemQuadrature, RestStiffnessHasExactlySixZeroModes) {
  std::mt19937 rng(41);
  const VecX rest = irregular_rest(rng);
  const HexElement e = make_hex_element(kIdentityOrder, rest);
  const Lame lame = soft();
  const Eigen::SelfAdjointEigenSolver<Dense> eig(stiffness(e, FemMode::linear, lame, rest, false));
  const double top = eig.eigenvalues().maxCoeff();
  int zeros = 0;
  for (int i = 0; i < 24; ++i) zeros += std::abs(eig.eigenvalues()(i)) < 1e-9 * top ? 1 : 0;
  EXPECT_EQ(zeros, 6);
  EXPECT_GT(eig.eigenvalues()(6), 1e-3 * top);
}

TEST(FemDerivatives, OffModeContributesNothing) {
  const Scene s = scattered_scene(8);
  const Lame lame = soft();
  EXPECT_EQ(hex_energy(s.e, FemMode::off, lame, s.x), 0.0);
  EXPECT_EQ(force(s.e, FemMode::off, lame, s.x).norm(), 0.0);
  Triplets t;
  hex_add_stiffness(s.e, FemMode::off, lame, s.x, true, t);
  hex_add_stiffness(s.e, FemMode::off, lame, s.x, false, t);
  EXPECT_TRUE(t.empty());
}

// The integrators assemble force and stiffness in one call that shares the
// polar decompositions; it must give exactly what the two separate calls give
// (the same numbers to the bit, the same triplets in the same order).
TEST(FemDerivatives, CombinedForceAndStiffnessEqualSeparateCalls) {
  const Lame lame = soft();
  for (bool inverted : {false, true})
    for (FemMode mode : {FemMode::off, FemMode::linear, FemMode::corotational})
      for (bool exact : {false, true}) {
        SCOPED_TRACE(::testing::Message() << "mode " << static_cast<int>(mode) << (exact ? " exact" : "")
                                          << (inverted ? " inverted" : ""));
        const Scene s = scattered_scene(77, inverted);
        VecX f1 = VecX::Constant(s.x.size(), 0.25), f2 = f1;  // start non-zero: the calls add
        Triplets t1, t2;
        hex_add_force(s.e, mode, lame, s.x, f1);
        hex_add_stiffness(s.e, mode, lame, s.x, exact, t1);
        hex_add_force_and_stiffness(s.e, mode, lame, s.x, exact, f2, t2);
        // The integrators also hand the frames the energy found at x to
        // the force and stiffness at the same x: the energy and every number
        // after it must not change.
        GaussFrames found;
        found.F.fill(Mat3::Constant(std::numeric_limits<double>::quiet_NaN()));
        found.R.fill(Mat3::Constant(std::numeric_limits<double>::quiet_NaN()));
        const double energy = hex_energy(s.e, mode, lame, s.x);
        const double energy_found = hex_energy(s.e, mode, lame, s.x, nullptr, &found);
        const double energy_known = hex_energy(s.e, mode, lame, s.x, &found);
        EXPECT_EQ(std::memcmp(&energy, &energy_found, sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&energy, &energy_known, sizeof(double)), 0);
        VecX f3 = VecX::Constant(s.x.size(), 0.25);
        Triplets t3;
        hex_add_force_and_stiffness(s.e, mode, lame, s.x, exact, f3, t3, &found);
        for (const VecX* f : {&f2, &f3})
          EXPECT_EQ(std::memcmp(f1.data(), f->data(), sizeof(double) * static_cast<std::size_t>(f1.size())), 0);
        for (const Triplets* t : {&t2, &t3}) {
          ASSERT_EQ(t1.size(), t->size());
          for (std::size_t k = 0; k < t1.size(); ++k) {
            ASSERT_EQ(t1[k].row(), (*t)[k].row()) << k;
            ASSERT_EQ(t1[k].col(), (*t)[k].col()) << k;
            ASSERT_EQ(std::memcmp(&t1[k].value(), &(*t)[k].value(), sizeof(double)), 0) << k;
          }
        }
      }
}

// The rotation the corotational law uses is the polar factor of F. Under
// an affine map x = A X every Gauss point has F = A, so each found R must
// be the SVD's U V^T (with the sign fix for det A < 0): checked near a
// rotation, where Newton-Schulz runs (|A^T A - I| up to just under 1/2),
// just past that, where the scaled Newton iteration runs, far from it, and
// inverted, where the SVD itself does.
TEST(FemPolar, RotationIsThePolarFactorOfTheDeformationGradient) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const VecX rest = box_positions(kLx, kLy, kLz);
  const HexElement e = make_hex_element(kIdentityOrder, rest);
  int tried = 0;
  for (const double target : {1e-6, 0.05, 0.3, 0.49, 0.51, 0.9, 3.0, -0.3}) {
    for (int k = 0; k < 20; ++k) {
      // A symmetric stretch whose |S^2 - I| is |target|, then a rotation.
      Mat3 d;
      for (int i = 0; i < 9; ++i) d(i) = u(rng);
      d = 0.5 * (d + d.transpose()).eval();
      Eigen::SelfAdjointEigenSolver<Mat3> eig(d);
      Vec3 sigma_sq = Vec3::Ones() + eig.eigenvalues() * (std::abs(target) / eig.eigenvalues().norm());
      sigma_sq = sigma_sq.cwiseMax(1e-3);
      Vec3 sigma = sigma_sq.cwiseSqrt();
      if (target < 0.0) sigma(0) = -sigma(0);  // inverted
      const Mat3 S = eig.eigenvectors() * sigma.asDiagonal() * eig.eigenvectors().transpose();
      const Mat3 A = random_rotation(rng) * S;
      VecX x(24);
      for (int a = 0; a < 8; ++a) x.segment<3>(3 * a) = A * rest.segment<3>(3 * a);

      const Eigen::JacobiSVD<Mat3> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Mat3 U = svd.matrixU();
      if ((U * svd.matrixV().transpose()).determinant() < 0.0) U.col(2) = -U.col(2);
      const Mat3 expected = U * svd.matrixV().transpose();

      GaussFrames found;
      hex_energy(e, FemMode::corotational, soft(), x, nullptr, &found);
      for (int g = 0; g < 8; ++g) {
        const Mat3& R = found.R[static_cast<std::size_t>(g)];
        EXPECT_LT((found.F[static_cast<std::size_t>(g)] - A).norm(), 1e-12) << "target " << target;
        EXPECT_LT((R - expected).norm(), 1e-12) << "target " << target << ", Gauss point " << g;
        EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-14) << "target " << target;
        EXPECT_NEAR(R.determinant(), 1.0, 1e-14) << "target " << target;
      }
      ++tried;
    }
  }
  EXPECT_EQ(tried, 160);
}

TEST(FemDerivatives, CorotationalMatchesLinearAtSmallStrain) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const VecX rest = irregular_rest(rng);
  const HexElement e = make_hex_element(kIdentityOrder, rest);
  const Lame lame = soft();
  VecX x = rest;
  for (int i = 0; i < 24; ++i) x(i) += 1e-5 * kLx * u(rng);
  const double lin = hex_energy(e, FemMode::linear, lame, x);
  EXPECT_NEAR(hex_energy(e, FemMode::corotational, lame, x), lin, 1e-3 * lin);
  const VecX fl = force(e, FemMode::linear, lame, x);
  EXPECT_LT((force(e, FemMode::corotational, lame, x) - fl).norm(), 1e-3 * fl.norm());
}

// ---------------------------------------------------------------- rigid motion

TEST(FemRigidMotion, CorotationalIsForceFreeWhileLinearIsNot) {
  std::mt19937 rng(17);
  const VecX rest = irregular_rest(rng);
  const HexElement e = make_hex_element(kIdentityOrder, rest);
  const Lame lame = soft();
  const Mat3 R = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 t(2e-4, -1e-4, 5e-5);
  VecX moved(24), stretched = rest;
  for (int a = 0; a < 8; ++a) {
    moved.segment<3>(3 * a) = R * rest.segment<3>(3 * a) + t;
    stretched(3 * a) *= 1.001;  // strain 1e-3 sets the force and energy scale
  }
  const double force_scale = force(e, FemMode::corotational, lame, stretched).norm();
  const double energy_scale = hex_energy(e, FemMode::corotational, lame, stretched);
  ASSERT_GT(force_scale, 0.0);

  EXPECT_LT(force(e, FemMode::corotational, lame, moved).norm(), 1e-9 * force_scale);
  EXPECT_LT(std::abs(hex_energy(e, FemMode::corotational, lame, moved)), 1e-12 * energy_scale);

  // The small-strain law reads a 90 degree turn as a huge strain.
  EXPECT_GT(force(e, FemMode::linear, lame, moved).norm(), 100.0 * force_scale);
  EXPECT_GT(hex_energy(e, FemMode::linear, lame, moved), 1e3 * energy_scale);
  // A pure translation is free in both laws.
  VecX shifted = rest;
  for (int a = 0; a < 8; ++a) shifted.segment<3>(3 * a) += t;
  EXPECT_LT(force(e, FemMode::linear, lame, shifted).norm(), 1e-9 * force_scale);
}

// ---------------------------------------------------------------- uniaxial

// A box [0, lx] x [0, ly] x [0, lz] meshed with nx x ny x nz elements.
struct Block {
  int nx, ny, nz;
  double lx, ly, lz;
  VecX rest;
  std::vector<HexElement> elements;

  Block(int nx_, int ny_, int nz_, double lx_, double ly_, double lz_)
      : nx(nx_), ny(ny_), nz(nz_), lx(lx_), ly(ly_), lz(lz_), rest(3 * (nx + 1) * (ny + 1) * (nz + 1)) {
    for (int k = 0; k <= nz; ++k)
      for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) rest.segment<3>(3 * id(i, j, k)) = Vec3(lx * i / nx, ly * j / ny, lz * k / nz);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          elements.push_back(
              make_hex_element({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                                id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)},
                               rest));
  }
  int id(int i, int j, int k) const { return i + (nx + 1) * (j + (ny + 1) * k); }
  int nodes() const { return static_cast<int>(rest.size() / 3); }

  // Consistent nodal loads for a uniform traction on the x = lx face: each
  // face patch gives a quarter of its load to each of its corners.
  VecX end_load(const Vec3& traction) const {
    VecX f = VecX::Zero(rest.size());
    const double patch = (ly / ny) * (lz / nz);
    for (int k = 0; k <= nz; ++k)
      for (int j = 0; j <= ny; ++j) {
        const int cj = (j == 0 || j == ny) ? 1 : 2, ck = (k == 0 || k == nz) ? 1 : 2;
        f.segment<3>(3 * id(nx, j, k)) = 0.25 * patch * cj * ck * traction;
      }
    return f;
  }
};

struct NewtonResult {
  VecX x;
  int iterations = 0;
  bool converged = false;
};

// Static equilibrium f_int(x) + f_ext = 0 on the free dofs, starting from x0.
NewtonResult solve_static(const Block& block, const std::vector<int>& free, const VecX& f_ext, const VecX& x0,
                          FemMode mode, const Lame& lame, bool exact, int max_iterations) {
  const int nf = static_cast<int>(free.size());
  NewtonResult out;
  out.x = x0;
  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    VecX r = f_ext;
    Triplets t;
    for (const HexElement& e : block.elements) {
      hex_add_force(e, mode, lame, out.x, r);
      hex_add_stiffness(e, mode, lame, out.x, exact, t);
    }
    Eigen::VectorXd rf(nf);
    for (int a = 0; a < nf; ++a) rf(a) = r(free[a]);
    if (rf.norm() < 1e-11 * f_ext.norm()) {
      out.converged = true;
      break;
    }
    SparseMatrix ks(block.rest.size(), block.rest.size());
    ks.setFromTriplets(t.begin(), t.end());
    const Dense kd(ks);
    Dense kf(nf, nf);
    for (int a = 0; a < nf; ++a)
      for (int b = 0; b < nf; ++b) kf(a, b) = kd(free[a], free[b]);
    const Eigen::VectorXd dx = kf.ldlt().solve(rf);
    for (int a = 0; a < nf; ++a) out.x(free[a]) += dx(a);
  }
  return out;
}

struct UniaxialResult {
  double axial_strain = 0.0;
  double lateral_y = 0.0;
  double lateral_z = 0.0;
  int iterations = 0;
  bool converged = false;
};

// n x n x n mesh of the 40 x 80 x 80 um block with rollers on x = 0, y = 0,
// z = 0 and a uniform traction sigma on x = Lx.
UniaxialResult solve_uniaxial(int n, FemMode mode, double young, double nu, double sigma) {
  const Block block(n, n, n, kLx, kLy, kLz);
  std::vector<int> free;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const int node = block.id(i, j, k);
        if (i != 0) free.push_back(3 * node);
        if (j != 0) free.push_back(3 * node + 1);
        if (k != 0) free.push_back(3 * node + 2);
      }
  const NewtonResult s = solve_static(block, free, block.end_load(Vec3(sigma, 0, 0)), block.rest, mode,
                                      Lame::from_young_poisson(young, nu), true, 50);
  UniaxialResult out;
  out.iterations = s.iterations;
  out.converged = s.converged;
  // Average over the loaded and the two free lateral faces.
  const double count = (n + 1) * (n + 1);
  for (int p = 0; p <= n; ++p)
    for (int q = 0; q <= n; ++q) {
      out.axial_strain += (s.x(3 * block.id(n, p, q)) - kLx) / kLx / count;
      out.lateral_y += (s.x(3 * block.id(p, n, q) + 1) - kLy) / kLy / count;
      out.lateral_z += (s.x(3 * block.id(p, q, n) + 2) - kLz) / kLz / count;
    }
  return out;
}

TEST(FemUniaxialStress, SingleElementAndMeshMatchHooke) {
  const double nu = 0.45;
  for (double young : {5e3, 1e6})
    for (int n : {1, 2})
      for (FemMode mode : {FemMode::linear, FemMode::corotational}) {
        SCOPED_TRACE(::testing::Message()
                     << "E=" << young << " n=" << n << (mode == FemMode::linear ? " linear" : " corotational"));
        const double sigma = 1e-3 * young;
        const UniaxialResult r = solve_uniaxial(n, mode, young, nu, sigma);
        ASSERT_TRUE(r.converged);
        EXPECT_LE(r.iterations, 6);
        const double axial = sigma / young, lateral = -nu * sigma / young;
        EXPECT_NEAR(r.axial_strain, axial, 0.02 * axial);
        EXPECT_NEAR(r.lateral_y, lateral, 0.02 * std::abs(lateral));
        EXPECT_NEAR(r.lateral_z, lateral, 0.02 * std::abs(lateral));
      }
}

// A cantilever of six elements, clamped at x = 0, with a dead load in +z on
// its free end.
struct Cantilever {
  Block beam{6, 1, 1, 480e-6, 40e-6, 40e-6};
  Lame lame = Lame::from_young_poisson(5e3, 0.45);
  std::vector<int> free;

  Cantilever() {
    for (int n = 0; n < beam.nodes(); ++n)
      if (beam.rest(3 * n) > 0.0)
        for (int d = 0; d < 3; ++d) free.push_back(3 * n + d);
  }

  // Load stepping keeps Newton inside its basin of convergence.
  NewtonResult solve(double traction, int steps, FemMode mode, bool exact, int max_iterations) const {
    const VecX load = beam.end_load(Vec3(0, 0, traction));
    NewtonResult s;
    s.x = beam.rest;
    int total = 0;
    for (int step = 1; step <= steps; ++step) {
      s = solve_static(beam, free, (static_cast<double>(step) / steps) * load, s.x, mode, lame, exact, max_iterations);
      total += s.iterations;
      if (!s.converged) break;
    }
    s.iterations = total;
    return s;
  }

  Vec3 tip_displacement(const VecX& x) const {
    Vec3 mean = Vec3::Zero();
    for (int k = 0; k <= 1; ++k)
      for (int j = 0; j <= 1; ++j) {
        const int n = beam.id(beam.nx, j, k);
        mean += 0.25 * (x.segment<3>(3 * n) - beam.rest.segment<3>(3 * n));
      }
    return mean;
  }
};

// Bent so far (tip deflection ~0.75 of the span) that the end turns by well
// over 45 degrees. Newton with the exact Hessian converges at each load step,
// which the force/Hessian pair only does if they agree at large rotation; the
// linear law, blind to rotation, gives a visibly different answer.
TEST(FemLargeRotation, CantileverNewtonConvergesAndDiffersFromLinearLaw) {
  const Cantilever c;
  const NewtonResult corot = c.solve(60.0, 3, FemMode::corotational, true, 12);
  const NewtonResult linear = c.solve(60.0, 1, FemMode::linear, true, 3);
  ASSERT_TRUE(corot.converged);
  ASSERT_TRUE(linear.converged);
  const Vec3 d = c.tip_displacement(corot.x), d_linear = c.tip_displacement(linear.x);
  EXPECT_GT(d.z(), 0.5 * c.beam.lx);   // large deflection...
  EXPECT_LT(d.x(), -0.2 * c.beam.lx);  // ...that draws the tip back towards the clamp
  // Small-strain theory keeps the span and ignores the load turning axial.
  EXPECT_NEAR(d_linear.x(), 0.0, 0.002 * c.beam.lx);
  EXPECT_GT(d_linear.z(), 2.0 * d.z());
}

// The fixed-rotation stiffness leaves out the stress (geometric) terms, so as
// a Newton matrix it converges only linearly, and only while those terms stay
// small next to bending stiffness: at equilibrium the eigenvalues of
// K_fixed^-1 K_exact spread as about 1 +- 0.015 per Pa of end load, and once
// the largest passes 2 (near 13 Pa) the plain iteration diverges. At a
// moderate load it must reach the same equilibrium.
TEST(FemLargeRotation, FixedRotationIterationReachesExactEquilibrium) {
  const Cantilever c;
  const NewtonResult exact = c.solve(5.0, 1, FemMode::corotational, true, 12);
  const NewtonResult fixed = c.solve(5.0, 1, FemMode::corotational, false, 200);
  ASSERT_TRUE(exact.converged);
  ASSERT_TRUE(fixed.converged);
  EXPECT_GT(c.tip_displacement(exact.x).z(), 0.1 * c.beam.lx);
  EXPECT_LT((fixed.x - exact.x).norm(), 1e-9 * c.beam.lx);
  EXPECT_LT(exact.iterations, fixed.iterations);
}

}  // namespace
}  // namespace lockworm::physics
