#include "netpen/rosbridge/conversions.hpp"

namespace netpen::rosbridge {
namespace {

template <int N>
std::array<double, N * N> row_major(const Eigen::Matrix<double, N, N>& M) {
  std::array<double, N * N> a{};
  for (int r = 0; r < N; ++r) {
    for (int c = 0; c < N; ++c) a[static_cast<std::size_t>(r * N + c)] = M(r, c);
  }
  return a;
}

// The rotation vector w dt as a rotation matrix (exact for any angle).
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

}  // namespace

rm::geometry_msgs::Pose to_ros_pose(const Pose3& X) {
  const Eigen::Quaterniond q(X.linear());
  rm::geometry_msgs::Pose p;
  p.position = {X.translation().x(), X.translation().y(), X.translation().z()};
  p.orientation = {q.x(), q.y(), q.z(), q.w()};
  return p;
}

rm::geometry_msgs::Transform to_ros_transform(const Pose3& X) {
  const Eigen::Quaterniond q(X.linear());
  rm::geometry_msgs::Transform t;
  t.translation = {X.translation().x(), X.translation().y(), X.translation().z()};
  t.rotation = {q.x(), q.y(), q.z(), q.w()};
  return t;
}

rm::geometry_msgs::Vector3 to_ros_vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Pose3 map_base_link(const NavState& nav) { return body_pose_ned_to_enu(make_pose(nav.q_WB, nav.p_WB_m)); }

Pose3 sensor_in_base_link(const Pose3& X_BS) {
  // R_BF() is R_FB too (an involution): the FLU body's axes in FRD and back.
  return make_pose(R_BF() * X_BS.linear(), R_BF() * X_BS.translation());
}

std::array<double, 36> ros_pose_covariance(const Matrix6d& P_att_pos_ned, const Pose3& X_WB) {
  const Pose3 X_EF = body_pose_ned_to_enu(X_WB);
  const Matrix6d P_enu = body_pose_covariance_ned_to_enu(P_att_pos_ned);
  return row_major<6>(pose_covariance_to_ros_layout(P_enu, X_EF.linear()));
}

void fill_odometry(const NavState& nav, rm::nav_msgs::Odometry& out) {
  const Pose3 X_WB = make_pose(nav.q_WB, nav.p_WB_m);
  out.header.stamp = ros_time(nav.stamp);
  out.header.frame_id = "map";
  out.child_frame_id = "base_link";
  out.pose.pose = to_ros_pose(body_pose_ned_to_enu(X_WB));
  // NavState's order is [p, dtheta, v, w]; the pose conversion takes [dtheta, p].
  Matrix6d P = Matrix6d::Zero();
  P.block<3, 3>(0, 0) = nav.covariance.block<3, 3>(3, 3);
  P.block<3, 3>(0, 3) = nav.covariance.block<3, 3>(3, 0);
  P.block<3, 3>(3, 0) = nav.covariance.block<3, 3>(0, 3);
  P.block<3, 3>(3, 3) = nav.covariance.block<3, 3>(0, 0);
  out.pose.covariance = ros_pose_covariance(P, X_WB);
  const Eigen::Matrix3d R_FB = R_BF();
  out.twist.twist.linear = to_ros_vector(R_FB * nav.v_B_m_s);
  out.twist.twist.angular = to_ros_vector(R_FB * nav.w_B_rad_s);
  Matrix6d J = Matrix6d::Zero();
  J.block<3, 3>(0, 0) = R_FB;
  J.block<3, 3>(3, 3) = R_FB;
  const Matrix6d Pt = nav.covariance.block<6, 6>(6, 6);
  out.twist.covariance = row_major<6>(J * Pt * J.transpose());
}

rm::geometry_msgs::Wrench to_ros_wrench(const Wrench4& tau_B) {
  const Eigen::Matrix3d R_FB = R_BF();
  rm::geometry_msgs::Wrench w;
  w.force = to_ros_vector(R_FB * tau_B.head<3>());
  w.torque = to_ros_vector(R_FB * Eigen::Vector3d(0.0, 0.0, tau_B(3)));
  return w;
}

void OdomFrame::update(Time t, const Pose3& X_MB, const Eigen::Vector3d& v_F_m_s, const Eigen::Vector3d& w_F_rad_s) {
  if (!initialized_) {
    initialized_ = true;
    X_OB_ = X_MB;  // odom starts where map is
  } else if (t > last_) {
    // Trapezoidal body velocity over the step; translation along the mid-step attitude.
    const double dt = to_seconds(t - last_);
    const Eigen::Vector3d v = 0.5 * (v_F_ + v_F_m_s);
    const Eigen::Vector3d w = 0.5 * (w_F_ + w_F_rad_s);
    const Eigen::Matrix3d R0 = X_OB_.linear();
    const Eigen::Vector3d p = X_OB_.translation() + R0 * exp_so3(0.5 * dt * w) * v * dt;
    Eigen::Matrix3d R = R0 * exp_so3(dt * w);
    R = Eigen::Quaterniond(R).normalized().toRotationMatrix();  // keep it orthonormal over long runs
    X_OB_ = make_pose(R, p);
  }
  last_ = t;
  v_F_ = v_F_m_s;
  w_F_ = w_F_rad_s;
  X_MO_ = X_MB * X_OB_.inverse();
}

}  // namespace netpen::rosbridge
