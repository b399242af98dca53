#include "netpen/estimation/ekf_params.hpp"

#include "netpen/core/angles.hpp"
#include "netpen/io/installation.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::estimation {
namespace {

using io::Range;
using io::YamlNode;

// Angles in configs may be written in any branch up to one full turn.
constexpr double kPiBound = 2.0 * kPi;

// An optional sensor mount in the installation layout (io::parse_mount_pose: position_m, rpy_deg |
// rotation); absent = identity. In an onboard profile the mounts come from the installation file
// and the profile rejects an estimator file that states one.
Pose3 parse_pose(const YamlNode& parent, const std::string& key) {
  const auto n = parent.find(key);
  if (!n) return Pose3::Identity();
  const Pose3 X = io::parse_mount_pose(*n);
  n->expect_done();
  return X;
}

Eigen::Vector3d positive3(const YamlNode& n, const std::string& key) { return n.get_vector3(key, Range::positive()); }

ImuParams parse_imu(const YamlNode& n) {
  ImuParams p;
  p.enabled = n.get_bool("enabled");
  p.X_BI = parse_pose(n, "T_body_imu");
  p.gyro_noise_density_rad_s_sqrt_hz = n.get_double("gyro_noise_density_rad_s_sqrt_hz", Range::positive());
  p.accel_noise_density_m_s2_sqrt_hz = n.get_double("accel_noise_density_m_s2_sqrt_hz", Range::positive());
  p.gyro_bias_random_walk_rad_s2_sqrt_hz = n.get_double("gyro_bias_random_walk_rad_s2_sqrt_hz", Range::non_negative());
  p.accel_bias_random_walk_m_s3_sqrt_hz = n.get_double("accel_bias_random_walk_m_s3_sqrt_hz", Range::non_negative());
  p.max_gyro_rad_s = n.get_double("max_gyro_rad_s", Range::positive());
  p.max_accel_m_s2 = n.get_double("max_accel_m_s2", Range::positive());
  p.max_gap_s = n.get_double("max_gap_s", Range::positive());
  n.expect_done();
  return p;
}

GravityAlignmentParams parse_gravity(const YamlNode& n) {
  GravityAlignmentParams p;
  p.enabled = n.get_bool("enabled");
  p.accel_tolerance_m_s2 = n.get_double("accel_tolerance_m_s2", Range::positive());
  p.gyro_tolerance_rad_s = n.get_double("gyro_tolerance_rad_s", Range::positive());
  p.quiet_duration_s = n.get_double("quiet_duration_s", Range::non_negative());
  p.update_period_s = n.get_double("update_period_s", Range::non_negative());
  p.noise_std_m_s2 = n.get_double("noise_std_m_s2", Range::positive());
  p.rejection_threshold = n.get_double("rejection_threshold", Range::positive());
  n.expect_done();
  return p;
}

DepthParams parse_depth(const YamlNode& n) {
  DepthParams p;
  p.enabled = n.get_bool("enabled");
  p.p_BP_m = n.has("lever_arm_B_m") ? n.get_vector3("lever_arm_B_m") : Eigen::Vector3d::Zero();
  p.surface_z_m = n.get_double("surface_z_m");
  p.noise_std_m = n.get_double("noise_std_m", Range::positive());
  p.rejection_threshold = n.get_double("rejection_threshold", Range::positive());
  p.max_depth_m = n.get_double("max_depth_m", Range::positive());
  n.expect_done();
  return p;
}

DvlParams parse_dvl(const YamlNode& n) {
  DvlParams p;
  p.enabled = n.get_bool("enabled");
  p.X_BD = parse_pose(n, "T_body_dvl");
  const YamlNode m = n.at("mask");
  p.mask.x = m.get_bool("x");
  p.mask.y = m.get_bool("y");
  p.mask.z = m.get_bool("z");
  m.expect_done();
  p.noise_std_m_s = positive3(n, "noise_std_m_s");
  p.rejection_threshold = n.get_double("rejection_threshold", Range::positive());
  p.max_speed_m_s = n.get_double("max_speed_m_s", Range::positive());
  n.expect_done();
  if (p.enabled && p.mask.count() == 0) n.fail("mask", "an enabled DVL must update at least one axis");
  return p;
}

RigPoseParams parse_rig(const YamlNode& n) {
  RigPoseParams p;
  p.enabled = n.get_bool("enabled");
  p.X_BG = parse_pose(n, "T_body_rig");
  const YamlNode m = n.at("mask");
  p.mask.x = m.get_bool("x");
  p.mask.y = m.get_bool("y");
  p.mask.z = m.get_bool("z");
  p.mask.roll = m.get_bool("roll");
  p.mask.pitch = m.get_bool("pitch");
  p.mask.yaw = m.get_bool("yaw");
  m.expect_done();
  p.covariance_scale = n.get_double("covariance_scale", Range::positive());
  p.min_position_std_m = n.get_double("min_position_std_m", Range::non_negative());
  p.min_attitude_std_rad = n.get_double("min_attitude_std_rad", Range::non_negative());
  p.rejection_threshold = n.get_double("rejection_threshold", Range::positive());
  p.max_latency_s = n.get_double("max_latency_s", Range::positive());
  n.expect_done();
  if (p.enabled && p.mask.count() == 0) n.fail("mask", "an enabled rig pose must update at least one component");
  return p;
}

InitialState parse_initial(const YamlNode& n) {
  InitialState s;
  s.p_WB_m = n.get_vector3("p_WB_m");
  s.rpy_rad = n.get_vector3("rpy_rad", Range::closed(-kPiBound, kPiBound));
  s.v_B_m_s = n.get_vector3("v_B_m_s");
  s.gyro_bias_rad_s = n.get_vector3("gyro_bias_rad_s");
  s.accel_bias_m_s2 = n.get_vector3("accel_bias_m_s2");
  const YamlNode sd = n.at("std");
  s.position_std_m = positive3(sd, "position_m");
  s.attitude_std_rad = positive3(sd, "attitude_rad");
  s.velocity_std_m_s = positive3(sd, "velocity_m_s");
  s.angular_rate_std_rad_s = positive3(sd, "angular_rate_rad_s");
  s.gyro_bias_std_rad_s = positive3(sd, "gyro_bias_rad_s");
  s.accel_bias_std_m_s2 = positive3(sd, "accel_bias_m_s2");
  sd.expect_done();
  n.expect_done();
  return s;
}

InitializationParams parse_initialization(const YamlNode& n) {
  InitializationParams p;
  p.min_tags = n.get_int("min_tags", Range::closed(1, 1000));
  p.consistent_poses = n.get_int("consistent_poses", Range::closed(1, 1000));
  p.position_tolerance_m = n.get_double("position_tolerance_m", Range::positive());
  p.rotation_tolerance_rad = n.get_double("rotation_tolerance_rad", Range::closed(0.0, kPi));
  p.consistency_chi2 = n.get_double("consistency_chi2", p.consistency_chi2, Range::closed(0.0, 1e6));
  p.max_gap_s = n.get_double("max_gap_s", Range::positive());
  n.expect_done();
  return p;
}

PoseResetParams parse_pose_reset(const YamlNode& n) {
  PoseResetParams p;
  p.enabled = n.get_bool("enabled");
  p.attitude = n.get_enum("attitude", {"yaw", "full"}) == "full" ? PoseResetAttitude::kFull : PoseResetAttitude::kYaw;
  p.min_rejected_poses = n.get_int("min_rejected_poses", Range::closed(2, 100000));
  p.min_duration_s = n.get_double("min_duration_s", Range::non_negative());
  p.position_tolerance_m = n.get_double("position_tolerance_m", Range::positive());
  p.rotation_tolerance_rad = n.get_double("rotation_tolerance_rad", Range::closed(0.0, kPi));
  p.max_gap_s = n.get_double("max_gap_s", Range::positive());
  n.expect_done();
  return p;
}

}  // namespace

