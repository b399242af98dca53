// camera_sim: parsing and validation.
#include <cmath>

#include <gtest/gtest.h>

#include "netpen/io/yaml_node.hpp"
#include "netpen/sim/sensors/camera_sim_params.hpp"

namespace netpen::sim {
namespace {

CameraSimParams parse(const std::string& text) {
  return parse_camera_sim_params(io::YamlNode::parse_string(text, "camera_sim.yaml"));
}

TEST(CameraSimParams, ParsesEverySection) {
  const auto p = parse(R"(
rate_hz: 15
latency_s: 0.02
processing_delay_s: 0.03
seed: 9
tag_family: tagStandard41h12
antialias_samples: 8
water: {type: harbour, backscatter: 0.2}
lighting: {ambient: 0.5, lamp_power: 0.7, lamp_beam_sigma_deg: 25, lamp_min_range_m: 0.3}
blur: {defocus_sigma_px: 0.6, forward_scatter_sigma_px: 2, forward_scatter_per_m: 0.3, exposure_s: 0.01}
sensor: {vignetting_exponent: 4, white_level_dn: 200, gain_e_per_dn: 3, read_noise_dn: 1.5}
appearance: {tag_black: 0.1, tag_white: 0.8, tag_back: 0.3, wall: 0.4, floor: 0.3, seabed: 0.2, surface: 0.7,
             texture_contrast: 0.2}
)");
  EXPECT_DOUBLE_EQ(p.rate_hz, 15);
  EXPECT_EQ(p.seed, 9);
  EXPECT_EQ(p.tag_family, "tagStandard41h12");
  EXPECT_EQ(p.water_type, WaterType::kHarbour);
  EXPECT_DOUBLE_EQ(p.attenuation_per_m, attenuation_for_water_type(WaterType::kHarbour));
  EXPECT_DOUBLE_EQ(p.lamp_beam_sigma_deg, 25);
  EXPECT_DOUBLE_EQ(p.exposure_s, 0.01);
  EXPECT_DOUBLE_EQ(p.white_level_dn, 200);
  EXPECT_DOUBLE_EQ(p.surface, 0.7);
  EXPECT_EQ(p.delivery_delay(), from_seconds(0.05));
  EXPECT_EQ(p.period(), from_seconds(1.0 / 15));
}

TEST(CameraSimParams, EmptySectionIsClearWater) {
  const auto p = parse("{}");
  EXPECT_EQ(p.water_type, WaterType::kClear);
  EXPECT_EQ(p.attenuation_per_m, 0.0);
  EXPECT_EQ(p.gain_e_per_dn, 0.0);
  EXPECT_EQ(p.exposure_s, 0.0);
}

TEST(CameraSimParams, CustomWaterNeedsItsCoefficient) {
  EXPECT_DOUBLE_EQ(parse("water: {type: custom, attenuation_per_m: 1.25}").attenuation_per_m, 1.25);
  EXPECT_THROW(parse("water: {type: custom}"), io::ConfigError);
  EXPECT_THROW(parse("water: {type: coastal, attenuation_per_m: 1.0}"), io::ConfigError);
}

TEST(CameraSimParams, RejectsBadValuesWithLocation) {
  EXPECT_THROW(parse("rate_hz: .nan"), io::ConfigError);
  EXPECT_THROW(parse("rate_hz: 0"), io::ConfigError);
  EXPECT_THROW(parse("blur: {defocus_sigma_px: -1}"), io::ConfigError);
  EXPECT_THROW(parse("water: {type: muddy}"), io::ConfigError);
  EXPECT_THROW(parse("tag_family: tag99h1"), io::ConfigError);
  EXPECT_THROW(parse("appearance: {tag_black: 0.9, tag_white: 0.5}"), io::ConfigError);
  try {
    parse("seed: 1\nblur: {defocus_sigma: 1}\n");
    FAIL() << "unknown key accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("camera_sim.yaml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("defocus_sigma"), std::string::npos) << e.what();
  }
}

TEST(CameraSimParams, FrameSeedsDifferPerFrameAndScenario) {
  CameraSimParams a, b;
  a.seed = 1;
  b.seed = 2;
  EXPECT_NE(a.frame_seed(0), a.frame_seed(1));
  EXPECT_NE(a.frame_seed(0), b.frame_seed(0));
  EXPECT_EQ(a.frame_seed(5), a.frame_seed(5));
}

}  // namespace
}  // namespace netpen::sim
