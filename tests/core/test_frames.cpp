#include <functional>

#include <gtest/gtest.h>

#include "netpen/core/frames.hpp"

namespace netpen {
namespace {

TEST(Frames, NedEnuPointMapping) {
  // 1 m north, 2 m east, 3 m down is 2 m east, 1 m north, -3 m up.
  const Eigen::Vector3d enu = ned_to_enu({1, 2, 3});
  EXPECT_TRUE(enu.isApprox(Eigen::Vector3d(2, 1, -3)));
  EXPECT_TRUE(enu_to_ned(enu).isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(Frames, BodyPoseConversionIsConsistentWithPointMapping) {
  // A body point expressed in FRD and FLU must land on the same world point in both conventions.
  const Pose3 X_WB = make_pose(rotation_from_rpy(0.1, -0.2, 1.3), Eigen::Vector3d(4, -1, 2));
  const Pose3 X_EF = body_pose_ned_to_enu(X_WB);
  const Eigen::Vector3d p_frd(0.3, -0.2, 0.5);
  const Eigen::Vector3d p_flu = R_BF().transpose() * p_frd;
  EXPECT_TRUE((X_EF * p_flu).isApprox(ned_to_enu(X_WB * p_frd), 1e-12));
  EXPECT_TRUE(body_pose_enu_to_ned(X_EF).isApprox(X_WB, 1e-12));
  EXPECT_NEAR(X_EF.linear().determinant(), 1.0, 1e-12);
}

TEST(Frames, YawConversion) {
  // Facing north in NED (psi=0) is facing +y in ENU, i.e. an ENU yaw of +90 degrees.
  const Pose3 T = make_pose(rotation_from_rpy(0, 0, 0.0), Eigen::Vector3d::Zero());
  const Pose3 E = body_pose_ned_to_enu(T);
  EXPECT_NEAR(std::atan2(E.linear()(1, 0), E.linear()(0, 0)), yaw_ned_to_enu(0.0), 1e-12);
  const Pose3 T2 = make_pose(rotation_from_rpy(0, 0, 0.7), Eigen::Vector3d::Zero());
  const Pose3 E2 = body_pose_ned_to_enu(T2);
  EXPECT_NEAR(std::atan2(E2.linear()(1, 0), E2.linear()(0, 0)), yaw_ned_to_enu(0.7), 1e-12);
}

// The covariance conversions against an independent route: perturb the pose by each basis error,
// convert the perturbed and nominal poses with the pose functions, read the error back in the
// target convention with so3_log, and build the Jacobian column by column.
Matrix6d numeric_jacobian(const Pose3& X, const std::function<Eigen::Matrix<double, 6, 1>(const Pose3&, const Pose3&)>& err,
                          const std::function<Pose3(const Pose3&)>& convert) {
  Matrix6d J;
  const double h = 1e-7;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
    e(k) = h;
    const Pose3 Xp = make_pose(X.linear() * so3_exp(e.head<3>()), X.translation() + e.tail<3>());
    J.col(k) = err(convert(X), convert(Xp)) / h;
  }
  return J;
}

Matrix6d some_covariance() {
  Eigen::Matrix<double, 6, 6> A;
  A << 1, 2, 0, 0, 1, 0, 0, 3, 1, 0, 0, 2, 1, 0, 4, 1, 0, 0, 0, 0, 1, 5, 1, 0, 2, 0, 0, 1, 6, 1, 0, 1, 0, 0, 1, 7;
  return 1e-4 * A * A.transpose();
}

TEST(Frames, PoseCovarianceNedToEnuMatchesThePoseConversion) {
  const Pose3 X = make_pose(rotation_from_rpy(0.2, -0.1, 2.1), Eigen::Vector3d(3, -2, 1));
  const auto body_err = [](const Pose3& a, const Pose3& b) {
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = so3_log(a.linear().transpose() * b.linear());
    e.tail<3>() = b.translation() - a.translation();
    return e;
  };
  const Matrix6d J = numeric_jacobian(X, body_err, [](const Pose3& p) { return body_pose_ned_to_enu(p); });
  const Matrix6d P = some_covariance();
  EXPECT_LT((body_pose_covariance_ned_to_enu(P) - J * P * J.transpose()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((body_pose_covariance_enu_to_ned(body_pose_covariance_ned_to_enu(P)) - P).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Frames, PoseCovarianceRosLayoutMatchesALeftMultipliedError) {
  const Pose3 X = make_pose(rotation_from_rpy(-0.3, 0.25, -1.2), Eigen::Vector3d(1, 2, 3));
  const auto ros_err = [](const Pose3& a, const Pose3& b) {
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = b.translation() - a.translation();
    e.tail<3>() = so3_log(b.linear() * a.linear().transpose());  // R = exp(dtheta_W) R_hat
    return e;
  };
  const Matrix6d J = numeric_jacobian(X, ros_err, [](const Pose3& p) { return p; });
  const Matrix6d P = some_covariance();
  const Matrix6d R = pose_covariance_to_ros_layout(P, X.linear());
  EXPECT_LT((R - J * P * J.transpose()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((pose_covariance_from_ros_layout(R, X.linear()) - P).cwiseAbs().maxCoeff(), 1e-15);
  // Position variances move to the top-left block unchanged.
  const Eigen::Matrix3d Rpp = R.block<3, 3>(0, 0), Ppp = P.block<3, 3>(3, 3);
  EXPECT_EQ(Rpp, Ppp);
}

}  // namespace
}  // namespace netpen
