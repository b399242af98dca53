// Ekf against a closed-form trajectory (tests/estimation/synthetic.hpp): accuracy, biases,
// dropout with and without DVL, NEES consistency over 20 seeds, latency, bad input and resets.
// Figures are printed so that a run can be compared with the acceptance numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <vector>

#include "netpen/core/angles.hpp"
#include "netpen/estimation/consistency.hpp"
#include "netpen/estimation/ekf.hpp"
#include "optimal_bound.hpp"
#include "synthetic.hpp"

namespace netpen::estimation {
namespace {

using test::Delivery;
using test::feed;
using test::Extrinsics;
using test::Script;
using test::SensorNoise;
using test::Trajectory;
using test::Truth;

// Filter parameters matching the simulated sensors (what a tuned config would hold).
EkfParams matched_params(const SensorNoise& n, const Extrinsics& e) {
  EkfParams p;
  p.history_length_s = 0.5;
  p.history_capacity = 400;
  p.imu.X_BI = e.X_BI;
  p.imu.gyro_noise_density_rad_s_sqrt_hz = n.gyro_density;
  p.imu.accel_noise_density_m_s2_sqrt_hz = n.accel_density;
  p.imu.gyro_bias_random_walk_rad_s2_sqrt_hz = n.gyro_rw;
  p.imu.accel_bias_random_walk_m_s3_sqrt_hz = n.accel_rw;
  p.depth.p_BP_m = e.depth_lever_B;
  p.depth.noise_std_m = n.depth_std;
  p.dvl.X_BD = e.X_BD;
  p.dvl.noise_std_m_s = Eigen::Vector3d::Constant(n.dvl_std);
  p.rig_pose.X_BG = e.X_BG;
  p.rig_pose.min_position_std_m = 0.0;
  p.rig_pose.min_attitude_std_rad = 0.0;
  p.initial.gyro_bias_std_rad_s = Eigen::Vector3d::Constant(0.01);
  p.initial.accel_bias_std_m_s2 = Eigen::Vector3d::Constant(0.1);
  p.gravity_alignment.enabled = false;  // the moving tests have no quiet stretches to trust
  return p;
}

// Non-trivial mounting: a rotated IMU, an offset and rotated DVL and camera rig, a depth
// sensor off the body origin.
Extrinsics mounted() {
  Extrinsics e;
  e.X_BI = make_pose(rotation_from_rpy(kPi, 0.0, 0.5 * kPi), Eigen::Vector3d::Zero());
  e.X_BD = make_pose(rotation_from_rpy(0.0, 0.0, 0.25 * kPi), Eigen::Vector3d(-0.1, 0.05, 0.12));
  e.X_BG = make_pose(rotation_from_rpy(-0.5 * kPi, 0.0, -0.5 * kPi), Eigen::Vector3d(0.2, 0.0, 0.05));
  e.depth_lever_B = Eigen::Vector3d(-0.15, 0.08, -0.05);
  return e;
}

struct RunResult {
  std::vector<double> t, pos_err, vel_err, yaw_err, nees_pos;
  double pos_rmse = 0, vel_rmse = 0, yaw_rmse = 0;
  double meas_pos_rmse = 0;  // of the body positions implied by the raw rig poses
  double horiz_pos_rmse = 0, horiz_vel_rmse = 0;  // per horizontal axis (x, y), world frame
  EkfStats stats;
  Eigen::Vector3d gyro_bias_est = Eigen::Vector3d::Zero(), gyro_bias_true = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_est = Eigen::Vector3d::Zero();
};

// Feeds every message in delivery order and compares state() after each IMU sample with truth.
RunResult run(const Trajectory& traj, const SensorNoise& n, const Extrinsics& e, const Script& sc,
              const EkfParams& params, double settle_s = 5.0) {
  std::vector<Eigen::Vector3d> bg_truth;
  const std::vector<Delivery> msgs = test::make_messages(traj, n, e, sc, &bg_truth);
  Ekf ekf(params);
  RunResult out;
  double se_p = 0, se_v = 0, se_y = 0, se_m = 0, se_hp = 0, se_hv = 0;
  int cnt = 0, cnt_m = 0;
  for (const Delivery& d : msgs) {
    feed(ekf, d);
    if (d.kind == 3 && to_seconds(d.pose.capture_stamp) >= settle_s) {
      const Pose3 X_WB = d.pose.X_WG * e.X_BG.inverse();
      se_m += (X_WB.translation() - traj.at(to_seconds(d.pose.capture_stamp)).p_W).squaredNorm();
      ++cnt_m;
    }
    const bool output = sc.imu ? d.kind == 0 : d.kind == 1;  // the output rate
    if (!output || !ekf.initialized()) continue;
    const NavState s = ekf.state();
    const Truth x = traj.at(to_seconds(s.stamp));
    const Eigen::Vector3d ep = s.p_WB_m - x.p_W;
    const Eigen::Vector3d ev = s.v_B_m_s - x.R_WB.transpose() * x.v_W;
    const double ey = angle_diff(s.eta()(3), yaw_from_rotation(x.R_WB));
    out.t.push_back(to_seconds(s.stamp));
    out.pos_err.push_back(ep.norm());
    out.vel_err.push_back(ev.norm());
    out.yaw_err.push_back(ey);
    out.nees_pos.push_back(ep.dot(s.covariance.block<3, 3>(0, 0).ldlt().solve(ep)));
    if (to_seconds(s.stamp) >= settle_s) {
      se_p += ep.squaredNorm();
      se_v += ev.squaredNorm();
      se_y += ey * ey;
      se_hp += ep.head<2>().squaredNorm();
      se_hv += (s.q_WB * s.v_B_m_s - x.v_W).head<2>().squaredNorm();
      ++cnt;
    }
  }
  out.pos_rmse = std::sqrt(se_p / std::max(cnt, 1));
  out.vel_rmse = std::sqrt(se_v / std::max(cnt, 1));
  out.yaw_rmse = std::sqrt(se_y / std::max(cnt, 1));
  out.meas_pos_rmse = std::sqrt(se_m / std::max(cnt_m, 1));
  out.horiz_pos_rmse = std::sqrt(se_hp / std::max(2 * cnt, 1));
  out.horiz_vel_rmse = std::sqrt(se_hv / std::max(2 * cnt, 1));
  out.stats = ekf.stats();
  out.gyro_bias_est = ekf.gyro_bias_rad_s();
  if (!bg_truth.empty()) out.gyro_bias_true = bg_truth.back();
  out.accel_bias_est = ekf.accel_bias_m_s2();
  return out;
}

// Error at the sample closest to time t.
double at_time(const RunResult& r, const std::vector<double>& v, double t) {
  std::size_t best = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    if (std::abs(r.t[k] - t) < std::abs(r.t[best] - t)) best = k;
  }
  return v[best];
}

// ---- the test generator itself ---------------------------------------------------------------

TEST(Synthetic, AnalyticRateAndAccelerationMatchFiniteDifferences) {
  const Trajectory traj;
  const double h = 1e-5;
  for (double t : {0.3, 4.1, 17.9}) {
    const Truth a = traj.at(t - h), b = traj.at(t + h), x = traj.at(t);
    const Eigen::Vector3d w_fd = so3_log(a.R_WB.transpose() * b.R_WB) / (2 * h);
    EXPECT_LT((w_fd - x.w_B).norm(), 1e-7);
    EXPECT_LT(((b.v_W - a.v_W) / (2 * h) - x.a_W).norm(), 1e-7);
    EXPECT_LT(((b.p_W - a.p_W) / (2 * h) - x.v_W).norm(), 1e-7);
  }
  // Resting: the IMU reads (0, 0, -g) in FRD.
  Trajectory still;
  still.speed_scale = 0.0;
  still.yaw0 = 0.0;
  EXPECT_LT((still.at(3.0).f_B - Eigen::Vector3d(0, 0, -test::kG)).norm(), 1e-12);
}

// ---- accuracy --------------------------------------------------------------------------------

TEST(Ekf, TankMotionAccuracyAt200Hz) {
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e = mounted();
  Script sc;
  sc.duration_s = 40.0;
  const RunResult r = run(traj, n, e, sc, matched_params(n, e));
  std::printf("[tank] pos RMSE %.4f m (raw poses %.4f m), vel RMSE %.4f m/s, yaw RMSE %.4f rad\n", r.pos_rmse,
              r.meas_pos_rmse, r.vel_rmse, r.yaw_rmse);
  EXPECT_LE(r.pos_rmse, r.meas_pos_rmse);
  EXPECT_LT(r.vel_rmse, 0.01);
  EXPECT_LT(r.yaw_rmse, 0.01);
  EXPECT_EQ(r.stats.resets, 0);
  EXPECT_EQ(r.stats.of(Sensor::kRigPose).rejected_outlier, 0);
  EXPECT_GT(r.stats.of(Sensor::kRigPose).accepted, 700);
}

TEST(Ekf, EstimatesGyroAndAccelBias) {
  const Trajectory traj;
  SensorNoise n;
  n.gyro_rw = 1e-6;  // near-constant biases so the estimate can be compared with one value
  n.accel_rw = 1e-5;
  const Extrinsics e;  // IMU axes = body axes, so the biases compare directly
  Script sc;
  sc.duration_s = 60.0;
  EkfParams p = matched_params(n, e);
  const RunResult r = run(traj, n, e, sc, p);
  std::printf("[bias] gyro est %s true %s; accel est %s true %s\n",
              (std::to_string(r.gyro_bias_est.x()) + "," + std::to_string(r.gyro_bias_est.y()) + "," +
               std::to_string(r.gyro_bias_est.z())).c_str(),
              (std::to_string(r.gyro_bias_true.x()) + "," + std::to_string(r.gyro_bias_true.y()) + "," +
               std::to_string(r.gyro_bias_true.z())).c_str(),
              (std::to_string(r.accel_bias_est.x()) + "," + std::to_string(r.accel_bias_est.y()) + "," +
               std::to_string(r.accel_bias_est.z())).c_str(),
              (std::to_string(n.accel_bias0.x()) + "," + std::to_string(n.accel_bias0.y()) + "," +
               std::to_string(n.accel_bias0.z())).c_str());
  EXPECT_LT((r.gyro_bias_est - r.gyro_bias_true).norm(), 5e-4);   // true biases are ~7e-3
  EXPECT_LT((r.accel_bias_est - n.accel_bias0).norm(), 1e-2);     // true biases are ~5e-2
}

TEST(Ekf, ConvergesFromAWrongStart) {
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e;
  Script sc;
  sc.duration_s = 20.0;
  EkfParams p = matched_params(n, e);
  p.init_mode = InitMode::kInitialState;  // start 0.4 m and 0.3 rad off, not from a pose
  p.initial.p_WB_m = traj.at(0).p_W + Eigen::Vector3d(0.3, -0.2, 0.15);
  p.initial.rpy_rad = Eigen::Vector3d(0.1, -0.1, 0.4 + 0.3);
  p.initial.position_std_m = Eigen::Vector3d::Constant(0.5);
  p.initial.attitude_std_rad = Eigen::Vector3d::Constant(0.4);
  const RunResult r = run(traj, n, e, sc, p);
  std::printf("[converge] error at 0.1 s %.3f m, at 5 s %.4f m, RMSE after 5 s %.4f m\n", at_time(r, r.pos_err, 0.1),
              at_time(r, r.pos_err, 5.0), r.pos_rmse);
  EXPECT_GT(at_time(r, r.pos_err, 0.0), 0.3);
  EXPECT_LT(r.pos_rmse, 0.01);
  EXPECT_EQ(r.stats.resets, 0);
}

// ---- dropout ---------------------------------------------------------------------------------

TEST(Ekf, DropoutOfPosesWithAndWithoutDvl) {
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e = mounted();
  Script sc;
  sc.duration_s = 25.0;
  sc.dropout_start_s = 15.0;
  sc.dropout_end_s = 20.0;
  sc.dvl = false;
  const RunResult no_dvl = run(traj, n, e, sc, matched_params(n, e));
  sc.dvl = true;
  const RunResult with_dvl = run(traj, n, e, sc, matched_params(n, e));
  std::printf("[dropout] position error (m) during a 5 s pose dropout\n   t-15s   no DVL   with DVL\n");
  for (double dt = 0.0; dt <= 5.0; dt += 1.0) {
    std::printf("   %4.1f    %.4f   %.4f\n", dt, at_time(no_dvl, no_dvl.pos_err, 15.0 + dt),
                at_time(with_dvl, with_dvl.pos_err, 15.0 + dt));
  }
  const double end_with = at_time(with_dvl, with_dvl.pos_err, 19.99);
  EXPECT_LT(end_with, 0.05);
  EXPECT_LT(end_with, at_time(no_dvl, no_dvl.pos_err, 19.99));
  // Once the poses come back, both recover.
  EXPECT_LT(at_time(no_dvl, no_dvl.pos_err, 24.0), 0.02);
  EXPECT_EQ(no_dvl.stats.resets + with_dvl.stats.resets, 0);
}


TEST(Ekf, NeesIsConsistentOverTwentySeedsThroughADropout) {
  // Before the dropout, half-way and at its end: the covariance must grow as the error does,
  // dead-reckoning on the IMU alone and with the DVL.
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e = mounted();
  const std::vector<double> probes{10.0, 15.5, 17.0, 18.5, 19.9};
  const int seeds = 20;
  // 20 x (3-dof NEES) is chi-square with 60 dof: two-sided 95 % bounds on the average
  // (test_consistency checks the quantiles against the exact CDF and the tables: 40.48, 83.30).
  const NeesBounds bounds = average_nees_bounds(3, seeds, 0.95);
  for (const bool dvl : {false, true}) {
    std::vector<double> mean(probes.size(), 0.0);
    for (int seed = 1; seed <= seeds; ++seed) {
      Script sc;
      sc.duration_s = 20.0;
      sc.dropout_start_s = 15.0;
      sc.dropout_end_s = 20.0;
      sc.dvl = dvl;
      sc.seed = static_cast<unsigned>(seed);
      const RunResult r = run(traj, n, e, sc, matched_params(n, e));
      for (std::size_t k = 0; k < probes.size(); ++k) mean[k] += at_time(r, r.nees_pos, probes[k]) / seeds;
    }
    std::printf("[nees, %s] mean position NEES over %d seeds (95%% bounds [%.2f, %.2f]):", dvl ? "IMU+DVL" : "IMU only",
                seeds, bounds.lower, bounds.upper);
    for (std::size_t k = 0; k < probes.size(); ++k) std::printf(" t=%.1f:%.2f", probes[k], mean[k]);
    std::printf("\n");
    for (std::size_t k = 0; k < probes.size(); ++k) {
      EXPECT_GE(mean[k], bounds.lower) << "t=" << probes[k] << " dvl=" << dvl;
      EXPECT_LE(mean[k], bounds.upper) << "t=" << probes[k] << " dvl=" << dvl;
    }
  }
}

// ---- latency ---------------------------------------------------------------------------------

// 150 ms of camera latency against none. Everything older than the latency is fused exactly as
// if on time (see the replay test below); what latency costs is the last 150 ms of pure IMU (or
// IMU + DVL) prediction, which no causal filter can avoid. With the DVL that costs a few
// percent; with the IMU alone and 1 cm poses it costs ~20 % in this synthetic setting, because
// the velocity error times 150 ms is then a sizeable share of a ~5 mm position error.
TEST(Ekf, LatencyOf150msCostsAtMostTenPercentWithDvl) {
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e = mounted();
  for (const bool dvl : {true, false}) {
    Script sc;
    sc.duration_s = 30.0;
    sc.dvl = dvl;
    const RunResult r0 = run(traj, n, e, sc, matched_params(n, e));
    sc.pose_latency_s = 0.150;
    const RunResult r150 = run(traj, n, e, sc, matched_params(n, e));
    const double rise = r150.pos_rmse / r0.pos_rmse - 1.0;
    std::printf("[latency, %s] pos RMSE 0 ms %.4f m, 150 ms %.4f m (%+.1f %%); vel RMSE %.4f / %.4f m/s\n",
                dvl ? "IMU+DVL" : "IMU only", r0.pos_rmse, r150.pos_rmse, 100.0 * rise, r0.vel_rmse, r150.vel_rmse);
    EXPECT_LE(rise, dvl ? 0.10 : 0.25);
    EXPECT_LE(r150.pos_rmse, r150.meas_pos_rmse);
    EXPECT_LT(r150.vel_rmse, 0.01);
    EXPECT_GT(r150.stats.of(Sensor::kRigPose).delayed, 500);
    EXPECT_EQ(r150.stats.of(Sensor::kRigPose).too_old, 0);
    EXPECT_GT(r150.stats.rollbacks, 500);
  }
}

// Why the IMU-only case costs more than 10 %: it is what the information allows. The optimal
// linear filter for the same sensors (tests/estimation/optimal_bound.hpp, an independent Riccati
// computation with an exact discretisation) loses as much: with IMU + 1 cm poses at 20 Hz, the
// position and velocity errors at capture time are positively correlated, so extrapolating over
// 150 ms adds 2 tau P_pv + tau^2 P_vv to P_pp. The EKF must stay close to that bound at both
// latencies (its model neglects a few percent, see the header), and its latency cost must not
// exceed the bound's by more than that.
TEST(Ekf, LatencyCostWithoutDvlIsTheOptimalFiltersCost) {
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e;  // identity mounting: the bound's model
  const EkfParams p = matched_params(n, e);
  Script sc;
  sc.duration_s = 30.0;
  sc.dvl = false;
  const double settle_s = 5.0;
  auto bound = [&](double latency_s) {
    return test::optimal_axis_error(n, sc, latency_s, settle_s, p.initial.velocity_std_m_s.x(),
                                    p.initial.gyro_bias_std_rad_s.x(), p.initial.accel_bias_std_m_s2.x());
  };
  const test::AxisBound b0 = bound(0.0), b150 = bound(0.150);
  // One 30 s run has ~25 s of errors correlated over ~1 s: its RMSE scatters by ~10 %. Pool
  // several seeds (same seeds for both latencies, so the rise is compared like for like).
  const int seeds = 8;
  double mse0 = 0, mse150 = 0, vse0 = 0, vse150 = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    sc.seed = static_cast<unsigned>(seed);
    sc.pose_latency_s = 0.0;
    const RunResult r0 = run(traj, n, e, sc, p, settle_s);
    sc.pose_latency_s = 0.150;
    const RunResult r150 = run(traj, n, e, sc, p, settle_s);
    mse0 += r0.horiz_pos_rmse * r0.horiz_pos_rmse / seeds;
    mse150 += r150.horiz_pos_rmse * r150.horiz_pos_rmse / seeds;
    vse0 += r0.horiz_vel_rmse * r0.horiz_vel_rmse / seeds;
    vse150 += r150.horiz_vel_rmse * r150.horiz_vel_rmse / seeds;
  }
  const double ekf0 = std::sqrt(mse0), ekf150 = std::sqrt(mse150);
  const double rise_ekf = ekf150 / ekf0 - 1.0;
  const double rise_opt = b150.pos_rmse_m / b0.pos_rmse_m - 1.0;
  std::printf("[latency bound] per horizontal axis, IMU only, %d seeds: EKF %.4f -> %.4f m (%+.1f %%), optimal filter "
              "%.4f -> %.4f m (%+.1f %%); velocity EKF %.4f / %.4f, optimal %.4f / %.4f m/s\n",
              seeds, ekf0, ekf150, 100 * rise_ekf, b0.pos_rmse_m, b150.pos_rmse_m, 100 * rise_opt, std::sqrt(vse0),
              std::sqrt(vse150), b0.vel_rmse_m_s, b150.vel_rmse_m_s);
  // The bound itself: latency must cost the optimal filter more than the 10 % target here.
  EXPECT_GT(rise_opt, 0.10);
  for (const auto& [ekf, opt] : {std::pair{ekf0, b0.pos_rmse_m}, {ekf150, b150.pos_rmse_m}}) {
    EXPECT_LT(ekf, 1.10 * opt);
    EXPECT_GT(ekf, 0.90 * opt);
  }
  EXPECT_LT(rise_ekf, rise_opt + 0.05);
}

