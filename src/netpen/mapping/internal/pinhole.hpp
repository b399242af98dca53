#pragma once
// Ideal (undistorted) pinhole pixels and the distortion whitening of corner residuals.
//
// Contract: corner residuals are computed on ideal pinhole pixels, where the projection is a closed
// form that autodiff handles, and whitened by W = J_d / sigma_px, J_d the 2x2 Jacobian of the
// camera's distortion map at the measured corner. To first order this equals the reprojection error
// in distorted pixels divided by sigma (distort(u_pred) - distort(u_meas) ~= J_d (u_pred - u_meas)),
// i.e. the residual goes "through the distortion model" while OpenCV keeps doing the lens numerics.
#include <array>

#include <Eigen/Core>

#include "netpen/core/pose.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::mapping::internal {

struct Pinhole {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  static Pinhole of(const vision::CameraModel& c) {
    const auto& k = c.intrinsics();
    return {k.fx, k.fy, k.cx, k.cy};
  }
  // False if behind the camera.
  bool project(const Eigen::Vector3d& p_c, Eigen::Vector2d* u) const {
    if (!(p_c.z() > 1e-6)) return false;
    *u = {fx * p_c.x() / p_c.z() + cx, fy * p_c.y() / p_c.z() + cy};
    return true;
  }
};

// Distorted-pixel whitening for one measured corner: W = J_d(u_ideal) / sigma, J_d by central
// differences (step 0.5 px) on the camera's forward model. False if that model is undefined there
// or J_d is singular (then the observation is unusable).
bool corner_whitening(const vision::CameraModel& camera, const Eigen::Vector2d& ideal_px, double sigma_px,
                      Eigen::Matrix2d* W);

// RMS over the 4 corners of (projection of the tag at X_CT) - ideal_px, in ideal pixels;
// +inf if a corner is behind the camera.
double corners_rms_px(const Pinhole& cam, const Pose3& X_CT, double size_m,
                      const std::array<Eigen::Vector2d, 4>& ideal_px);

}  // namespace netpen::mapping::internal
