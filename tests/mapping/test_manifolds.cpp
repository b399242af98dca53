// internal/manifolds.hpp: the right-perturbed quaternion and pose manifolds. Plus against an
// independent construction (Eigen's AngleAxis), Minus as its inverse, and Ceres' autodiff
// Jacobians of both against central differences and the closed form at zero.
#include <array>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "netpen/core/pose.hpp"
#include "netpen/mapping/internal/manifolds.hpp"

namespace netpen::mapping::internal {
namespace {

std::array<double, 4> random_q(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return {q.x(), q.y(), q.z(), q.w()};
}
Eigen::Vector3d random_vec(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Eigen::Vector3d(u(rng), u(rng), u(rng)) * scale;
}
Eigen::Quaterniond as_q(const double* x) { return Eigen::Quaterniond(x[3], x[0], x[1], x[2]); }

TEST(Manifolds, QuaternionPlusIsRightMultiplicationByExp) {
  std::mt19937 rng(7);
  RightQuaternionPlus plus;
  for (int trial = 0; trial < 50; ++trial) {
    const auto x = random_q(rng);
    const Eigen::Vector3d d = random_vec(rng, trial < 10 ? 1e-9 : 1.5);
    std::array<double, 4> y{};
    ASSERT_TRUE(plus.Plus(x.data(), d.data(), y.data()));
    const Eigen::Vector3d axis = d.norm() > 0 ? d.normalized() : Eigen::Vector3d::UnitX();
    const Eigen::Matrix3d expected =
        as_q(x.data()).toRotationMatrix() * Eigen::AngleAxisd(d.norm(), axis).toRotationMatrix();
    EXPECT_LT((as_q(y.data()).toRotationMatrix() - expected).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    EXPECT_NEAR(as_q(y.data()).norm(), 1.0, 1e-15);
  }
}

TEST(Manifolds, QuaternionMinusInvertsPlus) {
  std::mt19937 rng(11);
  RightQuaternionPlus m;
  for (int trial = 0; trial < 50; ++trial) {
    const auto x = random_q(rng);
    const Eigen::Vector3d d = random_vec(rng, 1.7);  // |d| < pi
    std::array<double, 4> y{};
    ASSERT_TRUE(m.Plus(x.data(), d.data(), y.data()));
    Eigen::Vector3d back;
    ASSERT_TRUE(m.Minus(y.data(), x.data(), back.data()));
    EXPECT_LT((back - d).norm(), 1e-12) << "trial " << trial;
    // And Plus(x, Minus(z, x)) = z (up to the quaternion's sign) for any z.
    const auto z = random_q(rng);
    Eigen::Vector3d dz;
    ASSERT_TRUE(m.Minus(z.data(), x.data(), dz.data()));
    std::array<double, 4> z2{};
    ASSERT_TRUE(m.Plus(x.data(), dz.data(), z2.data()));
    EXPECT_NEAR(std::abs(as_q(z2.data()).dot(as_q(z.data()))), 1.0, 1e-12);
  }
}

TEST(Manifolds, PosePlusMinusRoundTrip) {
  std::mt19937 rng(13);
  PosePlus m;
  for (int trial = 0; trial < 20; ++trial) {
    const auto q = random_q(rng);
    const Eigen::Vector3d p = random_vec(rng, 5.0);
    const std::array<double, 7> x{q[0], q[1], q[2], q[3], p.x(), p.y(), p.z()};
    Eigen::Matrix<double, 6, 1> d;
    d << random_vec(rng, 1.0), random_vec(rng, 2.0);
    std::array<double, 7> y{};
    ASSERT_TRUE(m.Plus(x.data(), d.data(), y.data()));
    // The translation is perturbed in the map frame, additively.
    EXPECT_LT((Eigen::Vector3d(y[4], y[5], y[6]) - (p + d.tail<3>())).norm(), 1e-14);
    Eigen::Matrix<double, 6, 1> back;
    ASSERT_TRUE(m.Minus(y.data(), x.data(), back.data()));
    EXPECT_LT((back - d).norm(), 1e-12);
  }
}

TEST(Manifolds, PlusJacobianAtZeroIsHalfTheLeftQuaternionProduct) {
  // d/dd [q * (d/2, 1)] at d = 0: column k = (q * (e_k, 0)) / 2 (x, y, z, w order).
  std::mt19937 rng(17);
  const RightQuaternionManifold manifold;
  for (int trial = 0; trial < 10; ++trial) {
    const auto x = random_q(rng);
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> J;
    ASSERT_TRUE(manifold.PlusJacobian(x.data(), J.data()));
    for (int k = 0; k < 3; ++k) {
      const Eigen::Quaterniond e(0.0, k == 0, k == 1, k == 2);
      const Eigen::Vector4d col = 0.5 * (as_q(x.data()) * e).coeffs();  // Eigen coeffs(): x, y, z, w
      EXPECT_LT((J.col(k) - col).norm(), 1e-14) << "trial " << trial << " column " << k;
    }
  }
}

TEST(Manifolds, AutodiffJacobiansMatchCentralDifferences) {
  std::mt19937 rng(19);
  const PoseManifold manifold;
  const PosePlus op;
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const auto q = random_q(rng);
    const Eigen::Vector3d p = random_vec(rng, 3.0);
    const std::array<double, 7> x{q[0], q[1], q[2], q[3], p.x(), p.y(), p.z()};
    // PlusJacobian (at delta = 0) against central differences of Plus.
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> J;
    ASSERT_TRUE(manifold.PlusJacobian(x.data(), J.data()));
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d[k] = h;
      Eigen::Matrix<double, 7, 1> a, b;
      op.Plus(x.data(), d.data(), a.data());
      d[k] = -h;
      op.Plus(x.data(), d.data(), b.data());
      EXPECT_LT((J.col(k) - (a - b) / (2 * h)).norm(), 1e-8) << "trial " << trial << " column " << k;
    }
    // MinusJacobian (at y = x) against central differences of Minus in the ambient coordinates.
    // Minus does not depend on the quaternion's scale, so both give the projection of the ambient
    // perturbation; check M J = I (the inverse relation of Ceres' manifold contract) too.
    Eigen::Matrix<double, 6, 7, Eigen::RowMajor> M;
    ASSERT_TRUE(manifold.MinusJacobian(x.data(), M.data()));
    for (int k = 0; k < 7; ++k) {
      std::array<double, 7> a = x, b = x;
      a[static_cast<std::size_t>(k)] += h;
      b[static_cast<std::size_t>(k)] -= h;
      Eigen::Matrix<double, 6, 1> ma, mb;
      op.Minus(a.data(), x.data(), ma.data());
      op.Minus(b.data(), x.data(), mb.data());
      EXPECT_LT((M.col(k) - (ma - mb) / (2 * h)).norm(), 1e-8) << "trial " << trial << " column " << k;
    }
    EXPECT_LT((M * J - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// The gauge manifold: against core/pose.hpp's independent ZYX construction, yaw and x, y held, the
// Ceres contract (Plus(x, 0) = x, Minus(Plus(x, d), x) = d, MinusJacobian * PlusJacobian = I).
TEST(Manifolds, GaugePoseHoldsXYYawAndMovesTiltAndDepth) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const GaugePosePlus<true, true> op;
  const GaugePoseManifoldTiltDepth manifold;
  for (int trial = 0; trial < 20; ++trial) {
    const double roll = 0.5 * u(rng), pitch = 0.5 * u(rng), yaw = 3.0 * u(rng);
    Eigen::Quaterniond q0(rotation_from_rpy(roll, pitch, yaw));
    if (trial % 2) q0.coeffs() *= -1.0;  // either sign of the stored quaternion
    const Eigen::Vector3d p = random_vec(rng, 3.0);
    const std::array<double, 7> x{q0.x(), q0.y(), q0.z(), q0.w(), p.x(), p.y(), p.z()};
    const Eigen::Vector3d d(0.2 * u(rng), 0.2 * u(rng), 0.5 * u(rng));
    std::array<double, 7> y{}, z{};
    ASSERT_TRUE(op.Plus(x.data(), d.data(), y.data()));
    const Eigen::Matrix3d expected = rotation_from_rpy(roll + d[0], pitch + d[1], yaw);
    EXPECT_LT((as_q(y.data()).toRotationMatrix() - expected).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    EXPECT_GT(as_q(y.data()).dot(as_q(x.data())), 0.0);  // the sign is kept
    EXPECT_EQ(y[4], x[4]);
    EXPECT_EQ(y[5], x[5]);
    EXPECT_NEAR(y[6], x[6] + d[2], 1e-15);
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    ASSERT_TRUE(op.Plus(x.data(), zero.data(), z.data()));
    for (std::size_t i = 0; i < 7; ++i) EXPECT_NEAR(z[i], x[i], 1e-12) << "Plus(x, 0) = x, trial " << trial;
    Eigen::Vector3d back;
    ASSERT_TRUE(op.Minus(y.data(), x.data(), back.data()));
    EXPECT_LT((back - d).norm(), 1e-12) << "trial " << trial;
    Eigen::Matrix<double, 7, 3, Eigen::RowMajor> J;
    Eigen::Matrix<double, 3, 7, Eigen::RowMajor> M;
    ASSERT_TRUE(manifold.PlusJacobian(x.data(), J.data()));
    ASSERT_TRUE(manifold.MinusJacobian(x.data(), M.data()));
    EXPECT_LT((M * J - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
  }
  // The one-DoF and two-DoF variants move only their own coordinates.
  const Eigen::Quaterniond q(rotation_from_rpy(0.1, -0.2, 1.0));
  const std::array<double, 7> x{q.x(), q.y(), q.z(), q.w(), 1.0, 2.0, 3.0};
  std::array<double, 7> y{};
  const double dz = 0.25;
  ASSERT_TRUE((GaugePosePlus<false, true>().Plus(x.data(), &dz, y.data())));
  EXPECT_LT((as_q(y.data()).toRotationMatrix() - q.toRotationMatrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(y[6], 3.25, 1e-15);
  const double dt[2] = {0.05, -0.05};
  ASSERT_TRUE((GaugePosePlus<true, false>().Plus(x.data(), dt, y.data())));
  EXPECT_LT((as_q(y.data()).toRotationMatrix() - rotation_from_rpy(0.15, -0.25, 1.0)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(y[6], 3.0);
}

TEST(Manifolds, QuaternionStorageRoundTrip) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 10; ++trial) {
    const auto q = random_q(rng);
    const Eigen::Matrix3d R = as_q(q.data()).toRotationMatrix();
    const auto s = to_qstore(R);
    EXPECT_LT((from_qstore(s.data()) - R).cwiseAbs().maxCoeff(), 1e-14);
    // (x, y, z, w) order: the stored quaternion is q or -q.
    EXPECT_NEAR(std::abs(as_q(s.data()).dot(as_q(q.data()))), 1.0, 1e-14);
  }
}

}  // namespace
}  // namespace netpen::mapping::internal
