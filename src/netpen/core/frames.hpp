#pragma once
// The one place where netpen converts between Fossen's NED/FRD (dynamics, control, estimation)
// and ROS's ENU/FLU (REP-103, REP-105: files and middleware).
//   world W = "map" in NED: x north, y east, z down.   map_enu: x east, y north, z up.
//   body B = FRD: x forward, y right, z down.          base_link: FLU.
#include "netpen/core/pose.hpp"

namespace netpen {

// R_enu_ned: swaps x/y and negates z. It is its own inverse.
inline Eigen::Matrix3d R_enu_ned() {
  Eigen::Matrix3d R;
  R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return R;
}

// R_frd_flu: a rotation of pi about x. Its own inverse.
inline Eigen::Matrix3d R_frd_flu() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

inline Eigen::Vector3d ned_to_enu(const Eigen::Vector3d& p_ned) { return R_enu_ned() * p_ned; }
inline Eigen::Vector3d enu_to_ned(const Eigen::Vector3d& p_enu) { return R_enu_ned() * p_enu; }

// Vehicle pose T_ned_frd -> T_enu_flu (what a ROS consumer calls map -> base_link).
inline Pose3 body_pose_ned_to_enu(const Pose3& T_ned_frd) {
  return make_pose(R_enu_ned() * T_ned_frd.linear() * R_frd_flu(), R_enu_ned() * T_ned_frd.translation());
}
inline Pose3 body_pose_enu_to_ned(const Pose3& T_enu_flu) {
  return make_pose(R_enu_ned() * T_enu_flu.linear() * R_frd_flu(), R_enu_ned() * T_enu_flu.translation());
}

// Pose of an object frame that is not a vehicle body (a tag): only the world frame changes.
inline Pose3 object_pose_ned_to_enu(const Pose3& T_ned_obj) {
  return make_pose(R_enu_ned() * T_ned_obj.linear(), R_enu_ned() * T_ned_obj.translation());
}
inline Pose3 object_pose_enu_to_ned(const Pose3& T_enu_obj) { return object_pose_ned_to_enu(T_enu_obj); }

// Yaw about NED down <-> yaw about ENU up: psi_enu = pi/2 - psi_ned.
inline double yaw_ned_to_enu(double psi_ned) { return 0.5 * 3.14159265358979323846 - psi_ned; }

}  // namespace netpen