TEST(Ekf, LateMeasurementsReplayToTheSameEstimateAsTimelyOnes) {
  // Rolling back and re-applying must reproduce, for every instant older than the latency, the
  // estimate that the same measurements give when they arrive on time.
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e = mounted();
  Script sc;
  sc.duration_s = 8.0;
  sc.dvl = true;
  const EkfParams p = matched_params(n, e);
  std::map<Time, NavState> timely;
  {
    Ekf ekf(p);
    for (const Delivery& d : test::make_messages(traj, n, e, sc)) {
      feed(ekf, d);
      if (d.kind == 0 && ekf.initialized()) timely[d.imu.stamp] = ekf.state();
    }
  }
  sc.pose_latency_s = 0.150;
  Ekf ekf(p);
  double worst_p = 0.0, worst_v = 0.0;
  int compared = 0;
  for (const Delivery& d : test::make_messages(traj, n, e, sc)) {
    feed(ekf, d);
    if (d.kind != 0 || !ekf.initialized()) continue;
    const Time t_old = d.imu.stamp - from_seconds(0.2);
    const auto it = timely.find(t_old);
    if (it == timely.end()) continue;
    const NavState late = ekf.predict_to(t_old);
    ASSERT_TRUE(late.valid);
    worst_p = std::max(worst_p, (late.p_WB_m - it->second.p_WB_m).norm());
    worst_v = std::max(worst_v, (late.v_B_m_s - it->second.v_B_m_s).norm());
    ++compared;
  }
  std::printf("[replay] %d instants compared, worst difference %.3g m, %.3g m/s\n", compared, worst_p, worst_v);
  EXPECT_GT(compared, 1000);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_v, 1e-9);
}

