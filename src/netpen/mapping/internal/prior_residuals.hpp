#pragma once
// Priors of the map problem from the other sensors and the scene: gravity (roll and pitch of a rig
// pose), depth (its z) and the net (a tag on a net panel's plane, facing along its normal).
//
// Contract: each functor is a whitened residual (value / sigma) for ceres::AutoDiffCostFunction;
// pose blocks are [qx qy qz qw px py pz] (manifolds.hpp). Pure functions of their inputs.
#include <Eigen/Core>
#include <Eigen/Geometry>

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
