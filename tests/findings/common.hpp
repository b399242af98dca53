#pragma once
// Shared scenes of the findings tests: a square net and a camera facing its panels.
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/net_frame.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::findings::test {

// A 10 m x 10 m square cage, counter-clockwise in W's x-y (interior on the left): panel 0 runs
// along +x at y = 0, panel 1 along +y at x = 10, ...; net from 0 to 8 m deep.
inline NetFrame square_net() {
  return NetFrame({{0.0, 0.0}, {10.0, 0.0}, {10.0, 10.0}, {0.0, 10.0}}, 0.0, 8.0);
}

inline vision::CameraModel pinhole(double f = 400.0) {
  vision::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = f;
  k.cx = 319.5;
  k.cy = 239.5;
  return vision::CameraModel(k);
}

// The onboard simulated camera's calibration (config/cameras/sim-640x480.yaml): barrel distortion.
inline vision::CameraModel distorted() {
  vision::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 381.36;
  k.cx = 319.5;
  k.cy = 239.5;
  k.model = vision::DistortionModel::kPlumbBob;
  k.distortion = {-0.05, 0.01, 0.0005, -0.0003, 0.0};
  return vision::CameraModel(k);
}

// A camera inside the square at (x, range, z) looking at panel 0 (toward -y), x_C along +x_W,
// y_C down (+z_W), then turned by yaw (about W z) and pitch (about x_C).
inline Pose3 facing_panel0(double x_m, double range_m, double z_m, double yaw_rad = 0.0, double pitch_rad = 0.0) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(1, 0, 0);
  R.col(1) = Eigen::Vector3d(0, 0, 1);
  R.col(2) = Eigen::Vector3d(0, -1, 0);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return make_pose(Eigen::Matrix3d(turn * R * tilt), Eigen::Vector3d(x_m, range_m, z_m));
}

// The distorted pixel where a point of the net is seen (the forward model: the independent side).
inline Eigen::Vector2d pixel_of(const vision::CameraModel& cam, const Pose3& X_WC, const Eigen::Vector3d& p_W) {
  Eigen::Vector2d px(NAN, NAN);
  cam.project(X_WC.inverse() * p_W, &px);
  return px;
}

}  // namespace netpen::findings::test
