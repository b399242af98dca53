#pragma once
// netpen's messages as ROS 2 messages. Every frame change goes through core/frames.hpp (the one
// place that converts NED/FRD <-> ENU/FLU); this file only fills the ROS structs.
//   map        ENU world (REP-105), netpen's W (NED) through R_EW
//   odom       ENU, continuous: OdomFrame below
//   base_link  FLU body, netpen's B (FRD) through R_BF
//   sensors    the installation's frames (camera0, imu, dvl, depth, ...), each as mounted on B,
//              re-expressed under base_link; their own axes are kept (camera0 is an optical frame:
//              x right, y down, z forward, as REP-103's *_optical frames)
#include <array>

#include "netpen/core/frames.hpp"
#include "netpen/core/msgs.hpp"
#include "netpen/ros2msg/messages.hpp"

namespace netpen::rosbridge {

namespace rm = ros2msg;

// Simulated (or log) time in ns since the run's start -> builtin_interfaces/Time. The epoch is the
// run's t = 0 (docs/mcap.md), so stamps read as 1970-01-01 plus the run time.
inline rm::builtin_interfaces::Time ros_time(Time t) { return rm::builtin_interfaces::Time::from_ns(t); }

rm::geometry_msgs::Pose to_ros_pose(const Pose3& X);
rm::geometry_msgs::Transform to_ros_transform(const Pose3& X);
rm::geometry_msgs::Vector3 to_ros_vector(const Eigen::Vector3d& v);

// X_WB (NED/FRD) of a NavState -> map -> base_link (ENU/FLU).
Pose3 map_base_link(const NavState& nav);

// A sensor frame S mounted at X_BS on the FRD body -> its pose under base_link (FLU).
Pose3 sensor_in_base_link(const Pose3& X_BS);

// netpen's pose covariance [dtheta_B, dp_W] (6x6, NED/FRD) of the body pose X_WB -> the 36 numbers of
// geometry_msgs/PoseWithCovariance (row-major over [x, y, z, rot x, rot y, rot z] of map, ENU).
std::array<double, 36> ros_pose_covariance(const Matrix6d& P_att_pos_ned, const Pose3& X_WB);

// The estimate as nav_msgs/Odometry: header map, child base_link; pose in map, twist in base_link
// (FLU), covariances from NavState::covariance ([p, dtheta, v, w], NED/FRD). `out` keeps its strings.
void fill_odometry(const NavState& nav, rm::nav_msgs::Odometry& out);

// tau_B = [X, Y, Z, N] (FRD, N and N m) -> geometry_msgs/Wrench in base_link (FLU).
rm::geometry_msgs::Wrench to_ros_wrench(const Wrench4& tau_B);

// The continuous odom frame of REP-105: odom -> base_link integrates the estimate's body velocity
// (v_F, w_F in base_link) from the first valid estimate, so it never jumps when a tag correction
// moves the estimate; map -> odom = (map -> base_link) * (odom -> base_link)^-1 absorbs every
// correction (and the integration's drift). At the first update odom coincides with map.
class OdomFrame {
 public:
  // X_MB: map -> base_link at t; v_F_m_s, w_F_rad_s: body velocity in base_link (FLU).
  void update(Time t, const Pose3& X_MB, const Eigen::Vector3d& v_F_m_s, const Eigen::Vector3d& w_F_rad_s);
  bool initialized() const { return initialized_; }
  const Pose3& X_OB() const { return X_OB_; }  // odom -> base_link
  const Pose3& X_MO() const { return X_MO_; }  // map -> odom

 private:
  bool initialized_ = false;
  Time last_ = 0;
  Eigen::Vector3d v_F_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_F_ = Eigen::Vector3d::Zero();
  Pose3 X_OB_ = Pose3::Identity();
  Pose3 X_MO_ = Pose3::Identity();
};

}  // namespace netpen::rosbridge
