#pragma once
// The rig-pose residual: one tag's 4 corners seen by one camera of the rig, with the map and the
// extrinsics fixed (the localizer and the builder's initialiser).
//
// Contract: 8 residuals, (predicted - measured) ideal pixels of each corner whitened by its W
// (pinhole.hpp), so a residual of 1 is one sigma in distorted pixels to first order. Parameters:
// q_map_rig (4, Eigen x,y,z,w; RightQuaternionManifold), p_map_rig (3). Returns false (Ceres
// rejects the step) when a corner is behind the camera.
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/sized_cost_function.h>

#include "netpen/core/pose.hpp"
#include "netpen/mapping/internal/rig_observation.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::mapping::internal {

// The localizer's corner residual: map and extrinsics fixed, corners given in the map frame.
struct RigCornersResidual {
  std::array<Eigen::Vector3d, 4> p_map;
  std::array<Eigen::Vector2d, 4> u_meas;
  std::array<Eigen::Matrix2d, 4> W;
  Eigen::Matrix3d R_CG = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_CG = Eigen::Vector3d::Zero();
  double fx = 0, fy = 0, cx = 0, cy = 0;

  template <typename T>
  bool operator()(const T* q_mr, const T* p_mr, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> R_mr(q_mr);
    const Eigen::Map<const V3> t_mr(p_mr);
    const Eigen::Quaternion<T> R_rm = R_mr.conjugate();
    for (int i = 0; i < 4; ++i) {
      const V3 p_r = R_rm * (p_map[i].cast<T>() - t_mr);
      const V3 p_c = R_CG.cast<T>() * p_r + p_CG.cast<T>();
      if (p_c.z() <= T(1e-6)) return false;
      const T u = T(fx) * p_c.x() / p_c.z() + T(cx) - T(u_meas[i].x());
      const T v = T(fy) * p_c.y() / p_c.z() + T(cy) - T(u_meas[i].y());
      residual[2 * i] = T(W[i](0, 0)) * u + T(W[i](0, 1)) * v;
      residual[2 * i + 1] = T(W[i](1, 0)) * u + T(W[i](1, 1)) * v;
    }
    return true;
  }
};

// The same residual with analytic Jacobians (the localizer's and the initialiser's cost), the exact
// ambient derivatives of RigCornersResidual's expression (internal/quaternion_jacobians.hpp), so
// the two agree in value and derivative to rounding (tests/mapping/test_residuals.cpp).
class RigCornersCost final : public ceres::SizedCostFunction<8, 4, 3> {
 public:
  explicit RigCornersCost(const RigCornersResidual& r) : r_(r) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  RigCornersResidual r_;
};

// The residual functor for one prepared observation (o.X_WT set) seen by `cam`.
RigCornersResidual make_rig_residual(const RigObs& o, const vision::CameraModel& cam);

// Distorted-pixel corner RMS of one residual functor at a rig pose (to first order, through the
// whitening); +inf if a corner is behind the camera.
double whitened_rms_px(const RigCornersResidual& r, const Pose3& X_WG, double sigma_px);

}  // namespace netpen::mapping::internal
