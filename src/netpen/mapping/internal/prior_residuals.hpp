#pragma once
// Priors of the map problem from the other sensors and the scene: gravity (roll and pitch of a rig
// pose), depth (its z) and the net (a tag on a net panel's plane, facing along its normal).
//
// Contract: each functor is a whitened residual (value / sigma) for ceres::AutoDiffCostFunction;
// pose blocks are [qx qy qz qw px py pz] (manifolds.hpp). Pure functions of their inputs.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/rotation.h>

namespace netpen::mapping::internal {

// Gravity prior on roll and pitch. At rest an accelerometer reads the specific force f = -g, which
// points up: in the rig, f_rig = R_GW * (0, 0, -1) (NED). Residual: (f_pred - f_meas) on the two
// axes orthogonal to the measured unit direction, divided by sigma (small-angle: radians of tilt).
struct GravityResidual {
  Eigen::Vector3d f_meas_unit;
  Eigen::Matrix<double, 2, 3> P;  // rows: an orthonormal basis orthogonal to f_meas, divided by sigma

  template <typename T>
  bool operator()(const T* pose_mr, T* residual) const {  // pose block (7); uses its rotation
    const Eigen::Map<const Eigen::Quaternion<T>> R_mr(pose_mr);
    const Eigen::Matrix<T, 3, 1> f_pred = R_mr.conjugate() * Eigen::Matrix<T, 3, 1>(T(0), T(0), T(-1));
    const Eigen::Matrix<T, 3, 1> d = f_pred - f_meas_unit.cast<T>();
    for (int r = 0; r < 2; ++r) residual[r] = T(P(r, 0)) * d.x() + T(P(r, 1)) * d.y() + T(P(r, 2)) * d.z();
    return true;
  }
};

// Depth prior: the depth sensor at lever arm l (rig frame) is at NED z = depth.
struct DepthResidual {
  double depth_m = 0;
  Eigen::Vector3d lever_rig_m = Eigen::Vector3d::Zero();
  double inv_sigma = 1;

  template <typename T>
  bool operator()(const T* pose_mr, T* residual) const {  // pose block (7)
    const Eigen::Map<const Eigen::Quaternion<T>> R_mr(pose_mr);
    const Eigen::Matrix<T, 3, 1> l = R_mr * lever_rig_m.cast<T>();
    residual[0] = (pose_mr[6] + l.z() - T(depth_m)) * T(inv_sigma);
    return true;
  }
};

// Net-mount prior: a tag fixed to a net panel lies on the panel's vertical plane {x : n.x = d}
// (n unit, horizontal; d already includes the mounting offset) and faces along s n (s = +-1, the
// side it was found facing). Residual [(n.p - d) / sigma_pos; (z_tag x s n) / sigma_rot]: the cross
// product's norm is sin of the angle between the tag's face normal and the panel normal (3
// components of rank 2). Parameters: tag rotation (4, Eigen order), tag position (3).
struct NetPlaneResidual {
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();  // s already applied: the direction the tag faces
  double d_m = 0;                                // plane offset along n (of the unsigned normal n_0: d = s d_0)
  double inv_sigma_pos = 1;
  double inv_sigma_rot = 1;

  template <typename T>
  bool operator()(const T* q_mt, const T* p_mt, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> R_mt(q_mt);
    const Eigen::Map<const V3> t_mt(p_mt);
    const V3 nn = n.cast<T>();
    residual[0] = (nn.dot(t_mt) - T(d_m)) * T(inv_sigma_pos);
    const V3 z = R_mt * V3(T(0), T(0), T(1));
    const V3 c = z.cross(nn);
    for (int i = 0; i < 3; ++i) residual[1 + i] = c[i] * T(inv_sigma_rot);
    return true;
  }
};

}  // namespace netpen::mapping::internal

