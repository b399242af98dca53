#include <random>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"

namespace netpen {
namespace {

TEST(Angles, WrapPiStaysInRangeAndPreservesDirection) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> d(-50.0, 50.0);
  for (int i = 0; i < 1000; ++i) {
    const double a = d(rng);
    const double w = wrap_pi(a);
    EXPECT_GE(w, -kPi);
    EXPECT_LT(w, kPi);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-9);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-9);
  }
  EXPECT_NEAR(angle_diff(0.1, 2 * kPi - 0.1), 0.2, 1e-12);
}

TEST(Pose, RpyRoundTripMatchesElementaryRotations) {
  // R = Rz(yaw) Ry(pitch) Rx(roll) built by hand from elementary matrices.
  const double r = 0.3, p = -0.4, y = 2.0;
  Eigen::Matrix3d Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r);
  Ry << std::cos(p), 0, std::sin(p), 0, 1, 0, -std::sin(p), 0, std::cos(p);
  Rz << std::cos(y), -std::sin(y), 0, std::sin(y), std::cos(y), 0, 0, 0, 1;
  const Eigen::Matrix3d R = Rz * Ry * Rx;
  EXPECT_TRUE(rotation_from_rpy(r, p, y).isApprox(R, 1e-12));
  const Eigen::Vector3d rpy = rpy_from_rotation(R);
  EXPECT_NEAR(rpy.x(), r, 1e-12);
  EXPECT_NEAR(rpy.y(), p, 1e-12);
  EXPECT_NEAR(rpy.z(), y, 1e-12);
}

TEST(Pose, So3ExpLogInverse) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d w(n(rng), n(rng), n(rng));
    if (w.norm() > 3.0) w *= 3.0 / w.norm();
    const Eigen::Matrix3d R = so3_exp(w);
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_TRUE(so3_log(R).isApprox(w, 1e-9));
  }
}

TEST(Time, SecondsRoundTrip) {
  EXPECT_EQ(from_seconds(0.001), 1'000'000);
  EXPECT_EQ(period_from_hz(200.0), 5'000'000);
  EXPECT_DOUBLE_EQ(to_seconds(from_seconds(12.345)), 12.345);
}

}  // namespace
}  // namespace netpen
