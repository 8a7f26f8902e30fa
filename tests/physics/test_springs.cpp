// Spring, muscle and dashpot elements against finite differences of their
// energy (force) and of their force (Jacobian), and the biphasic law's
// defining behaviour.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "physics/springs.hpp"

namespace lp = lockworm::physics;

namespace {

lp::VecX random_positions(int nodes, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  lp::VecX x(3 * nodes);
  for (auto& v : x) v = u(rng);
  return x;
}

Eigen::MatrixXd dense(const lp::Triplets& t, int n) {
  lp::SparseMatrix m(n, n);
  m.setFromTriplets(t.begin(), t.end());
  return Eigen::MatrixXd(m);
}

// Central differences of f(x) w.r.t. x, column by column.
template <class F>
Eigen::MatrixXd fd_jacobian(const F& f, const lp::VecX& x, double h) {
  const lp::VecX f0 = f(x);
  Eigen::MatrixXd j(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    lp::VecX xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    j.col(i) = (f(xp) - f(xm)) / (2 * h);
  }
  return j;
}

const double kL0 = 40e-6;

std::vector<lp::BiphasicLaw> laws() {
  return {
      {0.2, 20.0, kL0, 1.1 * kL0},                  // below and above the threshold
      lp::active_law(2000.0, 0.1, 0.8 * kL0),       // active muscle
      {0.2, 0.2, kL0, 1e300},                       // plain linear spring
  };
}

}  // namespace

TEST(BiphasicLaw, TensionIsContinuousAtThresholdAndStiffensBeyond) {
  const lp::BiphasicLaw law{0.2, 20.0, kL0, 1.1 * kL0};
  const double lt = law.threshold;
  EXPECT_NEAR(law.tension(lt - 1e-15), law.tension(lt + 1e-15), 1e-12);
  EXPECT_DOUBLE_EQ(law.stiffness(0.9 * lt), 0.2);
  EXPECT_DOUBLE_EQ(law.stiffness(1.01 * lt), 20.0);
  for (double l : {0.5 * kL0, 1.05 * kL0, 1.2 * kL0}) {
    const double h = 1e-10;
    EXPECT_NEAR(law.tension(l), (law.energy(l + h) - law.energy(l - h)) / (2 * h), 1e-7 * std::abs(law.tension(l)));
  }
}

TEST(BiphasicLaw, StopsElongationAtThresholdUnderALoadALinearSpringLetsThrough) {
  const lp::BiphasicLaw biphasic{0.2, 20.0, kL0, 1.1 * kL0};
  const lp::BiphasicLaw linear{0.2, 0.2, kL0, 1e300};
  // A load that stretches the linear spring by 50 %.
  const double load = 0.2 * 0.5 * kL0;
  auto equilibrium = [&](const lp::BiphasicLaw& law) {
    double lo = kL0, hi = 10 * kL0;  // tension is monotonic: bisection
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (law.tension(mid) < load ? lo : hi) = mid;
    }
    return lo;
  };
  EXPECT_NEAR(equilibrium(linear), 1.5 * kL0, 1e-12);
  const double stopped = equilibrium(biphasic);
  EXPECT_LT(stopped, 1.11 * kL0);  // within 1 % strain of the threshold
  EXPECT_GT(stopped, 1.1 * kL0);
}

TEST(Spring, ForceIsMinusEnergyGradient) {
  for (const auto& law : laws()) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const lp::VecX x = random_positions(2, seed, 30e-6);
      lp::VecX f = lp::VecX::Zero(6);
      lp::spring_add_force(law, x, 0, 1, f);
      const auto energy = [&](const lp::VecX& y) {
        lp::VecX e(1);
        e[0] = lp::spring_energy(law, y, 0, 1);
        return e;
      };
      const Eigen::MatrixXd grad = fd_jacobian(energy, x, 1e-10);
      EXPECT_LT((f + grad.row(0).transpose()).norm(), 1e-6 * f.norm() + 1e-12) << "seed " << seed;
    }
  }
}

TEST(Spring, ExactStiffnessIsMinusForceJacobian) {
  for (const auto& law : laws()) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const lp::VecX x = random_positions(2, seed, 30e-6);
      lp::Triplets t;
      lp::spring_add_stiffness(law, x, 0, 1, false, t);
      const auto force = [&](const lp::VecX& y) {
        lp::VecX f = lp::VecX::Zero(6);
        lp::spring_add_force(law, y, 0, 1, f);
        return f;
      };
      const Eigen::MatrixXd k = dense(t, 6);
      const Eigen::MatrixXd fd = -fd_jacobian(force, x, 1e-11);
      EXPECT_LT((k - fd).norm(), 1e-5 * k.norm()) << "seed " << seed;
    }
  }
}

TEST(Spring, DefiniteStiffnessIsPositiveSemidefiniteUnderCompression) {
  const lp::BiphasicLaw law{0.2, 20.0, kL0, 1.1 * kL0};
  lp::VecX x = lp::VecX::Zero(6);
  x[3] = 0.5 * kL0;  // compressed to half its rest length
  lp::Triplets exact, definite;
  lp::spring_add_stiffness(law, x, 0, 1, false, exact);
  lp::spring_add_stiffness(law, x, 0, 1, true, definite);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> e(dense(exact, 6)), d(dense(definite, 6));
  EXPECT_LT(e.eigenvalues().minCoeff(), -1e-3);  // the exact Hessian is indefinite here
  EXPECT_GT(d.eigenvalues().minCoeff(), -1e-12);
}

TEST(Damper, ForceIsMinusRayleighGradientAndJacobianMatches) {
  const double c = 1e-3;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const lp::VecX x = random_positions(2, seed, 30e-6);
    const lp::VecX v = random_positions(2, seed + 100, 1e-3);
    lp::VecX f = lp::VecX::Zero(6);
    lp::damper_add_force(c, x, v, 0, 1, f);
    const auto rayleigh = [&](const lp::VecX& w) {
      lp::VecX r(1);
      r[0] = lp::damper_rayleigh(c, x, w, 0, 1);
      return r;
    };
    const Eigen::MatrixXd grad = fd_jacobian(rayleigh, v, 1e-9);
    EXPECT_LT((f + grad.row(0).transpose()).norm(), 1e-6 * f.norm());
    const auto force = [&](const lp::VecX& w) {
      lp::VecX g = lp::VecX::Zero(6);
      lp::damper_add_force(c, x, w, 0, 1, g);
      return g;
    };
    lp::Triplets t;
    lp::damper_add_jacobian(c, x, 0, 1, t);
    const Eigen::MatrixXd d = dense(t, 6);
    EXPECT_LT((d + fd_jacobian(force, v, 1e-6)).norm(), 1e-8 * d.norm());
    // A dashpot only dissipates.
    EXPECT_LE(f.dot(v), 0.0);
  }
}
