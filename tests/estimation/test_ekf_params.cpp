// The EKF config parser: the shipped file loads, and every kind of bad value is rejected with
// file:line: key: message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <sstream>
#include <string>

#include "netpen/estimation/ekf_params.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::estimation {
namespace {

const std::string kConfig = std::string(NETPEN_CONFIG_DIR) + "/estimators/ekf.yaml";

std::string shipped_text() {
  std::ifstream f(kConfig);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

EkfParams parse_text(const std::string& text) { return parse_ekf_params(io::YamlNode::parse_string(text, "ekf.yaml")); }

// Replaces the first occurrence of `from` (which must exist) in the shipped file.
std::string edited(const std::string& from, const std::string& to) {
  std::string s = shipped_text();
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

std::string error_of(const std::string& text) {
  try {
    parse_text(text);
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(EkfParams, ShippedConfigLoads) {
  const EkfParams p = load_ekf_params(kConfig);
  EXPECT_DOUBLE_EQ(p.gravity_m_s2, 9.81);
  EXPECT_EQ(p.init_mode, InitMode::kFirstPose);
  EXPECT_TRUE(p.imu.enabled);
  EXPECT_EQ(p.rig_pose.mask.count(), 6);
  EXPECT_EQ(p.dvl.mask.count(), 3);
  EXPECT_DOUBLE_EQ(p.depth.noise_std_m, 0.002);
  EXPECT_DOUBLE_EQ(p.history_length_s, 0.5);
  EXPECT_EQ(p.history_capacity, 400);
  EXPECT_DOUBLE_EQ(p.health_check_period_s, 0.05);
  EXPECT_DOUBLE_EQ(p.reset_on_time_jump_s, 5.0);
}

TEST(EkfParams, ExtrinsicIsParsedAsZyxEuler) {
  const EkfParams p = parse_text(edited("rig_pose:\n  enabled: true\n",
                                        "rig_pose:\n  enabled: true\n  T_body_rig: {position_m: [0.2, 0.0, -0.1], rpy_deg: [0.0, 0.0, 90.0]}\n"));
  EXPECT_NEAR(p.rig_pose.X_BG.translation().x(), 0.2, 1e-12);
  EXPECT_NEAR(p.rig_pose.X_BG.translation().z(), -0.1, 1e-12);
  // Yaw of +90 deg maps the rig x axis onto body y (FRD: right).
  const Eigen::Vector3d x_in_body = p.rig_pose.X_BG.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_in_body.y(), 1.0, 1e-12);
}

TEST(EkfParams, MaskSubsetParses) {
  const EkfParams p = parse_text(edited("roll: true, pitch: true, yaw: true", "roll: false, pitch: false, yaw: true"));
  EXPECT_FALSE(p.rig_pose.mask.full_rotation());
  EXPECT_EQ(p.rig_pose.mask.count(), 4);
}

TEST(EkfParams, RejectsUnknownKeyWithLocation) {
  const std::string err = error_of(edited("  noise_std_m: 0.002", "  noise_std_m: 0.002\n  noise_sdt_m: 0.1"));
  EXPECT_THAT(err, ::testing::HasSubstr("depth.noise_sdt_m: unknown key"));
  // file:line: prefix (std::regex trips GCC 12 false warnings under the sanitizers).
  const std::string prefix = "ekf.yaml:";
  ASSERT_EQ(err.rfind(prefix, 0), 0u) << err;
  std::size_t k = prefix.size();
  while (k < err.size() && std::isdigit(static_cast<unsigned char>(err[k]))) ++k;
  EXPECT_GT(k, prefix.size()) << err;
  EXPECT_EQ(err.substr(k, 2), ": ") << err;
}

TEST(EkfParams, RejectsNonFinite) {
  EXPECT_THAT(error_of(edited("noise_std_m: 0.002", "noise_std_m: .nan")), ::testing::HasSubstr("depth.noise_std_m"));
  EXPECT_THAT(error_of(edited("max_gap_s: 0.1", "max_gap_s: .inf")), ::testing::HasSubstr("imu.max_gap_s"));
}

TEST(EkfParams, RejectsOutOfRange) {
  EXPECT_THAT(error_of(edited("gyro_noise_density_rad_s_sqrt_hz: 2.0e-4", "gyro_noise_density_rad_s_sqrt_hz: -1")),
              ::testing::HasSubstr("imu.gyro_noise_density_rad_s_sqrt_hz: must be > 0"));
  EXPECT_THAT(error_of(edited("noise_std_m_s: [0.005, 0.005, 0.005]", "noise_std_m_s: [0.005, 0.0, 0.005]")),
              ::testing::HasSubstr("dvl.noise_std_m_s"));
  EXPECT_THAT(error_of(edited("gravity_m_s2: 9.81", "gravity_m_s2: 98.1")), ::testing::HasSubstr("gravity_m_s2"));
  EXPECT_THAT(error_of(edited("history_capacity: 400", "history_capacity: 1")), ::testing::HasSubstr("history_capacity"));
  EXPECT_THAT(error_of(edited("health_check_period_s: 0.05", "health_check_period_s: -0.05")),
              ::testing::HasSubstr("health_check_period_s"));
}

TEST(EkfParams, RejectsMissingKey) {
  EXPECT_THAT(error_of(edited("  covariance_scale: 1.0", "")),
              ::testing::HasSubstr("rig_pose.covariance_scale: missing required key"));
}

TEST(EkfParams, RejectsBadEnumAndEmptyMask) {
  EXPECT_THAT(error_of(edited("init_mode: first_pose", "init_mode: truth")), ::testing::HasSubstr("init_mode: must be one of"));
  EXPECT_THAT(error_of(edited("mask: {x: true, y: true, z: true}", "mask: {x: false, y: false, z: false}")),
              ::testing::HasSubstr("dvl.mask"));
  EXPECT_THAT(error_of(edited("mask: {x: true, y: true, z: true, roll", "mask: {x: true, y: true, z: true, rol")),
              ::testing::HasSubstr("rig_pose.mask"));
}

TEST(EkfParams, RejectsTimeJumpShorterThanHistory) {
  EXPECT_THAT(error_of(edited("reset_on_time_jump_s: 5.0", "reset_on_time_jump_s: 0.2")),
              ::testing::HasSubstr("reset_on_time_jump_s"));
  EXPECT_NO_THROW(parse_text(edited("reset_on_time_jump_s: 5.0", "reset_on_time_jump_s: 0")));
}

TEST(EkfParams, RejectsLatencyBeyondTheHistoryWithLocation) {
  // The review defect: max_latency_s 1.0 with history_length_s 0.5 loaded without an error, and
  // every pose between 0.5 and 1.0 s late passed the latency check only to be too_old.
  const std::string err = error_of(edited("  max_latency_s: 0.5", "  max_latency_s: 1.0"));
  EXPECT_THAT(err, ::testing::HasSubstr("rig_pose.max_latency_s: must not exceed history_length_s"));
  EXPECT_EQ(err.rfind("ekf.yaml:", 0), 0u) << err;
  EXPECT_NO_THROW(parse_text(edited("history_length_s: 0.5", "history_length_s: 1.0")));
}

TEST(EkfParams, InitializationAndPoseResetParse) {
  const EkfParams p = load_ekf_params(kConfig);
  EXPECT_EQ(p.initialization.min_tags, 2);
  EXPECT_EQ(p.initialization.consistent_poses, 5);
  EXPECT_TRUE(p.pose_reset.enabled);
  EXPECT_EQ(p.pose_reset.min_rejected_poses, 20);
  EXPECT_DOUBLE_EQ(p.pose_reset.min_duration_s, 1.0);
  EXPECT_THAT(error_of(edited("min_tags: 2", "min_tags: 0")), ::testing::HasSubstr("initialization.min_tags"));
  EXPECT_THAT(error_of(edited("min_rejected_poses: 20", "min_rejected_poses: 1")),
              ::testing::HasSubstr("pose_reset.min_rejected_poses"));
  EXPECT_THAT(error_of(edited("  rotation_tolerance_rad: 0.1", "  rotation_tolerance_rad: -0.1")),
              ::testing::HasSubstr("pose_reset.rotation_tolerance_rad"));
}

TEST(EkfParams, MissingFileNamesThePath) {
  try {
    load_ekf_params("/nonexistent/ekf.yaml");
    FAIL();
  } catch (const io::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("/nonexistent/ekf.yaml"));
  }
}

}  // namespace
}  // namespace netpen::estimation
