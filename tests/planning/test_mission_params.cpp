#include <gtest/gtest.h>

#include <string>

#include "netpen/io/world_io.hpp"
#include "netpen/planning/mission_params.hpp"
#include "test_shapes.hpp"

#ifndef NETPEN_PLANNING_TEST_DIR
#define NETPEN_PLANNING_TEST_DIR "."
#endif

namespace netpen::planning {
namespace {

using io::ConfigError;
using io::YamlNode;

NetBoundary tank_net() { return NetBoundary::from_polygon(test::tank_rectangle(), 0.0, 0.61); }

MissionParams parse(const std::string& yaml) {
  return parse_mission_params(YamlNode::parse_string(yaml, "mission.yaml"));
}
MissionParams parse_with_net(const std::string& yaml) {
  return parse_mission_params(YamlNode::parse_string(yaml, "mission.yaml"), tank_net());
}

// Expects a ConfigError whose message names the key and contains `fragment`.
void expect_error(const std::function<void()>& f, const std::string& key, const std::string& fragment) {
  try {
    f();
    FAIL() << "expected an error for " << key;
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("mission.yaml:"), std::string::npos) << m;
    EXPECT_NE(m.find(key), std::string::npos) << m;
    EXPECT_NE(m.find(fragment), std::string::npos) << m;
  }
}

TEST(MissionParams, ExampleFileParsesWithEveryKey) {
  const auto root = YamlNode::load_file(std::string(NETPEN_PLANNING_TEST_DIR) + "/example_mission.yaml");
  const MissionParams p = parse_mission_params(root.at("mission"), tank_net());
  root.expect_done();
  EXPECT_EQ(p.mode, MissionMode::kLoop);
  EXPECT_DOUBLE_EQ(p.standoff_m, 0.5);
  ASSERT_EQ(p.depths_m.size(), 2u);
  EXPECT_DOUBLE_EQ(p.depths_m[1], 0.4);
  EXPECT_DOUBLE_EQ(p.start_fraction, 0.3);
  EXPECT_DOUBLE_EQ(p.geofence.max_depth_m, 0.55);
  EXPECT_DOUBLE_EQ(p.localization.abort_after_lost_s, 30.0);
  EXPECT_DOUBLE_EQ(p.saturation.threshold_fraction, 0.5);
}

TEST(MissionParams, DefaultsForOptionalKeys) {
  const MissionParams p = parse("standoff_m: 0.5\ndepths_m: [0.3]\n");
  const MissionParams d;
  EXPECT_DOUBLE_EQ(p.speed_m_s, 0.1);
  EXPECT_EQ(p.corner_mode, CornerMode::kStopRotate);
  EXPECT_EQ(p.reflex_join, ReflexJoin::kRound);
  EXPECT_TRUE(std::isnan(p.geofence.max_depth_m));
  EXPECT_DOUBLE_EQ(p.localization.max_pose_age_s, d.localization.max_pose_age_s);
}

TEST(MissionParams, BadInputGivesClearErrors) {
  expect_error([] { parse("standoff_m: 0.5\ndepths_m: [0.3]\nspeed: 0.1\n"); }, "speed", "");
  expect_error([] { parse("standoff_m: .nan\ndepths_m: [0.3]\n"); }, "standoff_m", "");
  expect_error([] { parse("standoff_m: 0.5\ndepths_m: []\n"); }, "depths_m", "at least one");
  expect_error([] { parse("depths_m: [0.3]\n"); }, "standoff_m", "");
  expect_error([] { parse("standoff_m: 0.5\ndepths_m: [0.3]\nmode: zigzag\n"); }, "mode", "");
  expect_error([] { parse("standoff_m: 0.2\ndepths_m: [0.3]\n"); }, "standoff_m", "min_net_distance_m");
  expect_error([] { parse("standoff_m: 0.5\ndepths_m: [0.3]\nlocalization: {max_position_cov_trace_m2: 0.01}\n"); },
               "resume_position_cov_trace_m2", "must not exceed");
  expect_error([] { parse("standoff_m: 0.5\ndepths_m: [0.3]\ngeofence: {min_net: 0.3}\n"); }, "min_net", "");
  expect_error([] { parse("standoff_m: 0.5\ndepths_m: [0.3]\nmode: line\nstart_fraction: 0.5\nend_fraction: 0.5\n"); },
               "end_fraction", "greater");
  // Against the net: a depth layer outside its depth range, a stand-off beyond the inradius.
  expect_error([] { parse_with_net("standoff_m: 0.5\ndepths_m: [0.3, 0.7]\n"); }, "depths_m", "outside the net");
  expect_error([] { parse_with_net("standoff_m: 0.9\ndepths_m: [0.3]\n"); }, "standoff_m", "inradius");
  expect_error([] { parse_with_net("standoff_m: 0.5\ndepths_m: [0.3]\ngeofence: {max_depth_m: 0.25}\n"); },
               "depths_m", "outside the net");
  expect_error([] { parse_with_net("standoff_m: 0.5\ndepths_m: [0.3]\nstart_edge: 7\n"); }, "start_edge", "");
}

TEST(MissionParams, SelfIntersectingNetFromTheScenarioIsAClearError) {
  const auto node = YamlNode::parse_string(
      "polygon_m: [[0, 0], [2, 2], [2, 0], [0, 2]]\ntop_depth_m: 0\nbottom_depth_m: 1\n", "world.yaml");
  const NetSpec spec = io::parse_net_spec(node);
  try {
    NetBoundary::from_net_spec(spec);
    FAIL();
  } catch (const PlanningError& e) {
    EXPECT_NE(std::string(e.what()).find("self-intersecting"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("edge 0"), std::string::npos) << e.what();
  }
}

TEST(MissionParams, ValidateWithoutYaml) {
  MissionParams p;
  p.standoff_m = 0.5;
  p.depths_m = {0.3};
  EXPECT_NO_THROW(validate_mission_params(p, tank_net()));
  p.depths_m = {0.8};
  EXPECT_THROW(validate_mission_params(p, tank_net()), PlanningError);
  p.depths_m = {0.3};
  p.standoff_m = 2.0;
  EXPECT_THROW(validate_mission_params(p, tank_net()), PlanningError);
}

}  // namespace
}  // namespace netpen::planning
