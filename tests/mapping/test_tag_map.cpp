// Tag map YAML: round trip, the ENU file convention, and every rejected input.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "netpen/core/frames.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "synthetic.hpp"

namespace netpen::mapping {
namespace {

using ::testing::HasSubstr;

std::string expect_error(const std::string& text) {
  try {
    parse_tag_map(text, "map.yaml");
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

const char* kGood = R"(bodies:
  - lab:
      is_static: true
      default_tag_size: 0.2
      tags:
        - id: 3
          size: 0.1
          pose:
            position: {x: 1.0, y: 2.0, z: -0.5}
            rotation: {x: 0.0, y: 0.0, z: 1.5707963267948966}
        - id: 4
          pose:
            position: {x: 0, y: 0, z: 0}
            rotation: {x: 0, y: 0, z: 0}
            position_noise: {x: 0.001, y: 0.002, z: 0.003}
            rotation_noise: {x: 0.01, y: 0.02, z: 0.03}
          quality: {observations: 12, reprojection_rms_px: 0.4}
)";

TEST(TagMapYaml, ParsesTagSlamSchemaAndConvertsEnuToNed) {
  const TagMap m = parse_tag_map(kGood, "map.yaml");
  ASSERT_EQ(m.tag_count(), 2u);
  const MapTag* t3 = m.find(3);
  ASSERT_NE(t3, nullptr);
  EXPECT_DOUBLE_EQ(t3->size_m, 0.1);
  // ENU (1, 2, -0.5) is NED (2, 1, 0.5): x_ned = y_enu (north), y_ned = x_enu (east), z_ned = -z_enu.
  EXPECT_NEAR((t3->X_WT.translation() - Eigen::Vector3d(2, 1, 0.5)).norm(), 0.0, 1e-12);
  // A +90 deg turn about ENU up maps the tag x axis from ENU east to ENU north = NED north (x).
  const Eigen::Vector3d x_axis_ned = t3->X_WT.linear().col(0);
  EXPECT_NEAR((x_axis_ned - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);
  const MapTag* t4 = m.find(4);
  ASSERT_NE(t4, nullptr);
  EXPECT_DOUBLE_EQ(t4->size_m, 0.2);  // the body's default_tag_size
  EXPECT_EQ(t4->observations, 12);
  EXPECT_DOUBLE_EQ(t4->reprojection_rms_px, 0.4);
  // ENU x/y noise swaps into NED.
  EXPECT_DOUBLE_EQ(t4->position_sigma_m.x(), 0.002);
  EXPECT_DOUBLE_EQ(t4->position_sigma_m.y(), 0.001);
  EXPECT_DOUBLE_EQ(t4->rotation_sigma_rad.z(), 0.03);
  EXPECT_EQ(m.find(99), nullptr);
}

TEST(TagMapYaml, SaveLoadRoundTripIsExactToPrintPrecision) {
  TagMap m = testing::ring_of_tags(9, 1.5, 0.12, 1.0, 1.4);
  m.bodies.front().tags[2].observations = 7;
  m.bodies.front().tags[2].reprojection_rms_px = 0.25;
  m.bodies.front().tags[2].position_sigma_m = Eigen::Vector3d(0.001, 0.002, 0.004);
  m.bodies.front().tags[2].has_sigma = true;
  const auto dir = std::filesystem::temp_directory_path() / "netpen_test_tag_map";
  std::filesystem::create_directories(dir);
  save_tag_map(m, dir / "map.yaml");
  const TagMap r = load_tag_map(dir / "map.yaml");
  ASSERT_EQ(r.tag_count(), m.tag_count());
  for (const auto& t : m.all_tags()) {
    const MapTag* u = r.find(t.id);
    ASSERT_NE(u, nullptr);
    EXPECT_NEAR((u->X_WT.matrix() - t.X_WT.matrix()).cwiseAbs().maxCoeff(), 0.0, 1e-10);
    EXPECT_DOUBLE_EQ(u->size_m, t.size_m);
    EXPECT_EQ(u->observations, t.observations);
    EXPECT_NEAR((u->position_sigma_m - t.position_sigma_m).norm(), 0.0, 1e-12);
    EXPECT_EQ(u->has_sigma, t.has_sigma);
  }
  // The file is in ENU: the first tag's file x is its NED y.
  const io::YamlNode y = io::YamlNode::load_file(dir / "map.yaml");
  // Only the tag with estimated sigmas carries noise keys: no placeholder is written as if estimated.
  EXPECT_FALSE(y.raw()["bodies"][0]["map"]["tags"][0]["pose"]["position_noise"].IsDefined());
  EXPECT_TRUE(y.raw()["bodies"][0]["map"]["tags"][2]["pose"]["position_noise"].IsDefined());
  EXPECT_TRUE(y.raw()["bodies"][0]["map"]["tags"][2]["pose"]["rotation_noise"].IsDefined());
  const double x_file = y.raw()["bodies"][0]["map"]["tags"][0]["pose"]["position"]["x"].as<double>();
  EXPECT_NEAR(x_file, m.bodies.front().tags[0].X_WT.translation().y(), 1e-10);
  std::filesystem::remove_all(dir);
}

TEST(TagMapYaml, RejectsDuplicateIdsWithBothLines) {
  const std::string e = expect_error(R"(bodies:
  - lab:
      tags:
        - id: 1
          size: 0.1
          pose: {position: {x: 0, y: 0, z: 0}, rotation: {x: 0, y: 0, z: 0}}
  - other:
      tags:
        - id: 1
          size: 0.1
          pose: {position: {x: 1, y: 0, z: 0}, rotation: {x: 0, y: 0, z: 0}}
)");
  EXPECT_THAT(e, HasSubstr("map.yaml:9:"));
  EXPECT_THAT(e, HasSubstr("duplicate tag id 1"));
  EXPECT_THAT(e, HasSubstr("line 4"));
}

TEST(TagMapYaml, RejectsNonPositiveSize) {
  const std::string e = expect_error(R"(bodies:
  - lab:
      tags:
        - id: 1
          size: -0.1
          pose: {position: {x: 0, y: 0, z: 0}, rotation: {x: 0, y: 0, z: 0}}
)");
  EXPECT_THAT(e, HasSubstr("map.yaml:5:"));
  EXPECT_THAT(e, HasSubstr("size"));
}

TEST(TagMapYaml, RejectsMalformedRotations) {
  // Too long to be a rotation vector (degrees by mistake).
  EXPECT_THAT(expect_error(R"(bodies:
  - lab:
      tags:
        - id: 1
          size: 0.1
          pose:
            position: {x: 0, y: 0, z: 0}
            rotation: {x: 0, y: 0, z: 90}
)"),
              HasSubstr("map.yaml:8: bodies[0].lab.tags[0].pose.rotation: malformed rotation"));
  // A quaternion-like map with w.
  EXPECT_THAT(expect_error(R"(bodies:
  - lab:
      tags:
        - id: 1
          size: 0.1
          pose:
            position: {x: 0, y: 0, z: 0}
            rotation: {x: 0, y: 0, z: 0, w: 1}
)"),
              HasSubstr("rotation.w: unknown key"));
  // Missing a component, and NaN.
  EXPECT_THAT(expect_error(R"(bodies:
  - lab:
      tags:
        - id: 1
          size: 0.1
          pose: {position: {x: 0, y: 0, z: 0}, rotation: {x: 0, y: 0}}
)"),
              HasSubstr("rotation.z: missing required key"));
  EXPECT_THAT(expect_error(R"(bodies:
  - lab:
      tags:
        - id: 1
          size: 0.1
          pose: {position: {x: 0, y: 0, z: 0}, rotation: {x: .nan, y: 0, z: 0}}
)"),
              HasSubstr("must be finite"));
}

TEST(TagMapYaml, RejectsUnknownKeysAtEveryLevel) {
  EXPECT_THAT(expect_error("bodies: []\nextra: 1\n"), HasSubstr("map.yaml:2: extra: unknown key"));
  EXPECT_THAT(expect_error(R"(bodies:
  - lab:
      colour: red
)"),
              HasSubstr("colour: unknown key"));
  EXPECT_THAT(expect_error(R"(bodies:
  - lab:
      tags:
        - id: 1
          size: 0.1
          sise: 0.1
          pose: {position: {x: 0, y: 0, z: 0}, rotation: {x: 0, y: 0, z: 0}}
)"),
              HasSubstr("map.yaml:6: bodies[0].lab.tags[0].sise: unknown key"));
}

TEST(TagMapYaml, SaveRejectsAnInvalidMap) {
  TagMap m = testing::ring_of_tags(2, 1.0, 0.1, 1.0, 1.0);
  m.bodies.front().tags[1].id = m.bodies.front().tags[0].id;
  EXPECT_THROW(format_tag_map(m), std::invalid_argument);
  m = testing::ring_of_tags(2, 1.0, 0.1, 1.0, 1.0);
  m.bodies.front().tags[0].size_m = 0.0;
  EXPECT_THROW(format_tag_map(m), std::invalid_argument);
}

// Red-team findings (issue 19): an empty map ran a mission that never started; a map cut in half
// loaded 26 of 52 tags with a number truncated mid-digits.
TEST(TagMapYaml, RejectsAMapWithoutTags) {
  EXPECT_THAT(expect_error("bodies: []\n"), HasSubstr("map.yaml:1: bodies: the map holds no tags"));
  EXPECT_THAT(expect_error("bodies:\n  - lab:\n      tags: []\n"), HasSubstr("the map holds no tags"));
}

TEST(TagMapYaml, DetectsTruncation) {
  const TagMap m = testing::ring_of_tags(52, 1.5, 0.12, 1.0, 1.4);
  const std::string text = format_tag_map(m);
  ASSERT_NO_THROW(parse_tag_map(text, "map.yaml"));
  // Every cut is an error, whether inside a number, inside a tag or between two tags.
  int rejected = 0, cuts = 0;
  for (std::size_t n = text.size() / 2; n + 1 < text.size(); n += 37) {
    ++cuts;
    try {
      parse_tag_map(text.substr(0, n), "map.yaml");
    } catch (const io::ConfigError&) {
      ++rejected;
    }
  }
  EXPECT_EQ(rejected, cuts);
  // A cut mid-number (the last line has no newline), named with its line.
  const std::size_t mid = text.find("reprojection_rms_px", text.size() / 2);
  const std::string cut = text.substr(0, text.find('\n', mid) - 2);
  EXPECT_THAT(expect_error(cut), HasSubstr("ends inside a line (truncated?)"));
  // A cut between two tags leaves every line whole: netpen's end line catches it.
  const std::size_t tag = text.find("        - id:", text.size() / 2);
  EXPECT_THAT(expect_error(text.substr(0, tag)), HasSubstr("no end line '# end of netpen tag map: N tags'"));
  // A wrong count in the end line (an edit that dropped a tag).
  std::string edited = text;
  edited.replace(edited.rfind("52 tags"), 7, "53 tags");
  EXPECT_THAT(expect_error(edited), HasSubstr("the end line declares 53 tags, the file holds 52"));
  // A TagSLAM file (no netpen header) needs no end line.
  EXPECT_NO_THROW(parse_tag_map(kGood, "map.yaml"));
}

}  // namespace
}  // namespace netpen::mapping
