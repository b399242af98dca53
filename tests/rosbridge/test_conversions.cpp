// rosbridge conversions against derivations that do not use core/frames.hpp: the axes of a known
// NED/FRD attitude written out by hand in ENU/FLU, REP-103 sign conventions, and the continuous
// odom frame's invariants.
#include <cmath>

#include <gtest/gtest.h>

#include "netpen/rosbridge/conversions.hpp"

namespace netpen::rosbridge {
namespace {

constexpr double kPi = 3.14159265358979323846;

NavState nav_with(double yaw_ned, double pitch_ned, const Eigen::Vector3d& p_ned) {
  NavState s;
  s.valid = true;
  s.stamp = 1'500'000'000;
  s.p_WB_m = p_ned;
  s.q_WB = Eigen::AngleAxisd(yaw_ned, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch_ned, Eigen::Vector3d::UnitY());
  s.covariance.setZero();
  return s;
}

TEST(RosbridgeConversions, KnownYawGivesTheEnuQuaternion) {
  // Heading 30 deg east of north (NED yaw +30 deg) is 60 deg counter-clockwise from east (ENU yaw).
  rm::nav_msgs::Odometry o;
  fill_odometry(nav_with(30.0 * kPi / 180.0, 0.0, {1, 2, 3}), o);
  const auto& q = o.pose.pose.orientation;
  EXPECT_NEAR(q.x, 0.0, 1e-12);
  EXPECT_NEAR(q.y, 0.0, 1e-12);
  EXPECT_NEAR(std::abs(q.z), std::sin(30.0 * kPi / 180.0), 1e-12);  // half of 60 deg
  EXPECT_NEAR(std::abs(q.w), std::cos(30.0 * kPi / 180.0), 1e-12);
  EXPECT_GT(q.z * q.w, 0.0);  // counter-clockwise about up
  // North 1, east 2, down 3 -> east 2, north 1, up -3.
  EXPECT_DOUBLE_EQ(o.pose.pose.position.x, 2.0);
  EXPECT_DOUBLE_EQ(o.pose.pose.position.y, 1.0);
  EXPECT_DOUBLE_EQ(o.pose.pose.position.z, -3.0);
  EXPECT_EQ(o.header.frame_id, "map");
  EXPECT_EQ(o.child_frame_id, "base_link");
  EXPECT_EQ(o.header.stamp.sec, 1);
  EXPECT_EQ(o.header.stamp.nanosec, 500'000'000u);
}

TEST(RosbridgeConversions, NoseUpPitchPointsBaseLinkXUpward) {
  // Facing north, nose 20 deg up: base_link x points north and up, y (left) points west.
  const double th = 20.0 * kPi / 180.0;
  const Pose3 X = map_base_link(nav_with(0.0, th, {0, 0, 0}));
  const Eigen::Vector3d x = X.linear().col(0), y = X.linear().col(1), z = X.linear().col(2);
  EXPECT_TRUE(x.isApprox(Eigen::Vector3d(0, std::cos(th), std::sin(th)), 1e-12)) << x.transpose();
  EXPECT_TRUE(y.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12)) << y.transpose();
  EXPECT_TRUE(z.isApprox(Eigen::Vector3d(0, -std::sin(th), std::cos(th)), 1e-12)) << z.transpose();
}

TEST(RosbridgeConversions, TwistAndWrenchInFlu) {
  NavState s = nav_with(0.3, 0.0, {0, 0, 0});
  s.v_B_m_s = {1.0, 0.5, 0.2};   // forward, right, down
  s.w_B_rad_s = {0.0, 0.0, 0.3}; // turning right (clockwise seen from above)
  rm::nav_msgs::Odometry o;
  fill_odometry(s, o);
  EXPECT_DOUBLE_EQ(o.twist.twist.linear.x, 1.0);
  EXPECT_DOUBLE_EQ(o.twist.twist.linear.y, -0.5);  // left is positive
  EXPECT_DOUBLE_EQ(o.twist.twist.linear.z, -0.2);  // up is positive
  EXPECT_DOUBLE_EQ(o.twist.twist.angular.z, -0.3);
  const rm::geometry_msgs::Wrench w = to_ros_wrench(Wrench4(10, 5, 2, 1));
  EXPECT_DOUBLE_EQ(w.force.x, 10);
  EXPECT_DOUBLE_EQ(w.force.y, -5);
  EXPECT_DOUBLE_EQ(w.force.z, -2);
  EXPECT_DOUBLE_EQ(w.torque.x, 0);
  EXPECT_DOUBLE_EQ(w.torque.y, 0);
  EXPECT_DOUBLE_EQ(w.torque.z, -1);
}

TEST(RosbridgeConversions, CovarianceLandsOnTheRosAxes) {
  // NavState order [p, dtheta, v, w]: north, east, down variances 1, 4, 9; roll 0.01, pitch 0.04,
  // yaw 0.25; surge 0.5, sway 0.6.
  for (const double yaw_deg : {0.0, 90.0}) {
    NavState s = nav_with(yaw_deg * kPi / 180.0, 0.0, {0, 0, 0});
    s.covariance.diagonal().head<8>() << 1, 4, 9, 0.01, 0.04, 0.25, 0.5, 0.6;
    rm::nav_msgs::Odometry o;
    fill_odometry(s, o);
    const auto& c = o.pose.covariance;
    EXPECT_NEAR(c[0], 4.0, 1e-12);   // ENU x = east
    EXPECT_NEAR(c[7], 1.0, 1e-12);   // ENU y = north
    EXPECT_NEAR(c[14], 9.0, 1e-12);  // up
    EXPECT_NEAR(c[35], 0.25, 1e-12); // yaw about up
    // Roll is about body x: north when facing north (ENU y), east when facing east (ENU x).
    EXPECT_NEAR(c[21], yaw_deg == 0.0 ? 0.04 : 0.01, 1e-12);
    EXPECT_NEAR(c[28], yaw_deg == 0.0 ? 0.01 : 0.04, 1e-12);
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        if (i != j) {
          EXPECT_NEAR(c[static_cast<std::size_t>(6 * i + j)], 0.0, 1e-12) << i << "," << j;
        }
      }
    }
    EXPECT_NEAR(o.twist.covariance[0], 0.5, 1e-12);  // body axes: forward stays forward
    EXPECT_NEAR(o.twist.covariance[7], 0.6, 1e-12);  // right -> left: the variance is the same
  }
}

