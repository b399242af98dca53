#pragma once
// Configuration of estimation::Ekf, parsed from YAML (config/estimators/ekf.yaml documents every
// key). Parsing goes through io::YamlNode: every key is validated (finite, in range) and unknown
// keys are rejected, so nothing below ever holds a NaN or a negative noise.
//
// Units: noise densities are continuous-time (per sqrt(Hz)); standard deviations are per sample.
#include <filesystem>
#include <string>

#include <Eigen/Core>

#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::estimation {

// Which components of the rig pose a measurement updates (robot_localization's pose mask).
// Roll/pitch/yaw selected together use a singularity-free rotation-vector residual; any other
// subset uses ZYX Euler residuals of the selected angles.
struct PoseMask {
  bool x = true, y = true, z = true;
  bool roll = true, pitch = true, yaw = true;
  int count() const { return int(x) + int(y) + int(z) + int(roll) + int(pitch) + int(yaw); }
  bool full_rotation() const { return roll && pitch && yaw; }
  bool any_rotation() const { return roll || pitch || yaw; }
};

struct VelocityMask {
  bool x = true, y = true, z = true;
  int count() const { return int(x) + int(y) + int(z); }
};

struct ImuParams {
  bool enabled = true;
  Pose3 X_BI = Pose3::Identity();
  double gyro_noise_density_rad_s_sqrt_hz = 2e-4;
  double accel_noise_density_m_s2_sqrt_hz = 2e-3;
  double gyro_bias_random_walk_rad_s2_sqrt_hz = 2e-5;
  double accel_bias_random_walk_m_s3_sqrt_hz = 2e-4;
  // Samples beyond these magnitudes are rejected as out of range (a saturated or broken IMU).
  double max_gyro_rad_s = 35.0;
  double max_accel_m_s2 = 160.0;
  // A gap between IMU samples longer than this is bridged with the held sample and reported.
  double max_gap_s = 0.1;
};

// Roll/pitch from the accelerometer while the vehicle is quiet (low rate, |f| close to g).
struct GravityAlignmentParams {
  bool enabled = true;
  double accel_tolerance_m_s2 = 0.05;   // | |f| - g | below this
  double gyro_tolerance_rad_s = 0.02;   // |w| below this
  double quiet_duration_s = 0.5;        // for at least this long
  double update_period_s = 0.1;         // readings are averaged over windows this long
  double noise_std_m_s2 = 0.05;         // per-axis std of the window-mean specific force
  double rejection_threshold = 5.0;     // Mahalanobis distance
};

struct DepthParams {
  bool enabled = true;
  Eigen::Vector3d p_BP_m = Eigen::Vector3d::Zero();  // sensor position in the body frame
  double surface_z_m = 0.0;   // world z of the water surface (depth 0)
  double noise_std_m = 0.002;
  double rejection_threshold = 5.0;
  double max_depth_m = 1000.0;
};

struct DvlParams {
  bool enabled = true;
  Pose3 X_BD = Pose3::Identity();
  VelocityMask mask;
  Eigen::Vector3d noise_std_m_s = Eigen::Vector3d::Constant(0.005);
  double rejection_threshold = 5.0;
  double max_speed_m_s = 5.0;
};

struct RigPoseParams {
  bool enabled = true;
  Pose3 X_BG = Pose3::Identity();
  PoseMask mask;
  double covariance_scale = 1.0;        // multiplies the localizer's covariance
  double min_position_std_m = 0.0;      // floors added (in quadrature) to the covariance
  double min_attitude_std_rad = 0.0;
  double rejection_threshold = 6.0;
  double max_latency_s = 1.0;           // capture-to-delivery above this: rejected as invalid
};

// Constant-velocity model used when no IMU is configured: white acceleration and angular
// acceleration drive v and w.
struct KinematicModelParams {
  double accel_noise_density_m_s2_sqrt_hz = 0.05;
  double angular_accel_noise_density_rad_s2_sqrt_hz = 0.05;
};

// Used when init_mode is "initial_state" (and as the covariance of anything a first pose does
// not provide: velocity, rate and biases).
struct InitialState {
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_B_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_std_m = Eigen::Vector3d::Constant(0.5);
  Eigen::Vector3d attitude_std_rad = Eigen::Vector3d::Constant(0.2);
  Eigen::Vector3d velocity_std_m_s = Eigen::Vector3d::Constant(0.2);
  Eigen::Vector3d angular_rate_std_rad_s = Eigen::Vector3d::Constant(0.2);
  Eigen::Vector3d gyro_bias_std_rad_s = Eigen::Vector3d::Constant(0.02);
  Eigen::Vector3d accel_bias_std_m_s2 = Eigen::Vector3d::Constant(0.1);
};

