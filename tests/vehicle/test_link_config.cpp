#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "netpen/io/yaml_node.hpp"
#include "netpen/onboard/profile.hpp"
#include "netpen/vehicle/link_config.hpp"

using namespace netpen;
using namespace netpen::vehicle;

namespace {
const std::string kFile = std::string(NETPEN_CONFIG_DIR) + "/vehicle_links/ardusub-bluerov2.yaml";

std::string shipped() {
  std::ifstream in(kFile);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
std::string error_of(const std::string& text) {
  try {
    parse_link_config(io::YamlNode::parse_string(text, "link.yaml"), "link.yaml");
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(LinkConfig, TheShippedFileIsTheArduSubVectoredFrameAndTheProfilesNameIt) {
  const LinkConfig c = load_link_config(kFile);
  EXPECT_EQ(c.control_mode, ControlMode::kWrench);
  const FirmwareBelief v = FirmwareBelief::ardusub_vectored();
  for (std::size_t i = 0; i < kThrusterCount; ++i) {
    EXPECT_EQ(c.firmware.motors[i].forward, v.motors[i].forward) << i;
    EXPECT_EQ(c.firmware.motors[i].lateral, v.motors[i].lateral) << i;
    EXPECT_EQ(c.firmware.motors[i].yaw, v.motors[i].yaw) << i;
    EXPECT_EQ(c.firmware.motors[i].throttle, v.motors[i].throttle) << i;
    EXPECT_EQ(c.firmware.motors[i].forward_coupling_direction, v.motors[i].forward_coupling_direction) << i;
  }
  EXPECT_FALSE(c.depth.calibrate_surface);  // the tank scenarios start under the surface: a fixed pressure
  EXPECT_EQ(c.depth.surface_pressure_hpa, 1013.25);
  EXPECT_EQ(c.gcs_sysid, 255);
  const onboard::OnboardProfile p = onboard::load_onboard_profile(std::string(NETPEN_CONFIG_DIR) + "/onboard/tank.yaml");
  ASSERT_TRUE(p.vehicle_link_path.has_value());
  EXPECT_EQ(std::filesystem::canonical(*p.vehicle_link_path), std::filesystem::canonical(kFile));
}

TEST(LinkConfig, BadKeysAreReportedWithFileLineAndKey) {
  const std::string good = shipped();
  ASSERT_EQ(error_of(good), "");
  std::string t = std::regex_replace(good, std::regex("control_mode: wrench"), "control_mode: wrenchh");
  EXPECT_NE(error_of(t).find("link.yaml:"), std::string::npos);
  EXPECT_NE(error_of(t).find("control_mode"), std::string::npos);
  t = std::regex_replace(good, std::regex("hold_s: 5.0"), "hold_s: -1");
  EXPECT_NE(error_of(t).find("hold_s"), std::string::npos);
  t = std::regex_replace(good, std::regex("retries: 3"), "retries: 3, retry: 2");
  EXPECT_NE(error_of(t).find("retry"), std::string::npos);
  t = std::regex_replace(good, std::regex("direction: 1, forward_coupling: -1\\}"), "direction: 0, forward_coupling: -1}");
  EXPECT_NE(error_of(t).find("direction"), std::string::npos);
  t = std::regex_replace(good, std::regex("surface_pressure_hpa: 1013.25"),
                         "surface_pressure_hpa: 1013.25\n    calibration_samples: 20");
  EXPECT_NE(error_of(t).find("calibration_samples"), std::string::npos);  // only with calibrate
  t = std::regex_replace(good, std::regex("surface_pressure_hpa: 1013.25"),
                         "surface_pressure_hpa: calibrate\n    calibration_samples: 20");
  EXPECT_EQ(error_of(t), "");
}