EkfParams parse_ekf_params(const YamlNode& node) {
  EkfParams p;
  p.gravity_m_s2 = node.get_double("gravity_m_s2", Range::closed(9.7, 9.9));
  p.history_length_s = node.get_double("history_length_s", Range::closed(0.0, 10.0));
  p.history_capacity = node.get_int("history_capacity", Range::closed(2, 100000));
  const std::string mode = node.get_enum("init_mode", {"first_pose", "initial_state", "explicit"});
  p.init_mode = mode == "first_pose"      ? InitMode::kFirstPose
                : mode == "initial_state" ? InitMode::kInitialState
                                          : InitMode::kExplicit;
  p.initial = parse_initial(node.at("initial"));
  p.initialization = parse_initialization(node.at("initialization"));
  p.pose_reset = parse_pose_reset(node.at("pose_reset"));
  p.covariance_update =
      node.get_enum("covariance_update", {"joseph", "symmetric"}) == "joseph" ? CovarianceUpdate::kJoseph
                                                                             : CovarianceUpdate::kSymmetric;
  p.reset_on_time_jump_s = node.get_double("reset_on_time_jump_s", Range::non_negative());
  p.health_check_period_s = node.get_double("health_check_period_s", Range::closed(0.0, 10.0));
  p.imu = parse_imu(node.at("imu"));
  p.gravity_alignment = parse_gravity(node.at("gravity_alignment"));
  p.depth = parse_depth(node.at("depth"));
  p.dvl = parse_dvl(node.at("dvl"));
  const YamlNode rig = node.at("rig_pose");
  p.rig_pose = parse_rig(rig);
  // A rig pose is fused at its capture stamp, so one that arrives max_latency_s late must still
  // find its stamp in the history; a longer latency would pass the check and then be too_old.
  if (p.rig_pose.enabled && p.rig_pose.max_latency_s > p.history_length_s) {
    rig.fail("max_latency_s", "must not exceed history_length_s (" + std::to_string(p.history_length_s) +
                                  " s): a pose that late would be older than the history");
  }
  const YamlNode k = node.at("kinematic_model");
  p.kinematic.accel_noise_density_m_s2_sqrt_hz = k.get_double("accel_noise_density_m_s2_sqrt_hz", Range::positive());
  p.kinematic.angular_accel_noise_density_rad_s2_sqrt_hz =
      k.get_double("angular_accel_noise_density_rad_s2_sqrt_hz", Range::positive());
  k.expect_done();
  node.expect_done();
  if (p.reset_on_time_jump_s > 0.0 && p.reset_on_time_jump_s <= p.history_length_s) {
    node.fail("reset_on_time_jump_s", "must be 0 (off) or longer than history_length_s");
  }
  return p;
}

EkfParams load_ekf_params(const std::filesystem::path& path) { return parse_ekf_params(io::YamlNode::load_file(path)); }

}  // namespace netpen::estimation
