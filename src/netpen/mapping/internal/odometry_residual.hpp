#pragma once
// The map problem's odometry terms: a preintegrated gyro + DVL link between two rig poses
// (preintegration.hpp) with its gyro-bias correction to first order, the bias prior and the bias
// random walk between piecewise-constant segments; a measured relative pose (pose odometry).
//
// Contract: whitened residuals (value / sigma) for ceres::AutoDiffCostFunction; pose blocks are
// [qx qy qz qw px py pz] with right-perturbed rotations (manifolds.hpp), bias blocks 3 (rad/s).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/rotation.h>

namespace netpen::mapping::internal {

// Odometry between two rig poses a, b from dead reckoning with gyro bias b0:
// measured dR = R_a^T R_b and dp = R_a^T (p_b - p_a), first-order in the bias correction
// db = bias - b0 (IMU preintegration): dR(b) = dR exp(J_R db), dp(b) = dp + J_p db.
// Residual [Log(dR(b)^T R_a^T R_b) / sigma_rot; (R_a^T (p_b - p_a) - dp(b)) / sigma_pos].
// Parameters: pose_a (7), pose_b (7), gyro bias (3).
struct OdometryResidual {
  Eigen::Quaterniond dR = Eigen::Quaterniond::Identity();
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J_R = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_p = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b0 = Eigen::Vector3d::Zero();
  double inv_sigma_rot = 1;
  double inv_sigma_pos = 1;

  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, const T* bias, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    using Q = Eigen::Quaternion<T>;
    const Eigen::Map<const Q> R_a(pose_a), R_b(pose_b);
    const Eigen::Map<const V3> p_a(pose_a + 4), p_b(pose_b + 4), b(bias);
    const V3 db = b - b0.cast<T>();
    const V3 phi = J_R.cast<T>() * db;
    T qc[4];  // w, x, y, z
    ceres::AngleAxisToQuaternion(phi.data(), qc);
    const Q corr(qc[0], qc[1], qc[2], qc[3]);
    const Q meas = dR.cast<T>() * corr;
    const Q err = meas.conjugate() * (R_a.conjugate() * R_b);
    const T wxyz[4] = {err.w(), err.x(), err.y(), err.z()};
    T rot[3];
    ceres::QuaternionToAngleAxis(wxyz, rot);
    const V3 dp_pred = R_a.conjugate() * (p_b - p_a);
    const V3 dp_meas = dp.cast<T>() + J_p.cast<T>() * db;
    for (int i = 0; i < 3; ++i) {
      residual[i] = rot[i] * T(inv_sigma_rot);
      residual[3 + i] = (dp_pred[i] - dp_meas[i]) * T(inv_sigma_pos);
    }
    return true;
  }
};

// A measured relative pose between two rig poses a, b (pose odometry, no bias):
// residual [Log(dR^T R_a^T R_b) / sigma_rot; (R_a^T (p_b - p_a) - dp) / sigma_pos].
// Parameters: pose_a (7), pose_b (7).
struct RelativePoseResidual {
  Eigen::Quaterniond dR = Eigen::Quaterniond::Identity();
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  double inv_sigma_rot = 1;
  double inv_sigma_pos = 1;

  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    using Q = Eigen::Quaternion<T>;
    const Eigen::Map<const Q> R_a(pose_a), R_b(pose_b);
    const Eigen::Map<const V3> p_a(pose_a + 4), p_b(pose_b + 4);
    const Q err = dR.cast<T>().conjugate() * (R_a.conjugate() * R_b);
    const T wxyz[4] = {err.w(), err.x(), err.y(), err.z()};
    T rot[3];
    ceres::QuaternionToAngleAxis(wxyz, rot);
    const V3 dp_pred = R_a.conjugate() * (p_b - p_a);
    for (int i = 0; i < 3; ++i) {
      residual[i] = rot[i] * T(inv_sigma_rot);
      residual[3 + i] = (dp_pred[i] - T(dp[i])) * T(inv_sigma_pos);
    }
    return true;
  }
};

// Prior on the gyro bias: (bias - mean) / sigma.
struct BiasPriorResidual {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double inv_sigma = 1;
  template <typename T>
  bool operator()(const T* bias, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = (bias[i] - T(mean[i])) * T(inv_sigma);
    return true;
  }
};

// Random walk between consecutive piecewise-constant gyro-bias segments: (b_next - b_prev) / sigma.
struct BiasRandomWalkResidual {
  double inv_sigma = 1;
  template <typename T>
  bool operator()(const T* b_prev, const T* b_next, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = (b_next[i] - b_prev[i]) * T(inv_sigma);
    return true;
  }
};

}  // namespace netpen::mapping::internal