namespace netpen::mapping::internal {

// Pose error of an estimate X = (R, p) against a stated pose X0 = (R0, p0), in X0's own frame
// (right-multiplied, GTSAM's local coordinates, TagSLAM's noise convention): [Log(R0^T R); R0^T (p - p0)].
template <typename T>
void pose_error_local(const Eigen::Quaternion<T>& R, const Eigen::Matrix<T, 3, 1>& p, const Eigen::Quaterniond& R0,
                      const Eigen::Vector3d& p0, T* e) {
  const Eigen::Quaternion<T> dq = R0.cast<T>().conjugate() * R;
  const T wxyz[4] = {dq.w(), dq.x(), dq.y(), dq.z()};
  ceres::QuaternionToAngleAxis(wxyz, e);
  const Eigen::Matrix<T, 3, 1> dp = R0.cast<T>().conjugate() * (p - p0.cast<T>());
  for (int i = 0; i < 3; ++i) e[3 + i] = dp[i];
}

// Prior on a pose block (7: body pose X_WB): [Log(R0^T R) / sigma_rot; R0^T (p - p0) / sigma_pos].
struct PosePriorResidual {
  Eigen::Quaterniond R0 = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d inv_sigma_rot = Eigen::Vector3d::Ones();
  Eigen::Vector3d inv_sigma_pos = Eigen::Vector3d::Ones();

  template <typename T>
  bool operator()(const T* x, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> R(x);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(x + 4);
    pose_error_local(Eigen::Quaternion<T>(R), Eigen::Matrix<T, 3, 1>(p), R0, p0, residual);
    for (int i = 0; i < 3; ++i) {
      residual[i] *= T(inv_sigma_rot[i]);
      residual[3 + i] *= T(inv_sigma_pos[i]);
    }
    return true;
  }
};

// A tag fixed to a static body: its pose in the body X_BT = X_WB^-1 X_WT against the stated X_BT0
// (a board layout, or a tag pose given in the body), error in the tag's own frame, whitened.
// Parameters: body pose (7), tag rotation (4), tag position (3).
struct TagInBodyResidual {
  Eigen::Quaterniond R0 = Eigen::Quaterniond::Identity();  // R_BT0
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();            // p_BT0
  Eigen::Vector3d inv_sigma_rot = Eigen::Vector3d::Ones();
  Eigen::Vector3d inv_sigma_pos = Eigen::Vector3d::Ones();

  template <typename T>
  bool operator()(const T* x_wb, const T* q_wt, const T* p_wt, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> R_wb(x_wb);
    const Eigen::Map<const V3> p_wb(x_wb + 4);
    const Eigen::Map<const Eigen::Quaternion<T>> R_wt(q_wt);
    const Eigen::Map<const V3> t_wt(p_wt);
    const Eigen::Quaternion<T> R_bt = R_wb.conjugate() * R_wt;
    const V3 p_bt = R_wb.conjugate() * (t_wt - p_wb);
    pose_error_local(R_bt, p_bt, R0, p0, residual);
    for (int i = 0; i < 3; ++i) {
      residual[i] *= T(inv_sigma_rot[i]);
      residual[3 + i] *= T(inv_sigma_pos[i]);
    }
    return true;
  }
};

// Prior on a camera's extrinsics X_GC (rotation block 4, position block 3): S [Log(R0^T R); R0^T (p - p0)]
// with S a square-root information matrix in that [rotation, position] order (TagSLAM's camera_poses.yaml R).
struct ExtrinsicsPriorResidual {
  Eigen::Quaterniond R0 = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Identity();

  template <typename T>
  bool operator()(const T* q, const T* p, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> R(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(p);
    T e[6];
    pose_error_local(Eigen::Quaternion<T>(R), Eigen::Matrix<T, 3, 1>(t), R0, p0, e);
    for (int r = 0; r < 6; ++r) {
      residual[r] = T(0);
      for (int c = 0; c < 6; ++c) residual[r] += T(S(r, c)) * e[c];
    }
    return true;
  }
};

}  // namespace netpen::mapping::internal