// ---- other models and masks ------------------------------------------------------------------

TEST(Ekf, WithoutImuTheKinematicModelTracks) {
  const Trajectory traj;
  SensorNoise n;
  const Extrinsics e = mounted();
  Script sc;
  sc.duration_s = 30.0;
  sc.imu = false;
  sc.dvl = true;
  EkfParams p = matched_params(n, e);
  p.imu.enabled = false;
  p.kinematic.accel_noise_density_m_s2_sqrt_hz = 0.01;
  p.kinematic.angular_accel_noise_density_rad_s2_sqrt_hz = 0.02;
  const RunResult r = run(traj, n, e, sc, p);
  std::printf("[no-imu] pos RMSE %.4f m (raw %.4f), vel RMSE %.4f m/s, yaw RMSE %.4f rad\n", r.pos_rmse,
              r.meas_pos_rmse, r.vel_rmse, r.yaw_rmse);
  EXPECT_LE(r.pos_rmse, r.meas_pos_rmse);
  EXPECT_LT(r.vel_rmse, 0.01);
  EXPECT_EQ(r.stats.of(Sensor::kImu).received, 0);
}

TEST(Ekf, FourDofMaskWithRollPitchFromGravity) {
  // The paper's 4-DoF use: the pose updates x, y, z and yaw only; roll and pitch come from the
  // accelerometer while quiet. The vehicle rests, tilted, so gravity alignment engages.
  Trajectory traj;
  traj.speed_scale = 0.0;
  traj.yaw0 = 0.7;
  SensorNoise n;
  n.gyro_bias0.setZero();
  n.accel_bias0.setZero();
  Extrinsics e;
  Script sc;
  sc.duration_s = 15.0;
  EkfParams p = matched_params(n, e);
  p.rig_pose.mask.roll = p.rig_pose.mask.pitch = false;
  p.gravity_alignment.enabled = true;
  p.initial.accel_bias_std_m_s2 = Eigen::Vector3d::Constant(0.01);
  // The truth is level; start 0.1 rad off in roll and pitch that the pose does not correct.
  p.init_mode = InitMode::kInitialState;
  p.initial.p_WB_m = traj.at(0).p_W;
  p.initial.rpy_rad = Eigen::Vector3d(0.1, -0.1, 0.7);
  Ekf ekf(p);
  for (const Delivery& d : test::make_messages(traj, n, e, sc)) feed(ekf, d);
  const Eigen::Vector3d rpy = rpy_from_rotation(ekf.state().q_WB.toRotationMatrix());
  std::printf("[4dof] final rpy %.4f %.4f %.4f; gravity updates %lld\n", rpy.x(), rpy.y(), rpy.z(),
              static_cast<long long>(ekf.stats().of(Sensor::kGravity).accepted));
  EXPECT_LT(std::abs(rpy.x()), 0.01);
  EXPECT_LT(std::abs(rpy.y()), 0.01);
  EXPECT_LT(std::abs(angle_diff(rpy.z(), 0.7)), 0.01);
  EXPECT_GT(ekf.stats().of(Sensor::kGravity).accepted, 50);
}