TEST(RosbridgeConversions, OpticalCameraUnderBaseLink) {
  // A camera 0.2 m forward, 0.1 m right, looking forward (optical: x right, y down, z forward), in FRD.
  Eigen::Matrix3d R_BC;
  R_BC.col(0) = Eigen::Vector3d(0, 1, 0);
  R_BC.col(1) = Eigen::Vector3d(0, 0, 1);
  R_BC.col(2) = Eigen::Vector3d(1, 0, 0);
  const Pose3 X = sensor_in_base_link(make_pose(R_BC, Eigen::Vector3d(0.2, 0.1, 0.0)));
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0.2, -0.1, 0.0)));
  EXPECT_TRUE(X.linear().col(0).isApprox(Eigen::Vector3d(0, -1, 0)));  // right = -left
  EXPECT_TRUE(X.linear().col(1).isApprox(Eigen::Vector3d(0, 0, -1)));  // down = -up
  EXPECT_TRUE(X.linear().col(2).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
}

Pose3 planar(double x, double y, double yaw) {
  return make_pose(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d(x, y, -1.0));
}

TEST(RosbridgeConversions, OdomIntegratesAnArc) {
  // Forward 0.5 m/s, turning left 0.2 rad/s for 5 s: a circle of radius 2.5 m through the start.
  OdomFrame f;
  const double v = 0.5, w = 0.2;
  for (int k = 0; k <= 250; ++k) {
    f.update(static_cast<Time>(k) * 20'000'000, planar(3, 4, 0.1), {v, 0, 0}, {0, 0, w});
  }
  const double T = 5.0, r = v / w;
  // Odom started at the first map pose planar(3, 4, 0.1): the arc, rotated by 0.1 and shifted.
  const Eigen::Vector3d arc(r * std::sin(w * T), r * (1 - std::cos(w * T)), 0.0);
  const Eigen::Vector3d want = Eigen::Vector3d(3, 4, -1) + Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) * arc;
  EXPECT_LT((f.X_OB().translation() - want).norm(), 1e-5) << f.X_OB().translation().transpose();
  EXPECT_TRUE(f.X_OB().linear().isApprox(planar(0, 0, 0.1 + w * T).linear(), 1e-9));
}

TEST(RosbridgeConversions, AStepInTheMapPoseDoesNotMoveOdomToBaseLink) {
  OdomFrame a, b;
  const Eigen::Vector3d v(0.3, 0.05, 0.0), w(0.0, 0.0, 0.1);
  for (int k = 0; k <= 100; ++k) {
    const Time t = static_cast<Time>(k) * 20'000'000;
    const Pose3 X = planar(0.3 * 0.02 * k, 0.0, 0.002 * k);
    // b's map pose jumps by 0.5 m and 5 deg at k = 50 (a tag correction); a's does not.
    const Pose3 jump = k >= 50 ? planar(0.5, -0.2, 5.0 * kPi / 180.0) * planar(0, 0, 0) : Pose3::Identity();
    a.update(t, X, v, w);
    b.update(t, jump * X, v, w);
    EXPECT_TRUE(a.X_OB().isApprox(b.X_OB(), 1e-12)) << "k=" << k;  // odom -> base_link never jumps
    EXPECT_TRUE((b.X_MO() * b.X_OB()).isApprox(jump * X, 1e-12));  // map -> odom -> base_link = map -> base_link
  }
  EXPECT_FALSE(a.X_MO().isApprox(b.X_MO(), 1e-6));  // the correction went into map -> odom
}

}  // namespace
}  // namespace netpen::rosbridge
