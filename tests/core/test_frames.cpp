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
  const Pose3 T_ned_frd = make_pose(rotation_from_rpy(0.1, -0.2, 1.3), Eigen::Vector3d(4, -1, 2));
  const Pose3 T_enu_flu = body_pose_ned_to_enu(T_ned_frd);
  const Eigen::Vector3d p_frd(0.3, -0.2, 0.5);
  const Eigen::Vector3d p_flu = R_frd_flu().transpose() * p_frd;
  EXPECT_TRUE((T_enu_flu * p_flu).isApprox(ned_to_enu(T_ned_frd * p_frd), 1e-12));
  EXPECT_TRUE(body_pose_enu_to_ned(T_enu_flu).isApprox(T_ned_frd, 1e-12));
  EXPECT_NEAR(T_enu_flu.linear().determinant(), 1.0, 1e-12);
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

}  // namespace
}  // namespace netpen
