#pragma once
// A small, fixed scene for the camera renderer's tests, benchmark and degradation sweep: a tank with
// tags on its north wall, a net panel in front of the west wall, and helpers to aim a camera.
// Nothing here is used by a SIL run; scenarios come from config/scenarios/.
#include <cmath>

#include "netpen/core/pose.hpp"
#include "netpen/sim/world.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::sim::camera_test {

// 640x480 pinhole with about 77 deg horizontal field of view; optionally with plumb-bob distortion.
inline vision::CameraModel example_camera(bool distorted = false) {
  vision::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = 400.0;
  k.fy = 400.0;
  k.cx = 319.5;
  k.cy = 239.5;
  if (distorted) {
    k.model = vision::DistortionModel::kPlumbBob;
    k.distortion = {-0.12, 0.03, 0.0005, -0.0003, 0.0};
  }
  return vision::CameraModel(k);
}

// Camera pose (OpenCV camera frame: x right, y down, z forward) at `eye` looking at `target`, with
// image "up" toward world up (NED -z). World NED.
inline Pose3 look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z);
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitY();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return make_pose(R, eye);
}

// Tag frame (core/tag_geometry.hpp) for a tag on the tank's north wall (x = length), facing south,
// upright (tag y = world up), at east `y_m` and depth `z_m`; `standoff_m` in front of the wall.
inline Pose3 north_wall_tag(double length_m, double y_m, double z_m, double standoff_m = 0.0) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 1, 0);   // tag x: east (right, seen from the south)
  R.col(1) = Eigen::Vector3d(0, 0, -1);  // tag y: up
  R.col(2) = Eigen::Vector3d(-1, 0, 0);  // tag z: out of the wall, south
  return make_pose(R, Eigen::Vector3d(length_m - standoff_m, y_m, z_m));
}

// A 4 x 3 x 2 m tank; four 0.1 m tag36h11 tags (ids 0..3) in a 2 x 2 block on the north wall centred
// at (y = 1.5, z = 1.0), 0.25 m apart; a net panel along the west wall (y = 0.3) from x = 0.3 to 3.7.
inline WorldSpec example_world(double tag_size_m = 0.1, bool with_net = true) {
  WorldSpec w;
  w.tank = TankSpec{4.0, 3.0, 2.0};
  w.seabed_depth_m = 2.0;
  if (with_net) {
    w.net.polygon_W_m = {Eigen::Vector2d(0.3, 0.3), Eigen::Vector2d(3.7, 0.3)};
    w.net.top_depth_m = 0.1;
    w.net.bottom_depth_m = 1.9;
  }
  int id = 0;
  for (double dz : {-0.125, 0.125}) {
    for (double dy : {-0.125, 0.125}) {
      TagPlacement t;
      t.id = id++;
      t.size_m = tag_size_m;
      t.X_WT = north_wall_tag(4.0, 1.5 + dy, 1.0 + dz);
      t.mount = TagMount::kWall;
      w.tags.push_back(t);
    }
  }
  return w;
}

}  // namespace netpen::sim::camera_test
