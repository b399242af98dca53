#pragma once
// SE(3)/SO(3) helpers on Eigen types.
// Naming (docs/frames.md): X_AB is the pose of frame B in frame A and maps a point expressed in B
// into A (p_AQ = X_AB * p_BQ); R_AB is its rotation.
// Euler angles are Fossen's ZYX convention: R = Rz(yaw) * Ry(pitch) * Rx(roll).
#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace netpen {

using Pose3 = Eigen::Isometry3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

inline Pose3 make_pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Pose3 T = Pose3::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

inline Pose3 make_pose(const Eigen::Quaterniond& q, const Eigen::Vector3d& p) {
  return make_pose(q.normalized().toRotationMatrix(), p);
}

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Rotation from ZYX Euler angles (roll about x, pitch about y, yaw about z).
inline Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

inline Eigen::Quaterniond quaternion_from_rpy(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(rotation_from_rpy(roll, pitch, yaw));
}

// ZYX Euler angles [roll, pitch, yaw] of a rotation; pitch in [-pi/2, pi/2].
inline Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

inline double yaw_from_rotation(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// SO(3) exponential and logarithm (rotation vector <-> rotation matrix).
inline Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

inline Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace netpen
