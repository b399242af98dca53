// Ekf recovery from a wrong start (issue 19): initialisation only from enough tags or from
// consistent poses, the reset to the rig pose after sustained consistent rejection, and no reset
// from a burst of wrong poses. Also the rate noise of a partial prediction step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

#include "netpen/core/angles.hpp"
#include "netpen/estimation/ekf.hpp"
#include "synthetic.hpp"

namespace netpen::estimation {
namespace {

using test::Delivery;
using test::feed;
using test::Extrinsics;
using test::Script;
using test::SensorNoise;
using test::Trajectory;

EkfParams params_for(const SensorNoise& n) {
  EkfParams p;
  p.history_length_s = 0.5;
  p.history_capacity = 400;
  p.imu.gyro_noise_density_rad_s_sqrt_hz = n.gyro_density;
  p.imu.accel_noise_density_m_s2_sqrt_hz = n.accel_density;
  p.imu.gyro_bias_random_walk_rad_s2_sqrt_hz = n.gyro_rw;
  p.imu.accel_bias_random_walk_m_s3_sqrt_hz = n.accel_rw;
  p.depth.noise_std_m = n.depth_std;
  p.rig_pose.min_position_std_m = 0.0;
  p.rig_pose.min_attitude_std_rad = 0.0;
  p.gravity_alignment.enabled = false;
  return p;
}

// The rig pose turned by `dyaw` about the world's z axis through the body position: a planar flip
// of a wall tag seen from the side turns the pose in yaw.
void turn_in_yaw(RigPoseMeasurement& m, double dyaw) {
  m.X_WG.linear() = rotation_from_rpy(0.0, 0.0, dyaw) * m.X_WG.linear();
}

struct Outcome {
  double recovered_s = -1.0;  // first time after which |yaw error| < 0.05 rad for good; -1: never
  double final_yaw_err = 0.0;
  EkfStats stats;
};

// Runs the messages, with poses changed by `edit` (index of the pose, the message), and returns when
// the yaw error settled below 0.05 rad for good.
template <class Edit>
Outcome run(const std::vector<Delivery>& msgs_in, const EkfParams& params, Edit edit) {
  std::vector<Delivery> msgs = msgs_in;
  int k = 0;
  for (Delivery& d : msgs) {
    if (d.kind == 3) edit(k++, d.pose);
  }
  const Trajectory traj;
  Ekf ekf(params);
  Outcome out;
  double last_bad = 0.0;
  for (const Delivery& d : msgs) {
    feed(ekf, d);
    if (d.kind != 0 || !ekf.initialized()) continue;
    const NavState s = ekf.state();
    const double t = to_seconds(s.stamp);
    const double ey = std::abs(angle_diff(s.eta()(3), yaw_from_rotation(traj.at(t).R_WB)));
    out.final_yaw_err = ey;
    if (ey >= 0.05) last_bad = t;
  }
  out.recovered_s = out.final_yaw_err < 0.05 ? last_bad : -1.0;
  out.stats = ekf.stats();
  return out;
}

std::vector<Delivery> messages(double duration_s) {
  Script sc;
  sc.duration_s = duration_s;
  return test::make_messages(Trajectory{}, SensorNoise{}, Extrinsics{}, sc);
}

// The probe's lock-out: the first pose is one tag, flipped 1.0 rad in yaw. The old filter started
// there and its gate rejected the correct poses that followed; now the single-tag pose does not
// start the filter and the next two-tag pose does.
TEST(EkfRecovery, FlippedFirstSingleTagPoseDoesNotLockTheFilterOut) {
  const std::vector<Delivery> msgs = messages(30.0);
  const Outcome o = run(msgs, params_for(SensorNoise{}), [](int k, RigPoseMeasurement& m) {
    if (k == 0) {
      turn_in_yaw(m, 1.0);
      m.tags_used = 1;
    }
  });
  const SensorStats& rs = o.stats.of(Sensor::kRigPose);
  std::printf("[recovery] flipped first pose: recovered at %.2f s, final yaw error %.4f rad, rig poses %lld accepted "
              "%lld rejected, pose resets %lld\n",
              o.recovered_s, o.final_yaw_err, static_cast<long long>(rs.accepted),
              static_cast<long long>(rs.rejected_outlier), static_cast<long long>(o.stats.pose_resets));
  ASSERT_GE(o.recovered_s, 0.0) << "yaw still wrong at the end: " << o.final_yaw_err << " rad";
  EXPECT_LE(o.recovered_s, 10.0);
  EXPECT_LE(rs.rejected_outlier, 5);

  // The old behaviour (any first pose starts the filter, no reset): locked out.
  EkfParams old = params_for(SensorNoise{});
  old.initialization.min_tags = 1;
  old.pose_reset.enabled = false;
  const Outcome locked = run(msgs, old, [](int k, RigPoseMeasurement& m) {
    if (k == 0) {
      turn_in_yaw(m, 1.0);
      m.tags_used = 1;
    }
  });
  const SensorStats& ls = locked.stats.of(Sensor::kRigPose);
  std::printf("[recovery] flipped first pose, old behaviour: final yaw error %.4f rad, %lld of %lld rig poses "
              "rejected\n",
              locked.final_yaw_err, static_cast<long long>(ls.rejected_outlier), static_cast<long long>(ls.received));
  EXPECT_GT(locked.final_yaw_err, 0.5);
}

// A flip that persists: the first 10 poses (0.5 s) are single-tag poses all 1.0 rad off, consistent
// with each other, so they start the filter; then every pose is correct (two tags). The gate
// rejects them all, and after min_rejected_poses consistent rejections over min_duration_s the
// filter resets to the measurement. With the reset disabled it stays locked out (the old filter).
TEST(EkfRecovery, PersistentFlipIsUndoneByTheResetWithinTenSeconds) {
  const std::vector<Delivery> msgs = messages(30.0);
  auto flip_first_ten = [](int k, RigPoseMeasurement& m) {
    if (k < 10) {
      turn_in_yaw(m, 1.0);
      m.tags_used = 1;
    }
  };
  EkfParams p = params_for(SensorNoise{});
  const Outcome o = run(msgs, p, flip_first_ten);
  std::printf("[recovery] persistent flip: recovered at %.2f s, final yaw error %.4f rad, %lld rejected, "
              "pose resets %lld (last at %.2f s)\n",
              o.recovered_s, o.final_yaw_err, static_cast<long long>(o.stats.of(Sensor::kRigPose).rejected_outlier),
              static_cast<long long>(o.stats.pose_resets), to_seconds(o.stats.last_pose_reset_stamp));
  ASSERT_GE(o.recovered_s, 0.0) << "yaw still wrong at the end: " << o.final_yaw_err << " rad";
  EXPECT_LE(o.recovered_s, 10.0);
  EXPECT_EQ(o.stats.pose_resets, 1);
  EXPECT_EQ(o.stats.initializations, 1);
  bool logged = false;
  for (const EkfEvent& e : o.stats.events) logged = logged || e.kind == EventKind::kPoseReset;
  EXPECT_TRUE(logged);

  p.pose_reset.enabled = false;
  const Outcome locked = run(msgs, p, flip_first_ten);
  std::printf("[recovery] persistent flip without the reset: final yaw error %.4f rad, %lld of %lld rig poses "
              "rejected\n",
              locked.final_yaw_err, static_cast<long long>(locked.stats.of(Sensor::kRigPose).rejected_outlier),
              static_cast<long long>(locked.stats.of(Sensor::kRigPose).received));
  EXPECT_GT(locked.final_yaw_err, 0.5);
}

// A pose reset takes position and yaw from the camera and keeps the filter's roll and pitch (the
// accelerometer's gravity observes them). From pose 100 on (5 s) every pose is moved 0.3 m and turned
// 0.5 rad in yaw, as a wrong map would, and also tilted 1 deg in roll about the body: a map or mount
// error. The gate rejects them, and after min_rejected_poses the filter resets. With attitude: yaw it
// lands on the poses' yaw and position with its own (true) roll; with attitude: full it takes the
// 1 deg tilt too, which leaks g sin(1 deg) = 0.17 m/s^2 into the velocity. The reset's covariance is
// the measurement's in yaw and position and the filter's in roll and pitch.
TEST(EkfRecovery, PoseResetKeepsTheFiltersRollAndPitch) {
  // Quiet poses (1 mrad, 2 mm), so that one pose (the reset takes the run's last) is not noise.
  SensorNoise noise;
  noise.pose_rot_std = 0.001;
  noise.pose_pos_std = 0.002;
  Script sc;
  sc.duration_s = 8.0;
  const std::vector<Delivery> msgs_in = test::make_messages(Trajectory{}, noise, Extrinsics{}, sc);
  const double tilt = 1.0 * kPi / 180.0;
  std::vector<Delivery> msgs = msgs_in;
  int k = 0;
  for (Delivery& d : msgs) {
    if (d.kind != 3 || k++ < 100) continue;
    const Eigen::Vector3d p = d.pose.X_WG.translation();
    d.pose.X_WG.linear() = rotation_from_rpy(0.0, 0.0, 0.5) * d.pose.X_WG.linear() * rotation_from_rpy(tilt, 0.0, 0.0);
    d.pose.X_WG.translation() = p + Eigen::Vector3d(0.3, 0.0, 0.0);
  }
  const Trajectory traj;
  struct AtReset {
    double roll_err = 0.0, pitch_err = 0.0, yaw_err = 0.0, pos_err = 0.0;
    double yaw_var = 0.0, roll_var_before = 0.0, roll_var_after = 0.0;
    std::int64_t resets = 0;
  };
  auto run_with = [&](PoseResetAttitude attitude) {
    EkfParams p = params_for(noise);
    p.pose_reset.attitude = attitude;
    Ekf ekf(p);
    AtReset r;
    double roll_var = 0.0;
    for (const Delivery& d : msgs) {
      if (d.kind == 3 && ekf.initialized()) roll_var = ekf.error_covariance()(ErrorIndex::theta, ErrorIndex::theta);
      feed(ekf, d);
      if (d.kind == 3 && ekf.stats().pose_resets == 1 && r.resets == 0) {
        r.resets = 1;
        const NavState s = ekf.state();
        const Eigen::Matrix3d R_true = traj.at(to_seconds(s.stamp)).R_WB;
        const Eigen::Matrix3d R_moved = rotation_from_rpy(0.0, 0.0, 0.5) * R_true;
        const Eigen::Vector3d e = rpy_from_rotation(R_moved.transpose() * s.q_WB.toRotationMatrix());
        r.roll_err = e.x();
        r.pitch_err = e.y();
        r.yaw_err = e.z();
        r.pos_err = (s.p_WB_m - (traj.at(to_seconds(s.stamp)).p_W + Eigen::Vector3d(0.3, 0.0, 0.0))).norm();
        r.roll_var_before = roll_var;
        r.roll_var_after = ekf.error_covariance()(ErrorIndex::theta, ErrorIndex::theta);
        r.yaw_var = ekf.error_covariance()(ErrorIndex::theta + 2, ErrorIndex::theta + 2);
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(ekf.error_covariance());
        EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "the reset covariance is not positive definite";
      }
    }
    return r;
  };
  const AtReset yaw = run_with(PoseResetAttitude::kYaw);
  const AtReset full = run_with(PoseResetAttitude::kFull);
  std::printf("[recovery] reset with a 1 deg tilted pose: attitude yaw -> roll error %.3f deg (pitch %.3f, yaw %.3f), "
              "position %.4f m; attitude full -> roll error %.3f deg\n",
              yaw.roll_err * 180 / kPi, yaw.pitch_err * 180 / kPi, yaw.yaw_err * 180 / kPi, yaw.pos_err,
              full.roll_err * 180 / kPi);
  ASSERT_EQ(yaw.resets, 1);
  ASSERT_EQ(full.resets, 1);
  // The roll error is measured against the moved frame, which is turned in yaw only: the filter's
  // roll is the truth's (< 0.1 deg), its yaw and position the poses'.
  EXPECT_LT(std::abs(yaw.roll_err), 0.1 * kPi / 180.0);
  EXPECT_LT(std::abs(yaw.pitch_err), 0.1 * kPi / 180.0);
  EXPECT_LT(std::abs(yaw.yaw_err), 0.01);
  EXPECT_LT(yaw.pos_err, 0.01);
  EXPECT_NEAR(std::abs(full.roll_err), tilt, 0.2 * tilt);
  // Roll and pitch keep the filter's variance; yaw takes the measurement's (the synthetic poses'
  // attitude sigma is the same on every axis).
  EXPECT_NEAR(yaw.roll_var_after, yaw.roll_var_before, 0.05 * yaw.roll_var_before);
  double pose_yaw_var = 0.0;
  for (const Delivery& d : msgs_in)
    if (d.kind == 3) pose_yaw_var = d.pose.covariance(2, 2);
  ASSERT_GT(pose_yaw_var, 0.0);
  EXPECT_NEAR(yaw.yaw_var, pose_yaw_var, 0.05 * pose_yaw_var);
}

// Fewer than consistent_poses single-tag poses, or ones that disagree, never start the filter.
TEST(EkfRecovery, SingleTagPosesStartTheFilterOnlyWhenConsistent) {
  const std::vector<Delivery> msgs = messages(3.0);
  EkfParams p = params_for(SensorNoise{});
  // Every pose one tag, alternating between the two flip branches: never consistent.
  const Outcome alternating = run(msgs, p, [](int k, RigPoseMeasurement& m) {
    m.tags_used = 1;
    if (k % 2 == 1) turn_in_yaw(m, 1.0);
  });
  EXPECT_EQ(alternating.stats.initializations, 0);
  // Every pose one tag and correct: the filter starts at the fifth.
  const Outcome single = run(msgs, p, [](int, RigPoseMeasurement& m) { m.tags_used = 1; });
  EXPECT_EQ(single.stats.initializations, 1);
  EXPECT_EQ(single.stats.of(Sensor::kRigPose).before_init, p.initialization.consistent_poses - 1);
}

// A distant single tag (the sea cage's 16 cm tags from 3 m): poses scatter by sigma 0.1 m and
// 0.04 rad frame to frame and say so in their covariance. The fixed 5 cm / 0.05 rad tolerances
// almost never see 5 in a row agree; the covariance test starts the filter, near the truth. A 1 rad
// flip every other frame, with the same covariance, still never starts it.
TEST(EkfRecovery, NoisyDistantSingleTagPosesStartTheFilterThroughTheirCovariance) {
  const std::vector<Delivery> msgs = messages(3.0);
  const double sp = 0.1, sr = 0.04;
  auto noisy = [sp, sr](bool flip) {
    return [sp, sr, flip, rng = std::make_shared<std::mt19937_64>(17)](int k, RigPoseMeasurement& m) {
      std::normal_distribution<double> n(0.0, 1.0);
      m.tags_used = 1;
      const Eigen::Vector3d dth(sr * n(*rng), sr * n(*rng), sr * n(*rng));
      m.X_WG.linear() = m.X_WG.linear() * so3_exp(dth);
      m.X_WG.translation() += Eigen::Vector3d(sp * n(*rng), sp * n(*rng), sp * n(*rng));
      m.covariance.setZero();
      m.covariance.diagonal() << sr * sr, sr * sr, sr * sr, sp * sp, sp * sp, sp * sp;
      if (flip && k % 2 == 1) turn_in_yaw(m, 1.0);
    };
  };
  EkfParams p = params_for(SensorNoise{});
  const Outcome with = run(msgs, p, noisy(false));
  ASSERT_EQ(with.stats.initializations, 1);
  EXPECT_LT(with.stats.of(Sensor::kRigPose).before_init, 10);
  EXPECT_LT(with.final_yaw_err, 0.05);
  EXPECT_EQ(run(msgs, p, noisy(true)).stats.initializations, 0);
  p.initialization.consistency_chi2 = 0.0;  // the fixed tolerances alone
  const Outcome fixed = run(msgs, p, noisy(false));
  std::printf("[recovery] distant single tag: started after %lld poses with the covariance test; fixed tolerances "
              "only: %lld initialisations, %lld poses waited\n",
              static_cast<long long>(with.stats.of(Sensor::kRigPose).before_init),
              static_cast<long long>(fixed.stats.initializations),
              static_cast<long long>(fixed.stats.of(Sensor::kRigPose).before_init));
  EXPECT_EQ(fixed.stats.initializations, 0);
}

// Wrong poses among good ones do not reset: (a) a spoofed tag giving a wrong pose every other frame
// for 5 s (accepted good poses end each run); (b) 3 s of only wrong poses, each wrong in its own way
// (inconsistent with each other). The filter keeps its correct yaw and rejects them.
TEST(EkfRecovery, BurstsOfWrongPosesDoNotReset) {
  const std::vector<Delivery> msgs = messages(30.0);
  const EkfParams p = params_for(SensorNoise{});
  const Outcome interleaved = run(msgs, p, [](int k, RigPoseMeasurement& m) {
    if (k >= 200 && k < 300 && k % 2 == 0) {
      turn_in_yaw(m, 0.8);
      m.X_WG.translation() += Eigen::Vector3d(0.3, -0.2, 0.0);
    }
  });
  EXPECT_EQ(interleaved.stats.pose_resets, 0);
  EXPECT_GE(interleaved.stats.of(Sensor::kRigPose).rejected_outlier, 50);
  EXPECT_LT(interleaved.final_yaw_err, 0.05);

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const Outcome burst = run(msgs, p, [&](int k, RigPoseMeasurement& m) {
    if (k >= 200 && k < 260) {
      const double u = U(rng);
      turn_in_yaw(m, (u >= 0 ? 0.3 : -0.3) + 0.7 * u);
      m.X_WG.translation() += Eigen::Vector3d(0.5 * U(rng), 0.5 * U(rng), 0.1 * U(rng));
    }
  });
  std::printf("[recovery] inconsistent burst of 60 poses: %lld rejected, pose resets %lld, yaw error %.4f rad\n",
              static_cast<long long>(burst.stats.of(Sensor::kRigPose).rejected_outlier),
              static_cast<long long>(burst.stats.pose_resets), burst.final_yaw_err);
  EXPECT_EQ(burst.stats.pose_resets, 0);
  EXPECT_GE(burst.stats.of(Sensor::kRigPose).rejected_outlier, 55);
  EXPECT_LT(burst.final_yaw_err, 0.05);
}

// The gyro's per-sample rate noise is density^2 / (IMU period). A prediction to a stamp between two
// samples (a camera or depth stamp) is a partial step; it must add the same rate noise as a full
// one, not density^2 / (partial dt), which grows without bound as the partial step shrinks.
TEST(EkfRecovery, RateNoiseOfAPartialStepUsesTheImuPeriod) {
  Script sc;
  sc.duration_s = 2.0;
  sc.pose = false;
  sc.depth = false;
  const std::vector<Delivery> msgs = test::make_messages(Trajectory{}, SensorNoise{}, Extrinsics{}, sc);
  EkfParams p = params_for(SensorNoise{});
  p.init_mode = InitMode::kInitialState;
  Ekf ekf(p);
  for (const Delivery& d : msgs) feed(ekf, d);
  const NavState at_sample = ekf.state();
  const double var_sample = at_sample.covariance(9, 9);
  for (const double dt_s : {1e-6, 1e-4, 2.5e-3}) {
    const NavState partial = ekf.predict_to(at_sample.stamp + from_seconds(dt_s));
    ASSERT_TRUE(partial.valid);
    EXPECT_NEAR(partial.covariance(9, 9), var_sample, 0.1 * var_sample) << "partial step " << dt_s << " s";
  }
}

}  // namespace
}  // namespace netpen::estimation