// init_mode first_pose: which rig poses may start the filter. A pose from at least `min_tags` tags
// starts it at once; poses from fewer tags (one tag: a planar flip can put it ~1 rad off in yaw)
// start it only once `consistent_poses` of them in a row agree with each other: each within
// `position_tolerance_m` and `rotation_tolerance_rad` (whole rotation angle) of the one before, or
// (when `consistency_chi2` > 0) within that squared Mahalanobis distance of it against the sum of
// the two poses' covariances, and at most `max_gap_s` after it. The filter starts at the last of
// them. The covariance test lets the noisy poses of one distant tag (a 16 cm tag at 3 m scatters
// by ~0.1 m and ~0.04 rad frame to frame) agree, while a planar flip, far outside its own
// covariance, still breaks the run.
struct InitializationParams {
  int min_tags = 2;
  int consistent_poses = 5;
  double position_tolerance_m = 0.05;
  double rotation_tolerance_rad = 0.05;
  double consistency_chi2 = 22.46;  // chi-square, 6 DoF, 99.9 %; 0 = the fixed tolerances only
  double max_gap_s = 0.5;
};

// Reset to the rig pose after sustained rejection (ArduPilot EKF3's reset to external navigation
// after repeated innovation failures). Rejected rig poses form a run while each is within
// `position_tolerance_m` and `rotation_tolerance_rad` of the one before and at most `max_gap_s`
// after it; an accepted rig pose, or a rejected one that does not continue the run, ends it (the
// latter starts a new one). When a run holds `min_rejected_poses` poses spanning at least
// `min_duration_s`, the filter's position and attitude are set to the run's last pose, with its
// covariance and no correlation to the rest of the state; body-frame velocity, body rate and
// biases are kept. Mutually inconsistent rejected poses (a flip that comes and goes, a spoofed tag
// among good ones) never form a long enough run.
// Which attitude a pose reset takes from the rig pose. kYaw (the default) keeps the filter's roll
// and pitch, which the accelerometer's gravity observes and the accelerometer bias is consistent
// with, as ArduPilot's EKF3 resets only yaw and position to an external navigation source: a
// camera pose whose tilt is off by a map or mount error would otherwise leak gravity into the
// velocity (0.5 deg = 0.086 m/s^2). kFull takes all three angles.
enum class PoseResetAttitude { kYaw, kFull };

struct PoseResetParams {
  bool enabled = true;
  PoseResetAttitude attitude = PoseResetAttitude::kYaw;
  int min_rejected_poses = 20;
  double min_duration_s = 1.0;
  double position_tolerance_m = 0.1;
  double rotation_tolerance_rad = 0.1;
  double max_gap_s = 0.5;
};

enum class InitMode { kFirstPose, kInitialState, kExplicit };
enum class CovarianceUpdate { kJoseph, kSymmetric };

struct EkfParams {
  double gravity_m_s2 = 9.81;
  double history_length_s = 1.0;
  int history_capacity = 1024;  // entries (all sensors); the ring buffer never reallocates
  InitMode init_mode = InitMode::kFirstPose;
  InitialState initial;
  InitializationParams initialization;
  PoseResetParams pose_reset;
  CovarianceUpdate covariance_update = CovarianceUpdate::kSymmetric;
  // A measurement older than the latest stamp by more than this resets the filter (a restarted
  // clock); 0 disables it, and such a stamp is only rejected as too old.
  double reset_on_time_jump_s = 0.0;
  // Every step checks the state and covariance for non-finite values and a non-positive
  // diagonal; the full positive-definiteness test (a Cholesky factorisation) runs at most once
  // per this period (0 = every step).
  double health_check_period_s = 0.05;
  ImuParams imu;
  GravityAlignmentParams gravity_alignment;
  DepthParams depth;
  DvlParams dvl;
  RigPoseParams rig_pose;
  KinematicModelParams kinematic;
};

// Throws io::ConfigError ("file:line: key: message") on any invalid, missing or unknown key.
EkfParams parse_ekf_params(const io::YamlNode& node);
EkfParams load_ekf_params(const std::filesystem::path& path);

}  // namespace netpen::estimation
