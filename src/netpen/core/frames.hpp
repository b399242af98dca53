#pragma once
// The one place where netpen converts between Fossen's NED/FRD (dynamics, control, estimation)
// and ROS's ENU/FLU (REP-103, REP-105: files and middleware).
//   world W = "map" in NED: x north, y east, z down.   map_enu: x east, y north, z up.
//   body B = FRD: x forward, y right, z down.          base_link: FLU.
#include "netpen/core/pose.hpp"

namespace netpen {

// R_EW: swaps x/y and negates z. It is its own inverse.
inline Eigen::Matrix3d R_EW() {
  Eigen::Matrix3d R;
  R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return R;
}

// R_BF: a rotation of pi about x. Its own inverse.
inline Eigen::Matrix3d R_BF() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

inline Eigen::Vector3d ned_to_enu(const Eigen::Vector3d& p_ned) { return R_EW() * p_ned; }
inline Eigen::Vector3d enu_to_ned(const Eigen::Vector3d& p_enu) { return R_EW() * p_enu; }

// Vehicle pose X_WB -> X_EF (what a ROS consumer calls map -> base_link).
inline Pose3 body_pose_ned_to_enu(const Pose3& X_WB) {
  return make_pose(R_EW() * X_WB.linear() * R_BF(), R_EW() * X_WB.translation());
}
inline Pose3 body_pose_enu_to_ned(const Pose3& X_EF) {
  return make_pose(R_EW() * X_EF.linear() * R_BF(), R_EW() * X_EF.translation());
}

// Pose of an object frame that is not a vehicle body (a tag): only the world frame changes.
inline Pose3 object_pose_ned_to_enu(const Pose3& X_WO) {
  return make_pose(R_EW() * X_WO.linear(), R_EW() * X_WO.translation());
}
inline Pose3 object_pose_enu_to_ned(const Pose3& X_EO) { return object_pose_ned_to_enu(X_EO); }

// ---- covariances ----------------------------------------------------------------------------
// netpen's pose covariance (core/msgs.hpp) is 6x6 over [dtheta_B (rad), dp_W (m)]: the attitude error
// right-multiplied, R = R_hat exp(dtheta_B), so it is a rotation vector in the body frame, and the
// position error in the world frame. A linear change of frames x' = J x maps a covariance to
// J P J^T. Every J below is orthogonal, so each conversion is exact up to rounding and invertible.

// [dtheta_FRD, dp_NED] -> [dtheta_FLU, dp_ENU], for the pose X_NED_FRD -> X_ENU_FLU (the same order).
inline Matrix6d body_pose_covariance_ned_to_enu(const Matrix6d& P_ned_frd) {
  Matrix6d J = Matrix6d::Zero();
  J.block<3, 3>(0, 0) = R_BF();  // R_FB: its own inverse
  J.block<3, 3>(3, 3) = R_EW();
  return J * P_ned_frd * J.transpose();
}
inline Matrix6d body_pose_covariance_enu_to_ned(const Matrix6d& P_enu_flu) {
  return body_pose_covariance_ned_to_enu(P_enu_flu);  // the same J: both blocks are involutions
}

// netpen's [dtheta_B, dp_W] of the body pose X_WB (any W, B) -> the layout of ROS's
// geometry_msgs/PoseWithCovariance: [dp_W (x, y, z), dtheta_W (about the parent's fixed x, y, z)],
// with dtheta_W = R_WB dtheta_B (a left-multiplied error, R = exp(dtheta_W) R_hat).
inline Matrix6d pose_covariance_to_ros_layout(const Matrix6d& P_body_err, const Eigen::Matrix3d& R_WB) {
  Matrix6d J = Matrix6d::Zero();
  J.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity();  // position rows take the position error
  J.block<3, 3>(3, 0) = R_WB;                          // rotation rows: the body error in W
  return J * P_body_err * J.transpose();
}
inline Matrix6d pose_covariance_from_ros_layout(const Matrix6d& P_ros, const Eigen::Matrix3d& R_WB) {
  Matrix6d J = Matrix6d::Zero();
  J.block<3, 3>(0, 3) = R_WB.transpose();
  J.block<3, 3>(3, 0) = Eigen::Matrix3d::Identity();
  return J * P_ros * J.transpose();
}

// Yaw about NED down <-> yaw about ENU up: psi_enu = pi/2 - psi_ned.
inline double yaw_ned_to_enu(double psi_ned) { return 0.5 * 3.14159265358979323846 - psi_ned; }

}  // namespace netpen