TEST(Ekf, FourDofMaskWhileMovingUsesEulerResiduals) {
  // x, y, z, yaw from the pose while rolling and pitching: the Euler-residual path with
  // non-zero roll/pitch. Roll and pitch then come from the IMU alone (tilt shows up as
  // acceleration against the measured positions).
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e = mounted();
  Script sc;
  sc.duration_s = 30.0;
  EkfParams p = matched_params(n, e);
  p.rig_pose.mask.roll = p.rig_pose.mask.pitch = false;
  const RunResult r = run(traj, n, e, sc, p);
  std::printf("[4dof moving] pos RMSE %.4f m (raw %.4f), vel RMSE %.4f m/s, yaw RMSE %.4f rad\n", r.pos_rmse,
              r.meas_pos_rmse, r.vel_rmse, r.yaw_rmse);
  EXPECT_LE(r.pos_rmse, r.meas_pos_rmse);
  EXPECT_LT(r.vel_rmse, 0.01);
  EXPECT_LT(r.yaw_rmse, 0.01);
  EXPECT_EQ(r.stats.of(Sensor::kRigPose).rejected_outlier, 0);
}

TEST(Ekf, JosephAndSymmetricUpdatesAgree) {
  // Two algebraically equal covariance updates: the estimates must match to round-off level.
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e = mounted();
  Script sc;
  sc.duration_s = 10.0;
  sc.dvl = true;
  EkfParams p = matched_params(n, e);
  Ekf a(p);
  p.covariance_update = CovarianceUpdate::kJoseph;
  Ekf b(p);
  for (const Delivery& d : test::make_messages(traj, n, e, sc)) {
    feed(a, d);
    feed(b, d);
  }
  EXPECT_LT((a.state().p_WB_m - b.state().p_WB_m).norm(), 1e-6);
  EXPECT_LT((a.error_covariance() - b.error_covariance()).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Ekf, SelfInitialisesFromTheFirstDelayedPose) {
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e = mounted();
  Script sc;
  sc.duration_s = 1.0;
  sc.pose_latency_s = 0.1;
  EkfParams p = matched_params(n, e);
  Ekf ekf(p);
  const std::vector<Delivery> msgs = test::make_messages(traj, n, e, sc);
  Time first_capture = -1;
  for (const Delivery& d : msgs) {
    feed(ekf, d);
    if (d.kind == 3 && first_capture < 0) {
      first_capture = d.pose.capture_stamp;
      ASSERT_TRUE(ekf.initialized());
      // Initialised at capture time, then carried forward over the buffered IMU samples.
      EXPECT_GE(ekf.state().stamp, d.pose.delivery_stamp - from_seconds(0.006));
      EXPECT_LT((ekf.state().p_WB_m - traj.at(to_seconds(ekf.state().stamp)).p_W).norm(), 0.05);
    }
  }
  EXPECT_GT(ekf.stats().of(Sensor::kImu).before_init, 10);
  EXPECT_EQ(ekf.stats().initializations, 1);
  ASSERT_FALSE(ekf.stats().events.empty());
  EXPECT_EQ(ekf.stats().events.front().kind, EventKind::kInitialized);
  EXPECT_EQ(ekf.stats().events.front().stamp, first_capture);
}

TEST(Ekf, ExplicitModeWaitsForInitialize) {
  EkfParams p;
  p.init_mode = InitMode::kExplicit;
  Ekf ekf(p);
  RigPoseMeasurement m;
  m.covariance = Matrix6d::Identity() * 1e-4;
  ekf.add_rig_pose(m);
  EXPECT_FALSE(ekf.initialized());
  EXPECT_EQ(ekf.stats().of(Sensor::kRigPose).before_init, 1);
  ekf.initialize(make_pose(rotation_from_rpy(0, 0, 1.0), Eigen::Vector3d(1, 2, 3)), from_seconds(2.0));
  ASSERT_TRUE(ekf.initialized());
  EXPECT_NEAR(ekf.state().eta()(3), 1.0, 1e-12);
  EXPECT_EQ(ekf.state().stamp, from_seconds(2.0));
  // predict_to() moves time forward without touching the filter; at rest it stays put.
  const NavState later = ekf.predict_to(from_seconds(3.0));
  EXPECT_EQ(later.stamp, from_seconds(3.0));
  EXPECT_LT((later.p_WB_m - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_GT(later.covariance(0, 0), ekf.state().covariance(0, 0));
  EXPECT_EQ(ekf.state().stamp, from_seconds(2.0));
}

// ---- bad input -------------------------------------------------------------------------------

// A filter that has fused a few seconds of clean data.
struct Primed {
  Trajectory traj;
  SensorNoise n;
  Extrinsics e = mounted();
  std::vector<Delivery> msgs;
  Ekf ekf;
  Primed() : ekf(make_params()) {
    Script sc;
    sc.duration_s = 3.0;
    sc.dvl = true;
    msgs = test::make_messages(traj, n, e, sc);
    for (const Delivery& d : msgs) feed(ekf, d);
  }
  EkfParams make_params() const {
    EkfParams p = matched_params(n, e);
    p.reset_on_time_jump_s = 5.0;
    return p;
  }
  Time now() const { return ekf.state().stamp; }
};

void expect_same_state(const NavState& a, const NavState& b) {
  EXPECT_EQ(a.stamp, b.stamp);
  EXPECT_EQ(a.p_WB_m, b.p_WB_m);
  EXPECT_EQ(a.q_WB.coeffs(), b.q_WB.coeffs());
  EXPECT_EQ(a.v_B_m_s, b.v_B_m_s);
  EXPECT_EQ(a.covariance, b.covariance);
}

TEST(EkfBadInput, NonFiniteInEveryFieldIsRejectedAndCounted) {
  Primed f;
  const NavState before = f.ekf.state();
  const Time t = f.now() + 1000;
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  std::int64_t expected_imu = 0, expected_depth = 0, expected_dvl = 0, expected_pose = 0;
  for (double v : bad) {
    for (int k = 0; k < 6; ++k) {
      ImuSample m;
      m.stamp = t;
      m.accel_m_s2 = Eigen::Vector3d(0, 0, -9.81);
      (k < 3 ? m.gyro_rad_s(k) : m.accel_m_s2(k - 3)) = v;
      f.ekf.add_imu(m);
      ++expected_imu;
    }
    DepthSample d;
    d.stamp = t;
    d.depth_m = v;
    f.ekf.add_depth(d);
    ++expected_depth;
    for (int k = 0; k < 3; ++k) {
      DvlSample m;
      m.stamp = t;
      m.valid = true;
      m.velocity_m_s(k) = v;
      f.ekf.add_dvl(m);
      ++expected_dvl;
    }
    const RigPoseMeasurement good = f.msgs.back().kind == 3 ? f.msgs.back().pose : [&] {
      for (auto it = f.msgs.rbegin(); it != f.msgs.rend(); ++it)
        if (it->kind == 3) return it->pose;
      return RigPoseMeasurement{};
    }();
    for (int k = 0; k < 16 + 36 + 1; ++k) {
      RigPoseMeasurement m = good;
      m.capture_stamp = m.delivery_stamp = t;
      if (k < 16) {
        m.X_WG.matrix().data()[k] = v;
      } else if (k < 52) {
        m.covariance.data()[k - 16] = v;
      } else {
        m.reprojection_rms_px = v;
      }
      f.ekf.add_rig_pose(m);
      ++expected_pose;
    }
  }
  const EkfStats& s = f.ekf.stats();
  EXPECT_EQ(s.of(Sensor::kImu).rejected_non_finite, expected_imu);
  EXPECT_EQ(s.of(Sensor::kDepth).rejected_non_finite, expected_depth);
  EXPECT_EQ(s.of(Sensor::kDvl).rejected_non_finite, expected_dvl);
  EXPECT_EQ(s.of(Sensor::kRigPose).rejected_non_finite, expected_pose);
  expect_same_state(before, f.ekf.state());
  EXPECT_EQ(s.resets, 0);
}

TEST(EkfBadInput, InvalidValuesAreRejectedAndCounted) {
  Primed f;
  const NavState before = f.ekf.state();
  const Time t = f.now() + 1000;
  RigPoseMeasurement good;
  for (const Delivery& d : f.msgs)
    if (d.kind == 3) good = d.pose;
  good.capture_stamp = good.delivery_stamp = t;

  RigPoseMeasurement m = good;
  m.X_WG.linear() *= 1.01;  // not a rotation
  f.ekf.add_rig_pose(m);
  m = good;
  m.covariance(3, 3) = -1e-4;  // not positive definite
  f.ekf.add_rig_pose(m);
  m = good;
  m.covariance(0, 1) = 1e-5;  // not symmetric
  f.ekf.add_rig_pose(m);
  m = good;
  m.delivery_stamp = m.capture_stamp - 1;  // delivered before capture
  f.ekf.add_rig_pose(m);
  m = good;
  m.delivery_stamp = m.capture_stamp + from_seconds(2.0);  // beyond max_latency_s
  f.ekf.add_rig_pose(m);
  EXPECT_EQ(f.ekf.stats().of(Sensor::kRigPose).rejected_invalid, 5);

  DvlSample no_lock;
  no_lock.stamp = t;
  no_lock.valid = false;
  f.ekf.add_dvl(no_lock);
  DvlSample fast;
  fast.stamp = t;
  fast.valid = true;
  fast.velocity_m_s = Eigen::Vector3d(50, 0, 0);
  f.ekf.add_dvl(fast);
  EXPECT_EQ(f.ekf.stats().of(Sensor::kDvl).rejected_invalid, 2);

  ImuSample sat;
  sat.stamp = t;
  sat.accel_m_s2 = Eigen::Vector3d(0, 0, -1000.0);
  f.ekf.add_imu(sat);
  EXPECT_EQ(f.ekf.stats().of(Sensor::kImu).rejected_invalid, 1);
  DepthSample deep;
  deep.stamp = t;
  deep.depth_m = 5000.0;
  f.ekf.add_depth(deep);
  EXPECT_EQ(f.ekf.stats().of(Sensor::kDepth).rejected_invalid, 1);
  expect_same_state(before, f.ekf.state());
}

TEST(EkfBadInput, OutliersAreGatedAndCounted) {
  Primed f;
  RigPoseMeasurement m;
  for (const Delivery& d : f.msgs)
    if (d.kind == 3) m = d.pose;
  const NavState before = f.ekf.state();
  m.capture_stamp = m.delivery_stamp = f.now();
  m.X_WG.translation() += Eigen::Vector3d(0.5, 0, 0);  // 50 sigma
  f.ekf.add_rig_pose(m);
  DepthSample d;
  d.stamp = f.now();
  d.depth_m = before.p_WB_m.z() + 0.3;
  f.ekf.add_depth(d);
  DvlSample v;
  v.stamp = f.now();
  v.valid = true;
  v.velocity_m_s = Eigen::Vector3d(1.0, 0, 0);
  f.ekf.add_dvl(v);
  EXPECT_EQ(f.ekf.stats().of(Sensor::kRigPose).rejected_outlier, 1);
  EXPECT_EQ(f.ekf.stats().of(Sensor::kDepth).rejected_outlier, 1);
  EXPECT_EQ(f.ekf.stats().of(Sensor::kDvl).rejected_outlier, 1);
  // Rejected updates leave the estimate where it was (same stamp: no prediction either).
  EXPECT_EQ(f.ekf.state().p_WB_m, before.p_WB_m);
}

TEST(EkfBadInput, StampOlderThanHistoryIsTooOld) {
  Primed f;
  const NavState before = f.ekf.state();
  DepthSample d;
  d.stamp = f.now() - from_seconds(1.0);  // history is 0.5 s
  d.depth_m = 0.3;
  f.ekf.add_depth(d);
  EXPECT_EQ(f.ekf.stats().of(Sensor::kDepth).too_old, 1);
  expect_same_state(before, f.ekf.state());
  // Inside the history it is fused by rollback instead.
  d.stamp = f.now() - from_seconds(0.2);
  d.depth_m = (f.traj.at(to_seconds(d.stamp)).p_W + f.traj.at(to_seconds(d.stamp)).R_WB * f.e.depth_lever_B).z();
  f.ekf.add_depth(d);
  EXPECT_EQ(f.ekf.stats().of(Sensor::kDepth).delayed, 1);
  EXPECT_EQ(f.ekf.state().stamp, before.stamp);
}

TEST(EkfBadInput, OutOfOrderImuIsReplayedInOrder) {
  // Swapping two IMU samples within the history gives the same result as the ordered stream.
  const Trajectory traj;
  const SensorNoise n;
  const Extrinsics e;
  Script sc;
  sc.duration_s = 2.0;
  std::vector<Delivery> msgs = test::make_messages(traj, n, e, sc);
  const EkfParams p = matched_params(n, e);
  Ekf ordered(p), swapped(p);
  for (const Delivery& d : msgs) feed(ordered, d);
  std::size_t a = 0;
  for (std::size_t k = msgs.size() / 2; k < msgs.size(); ++k) {
    if (msgs[k].kind == 0) {
      a = k;
      break;
    }
  }
  std::size_t b = a + 1;
  while (msgs[b].kind != 0) ++b;
  std::swap(msgs[a], msgs[b]);
  for (const Delivery& d : msgs) feed(swapped, d);
  EXPECT_EQ(swapped.stats().of(Sensor::kImu).delayed, 1);
  EXPECT_LT((ordered.state().p_WB_m - swapped.state().p_WB_m).norm(), 1e-9);
  EXPECT_LT((ordered.state().v_B_m_s - swapped.state().v_B_m_s).norm(), 1e-9);
}

TEST(EkfBadInput, ClockJumpingBackRestartsTheFilter) {
  Primed f;
  ImuSample m;
  m.stamp = f.now() - from_seconds(10.0);  // a replay restarted its clock
  m.accel_m_s2 = Eigen::Vector3d(0, 0, -9.81);
  f.ekf.add_imu(m);
  EXPECT_EQ(f.ekf.stats().resets, 1);
  EXPECT_FALSE(f.ekf.initialized());  // waits for the next pose, as at start-up
  ASSERT_FALSE(f.ekf.stats().events.empty());
  EXPECT_EQ(f.ekf.stats().events.back().kind, EventKind::kTimeJumpReset);
}

TEST(EkfBadInput, BrokenCovarianceResetsWithAnEvent) {
  // With the range checks opened up, an absurd but finite IMU reading overflows the covariance;
  // the filter must notice, reset, report, and recover on clean data.
  Trajectory traj;
  SensorNoise n;
  Extrinsics e;
  EkfParams p = matched_params(n, e);
  p.imu.max_accel_m_s2 = std::numeric_limits<double>::infinity();  // range check off
  p.imu.max_gyro_rad_s = std::numeric_limits<double>::infinity();
  Script sc;
  sc.duration_s = 10.0;
  const std::vector<Delivery> msgs = test::make_messages(traj, n, e, sc);
  Ekf ekf(p);
  bool injected = false;
  for (const Delivery& d : msgs) {
    if (!injected && d.kind == 0 && to_seconds(d.imu.stamp) > 3.0) {
      ImuSample bad = d.imu;
      bad.accel_m_s2 = Eigen::Vector3d(1e200, -1e200, 1e200);
      ekf.add_imu(bad);
      injected = true;
      EXPECT_GE(ekf.stats().resets, 1);
      const NavState s = ekf.state();
      EXPECT_TRUE(s.p_WB_m.allFinite());
      EXPECT_TRUE(s.covariance.allFinite());
      continue;
    }
    feed(ekf, d);
  }
  ASSERT_TRUE(injected);
  EXPECT_GE(ekf.stats().resets, 1);
  bool found = false;
  for (const EkfEvent& ev : ekf.stats().events) found = found || ev.kind == EventKind::kReset;
  EXPECT_TRUE(found);
  const NavState s = ekf.state();
  EXPECT_TRUE(s.valid);
  EXPECT_LT((s.p_WB_m - traj.at(to_seconds(s.stamp)).p_W).norm(), 0.03);
  // The state covariance is positive definite again.
  EXPECT_EQ(Eigen::LLT<ErrorCovariance>(ekf.error_covariance()).info(), Eigen::Success);
}

}  // namespace
}  // namespace netpen::estimation
