#pragma once
// A closed-form test trajectory and seeded sensor models, independent of the simulator and of
// the EKF: positions and Euler angles are sums of sinusoids, so velocity, acceleration, body
// rate (from the ZYX Euler-rate relation) and specific force all follow analytically.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"

namespace netpen::estimation::test {

inline constexpr double kG = 9.81;

struct Truth {
  double t = 0.0;
  Eigen::Vector3d p_W, v_W, a_W;
  Eigen::Matrix3d R_WB;
  Eigen::Vector3d w_B;  // body rate
  Eigen::Vector3d f_B;  // specific force at the body origin
};

// A tank-like lap: an ellipse of 0.8 x 0.5 m at ~0.1 m/s, a slow depth wave and small roll/pitch
// oscillations, with yaw swinging around the net-facing direction. speed_scale = 0 holds still.
struct Trajectory {
  double speed_scale = 1.0;
  Eigen::Vector3d center{1.2, 0.8, 0.3};
  double ax = 0.8, ay = 0.5, az = 0.05;
  double w = 0.15, wz = 0.3;
  double roll_a = 0.03, pitch_a = 0.02, yaw0 = 0.4, yaw_a = 0.3;
  double wr = 0.7, wp = 0.5, wy = 0.2;

  Truth at(double t) const {
    const double s = speed_scale;
    Truth x;
    x.t = t;
    const double c = std::cos(w * t), sn = std::sin(w * t), cz = std::cos(wz * t), sz = std::sin(wz * t);
    x.p_W = center + s * Eigen::Vector3d(ax * c, ay * sn, az * sz);
    x.v_W = s * Eigen::Vector3d(-ax * w * sn, ay * w * c, az * wz * cz);
    x.a_W = s * Eigen::Vector3d(-ax * w * w * c, -ay * w * w * sn, -az * wz * wz * sz);
    const double phi = s * roll_a * std::sin(wr * t), dphi = s * roll_a * wr * std::cos(wr * t);
    const double th = s * pitch_a * std::sin(wp * t + 0.5), dth = s * pitch_a * wp * std::cos(wp * t + 0.5);
    const double psi = yaw0 + s * yaw_a * std::sin(wy * t), dpsi = s * yaw_a * wy * std::cos(wy * t);
    x.R_WB = rotation_from_rpy(phi, th, psi);
    // Body rate from Euler rates (Fossen 2.40 inverted): w = [dphi - dpsi s(th), ...].
    x.w_B = Eigen::Vector3d(dphi - dpsi * std::sin(th), dth * std::cos(phi) + dpsi * std::cos(th) * std::sin(phi),
                            -dth * std::sin(phi) + dpsi * std::cos(th) * std::cos(phi));
    x.f_B = x.R_WB.transpose() * (x.a_W - Eigen::Vector3d(0, 0, kG));
    return x;
  }
};

struct SensorNoise {
  double gyro_density = 2e-4;     // rad/s/sqrt(Hz)
  double accel_density = 2e-3;    // m/s^2/sqrt(Hz)
  double gyro_rw = 2e-5;          // rad/s^2/sqrt(Hz)
  double accel_rw = 2e-4;         // m/s^3/sqrt(Hz)
  Eigen::Vector3d gyro_bias0{0.004, -0.003, 0.005};
  Eigen::Vector3d accel_bias0{0.03, -0.02, 0.04};
  double depth_std = 0.002;
  double dvl_std = 0.005;
  double pose_pos_std = 0.01;
  double pose_rot_std = 0.01;
};

struct Extrinsics {
  Pose3 X_BI = Pose3::Identity();
  Pose3 X_BD = Pose3::Identity();
  Pose3 X_BG = Pose3::Identity();
  Eigen::Vector3d depth_lever_B = Eigen::Vector3d::Zero();
};

// A message with the time the onboard stack receives it.
struct Delivery {
  Time at = 0;
  int order = 0;  // tie-break: generation order
  int kind = 0;   // 0 imu, 1 depth, 2 dvl, 3 pose
  ImuSample imu;
  DepthSample depth;
  DvlSample dvl;
  RigPoseMeasurement pose;
};

// Hands one message to a filter (estimation::Ekf, or anything with the same four calls).
template <class Filter>
void feed(Filter& filter, const Delivery& d) {
  switch (d.kind) {
    case 0: filter.add_imu(d.imu); break;
    case 1: filter.add_depth(d.depth); break;
    case 2: filter.add_dvl(d.dvl); break;
    default: filter.add_rig_pose(d.pose); break;
  }
}

struct Script {
  double duration_s = 30.0;
  double imu_hz = 200.0, depth_hz = 50.0, dvl_hz = 10.0, pose_hz = 20.0;
  bool imu = true, depth = true, dvl = false, pose = true;
  double pose_latency_s = 0.0;
  double dropout_start_s = -1.0, dropout_end_s = -1.0;  // no poses captured inside
  unsigned seed = 1;
};

inline Time to_time(double s) { return from_seconds(s); }

// Samples every sensor along the trajectory; returns the messages in delivery order.
inline std::vector<Delivery> make_messages(const Trajectory& traj, const SensorNoise& n, const Extrinsics& e,
                                           const Script& sc, std::vector<Eigen::Vector3d>* gyro_bias_truth = nullptr) {
  // One stream per sensor, so that switching a sensor on leaves the others' noise unchanged.
  std::mt19937_64 rng;
  std::normal_distribution<double> N(0.0, 1.0);
  auto nv = [&]() { return Eigen::Vector3d(N(rng), N(rng), N(rng)); };
  auto stream = [&](unsigned k) {
    rng.seed(1000003ULL * sc.seed + k);
    N.reset();
  };
  std::vector<Delivery> out;
  int order = 0;
  const Eigen::Matrix3d R_IB = e.X_BI.linear().transpose();
  const Eigen::Matrix3d R_DB = e.X_BD.linear().transpose();

  stream(0);
  if (sc.imu) {
    const double dt = 1.0 / sc.imu_hz;
    Eigen::Vector3d bg = n.gyro_bias0, ba = n.accel_bias0;
    const int count = static_cast<int>(sc.duration_s * sc.imu_hz);
    for (int k = 0; k <= count; ++k) {
      const double t = k * dt;
      const Truth x = traj.at(t);
      Delivery d;
      d.kind = 0;
      d.at = to_time(t);
      d.imu.stamp = d.at;
      // IMU at its mounting point: lever-arm terms from the analytic rate; zero in most tests.
      const Eigen::Vector3d r = e.X_BI.translation();
      const Eigen::Vector3d f_I = x.f_B + x.w_B.cross(x.w_B.cross(r));
      d.imu.gyro_rad_s = R_IB * x.w_B + bg + n.gyro_density * std::sqrt(sc.imu_hz) * nv();
      d.imu.accel_m_s2 = R_IB * f_I + ba + n.accel_density * std::sqrt(sc.imu_hz) * nv();
      if (gyro_bias_truth) gyro_bias_truth->push_back(bg);
      bg += n.gyro_rw * std::sqrt(dt) * nv();
      ba += n.accel_rw * std::sqrt(dt) * nv();
      d.order = order++;
      out.push_back(d);
    }
  }
  stream(1);
  if (sc.depth) {
    const int count = static_cast<int>(sc.duration_s * sc.depth_hz);
    for (int k = 0; k <= count; ++k) {
      const double t = k / sc.depth_hz + 0.0013;  // not aligned with the IMU
      const Truth x = traj.at(t);
      Delivery d;
      d.kind = 1;
      d.at = to_time(t);
      d.depth.stamp = d.at;
      d.depth.depth_m = (x.p_W + x.R_WB * e.depth_lever_B).z() + n.depth_std * N(rng);
      d.order = order++;
      out.push_back(d);
    }
  }
  stream(2);
  if (sc.dvl) {
    const int count = static_cast<int>(sc.duration_s * sc.dvl_hz);
    for (int k = 0; k <= count; ++k) {
      const double t = k / sc.dvl_hz + 0.0021;
      const Truth x = traj.at(t);
      Delivery d;
      d.kind = 2;
      d.at = to_time(t);
      d.dvl.stamp = d.at;
      d.dvl.valid = true;
      const Eigen::Vector3d v_B = x.R_WB.transpose() * x.v_W;
      d.dvl.velocity_m_s = R_DB * (v_B + x.w_B.cross(e.X_BD.translation())) + n.dvl_std * nv();
      d.order = order++;
      out.push_back(d);
    }
  }
  stream(3);
  if (sc.pose) {
    const int count = static_cast<int>(sc.duration_s * sc.pose_hz);
    for (int k = 0; k <= count; ++k) {
      const double t = k / sc.pose_hz + 0.0007;
      const Eigen::Vector3d n_rot = n.pose_rot_std * nv();
      const Eigen::Vector3d n_pos = n.pose_pos_std * nv();
      if (t >= sc.dropout_start_s && t < sc.dropout_end_s) continue;
      const Truth x = traj.at(t);
      const Pose3 X_WG = make_pose(x.R_WB, x.p_W) * e.X_BG;
      Delivery d;
      d.kind = 3;
      d.pose.capture_stamp = to_time(t);
      d.pose.delivery_stamp = to_time(t + sc.pose_latency_s);
      d.at = d.pose.delivery_stamp;
      d.pose.X_WG = make_pose(X_WG.linear() * so3_exp(n_rot), X_WG.translation() + n_pos);
      d.pose.covariance = Matrix6d::Zero();
      d.pose.covariance.diagonal() << Eigen::Vector3d::Constant(n.pose_rot_std * n.pose_rot_std),
          Eigen::Vector3d::Constant(n.pose_pos_std * n.pose_pos_std);
      d.pose.tags_used = 2;
      d.order = order++;
      out.push_back(d);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Delivery& a, const Delivery& b) {
    return a.at != b.at ? a.at < b.at : a.order < b.order;
  });
  return out;
}

}  // namespace netpen::estimation::test
