#include <fstream>
#include <sstream>
#include <gtest/gtest.h>

#include "netpen/mission/scenario.hpp"

namespace netpen::mission {
namespace {

std::string config(const std::string& rel) { return std::string(NETPEN_CONFIG_DIR) + "/" + rel; }

TEST(Scenarios, ShippedScenariosLoad) {
  for (const char* name : {"tank-line", "tank-loop", "sea-cage"}) {
    SCOPED_TRACE(name);
    const Scenario s = load_scenario(config(std::string("scenarios/") + name + ".yaml"));
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.world.tags.empty());
    EXPECT_EQ(s.cameras.size(), 1u);
    EXPECT_GE(s.map_builder.reference_tag_id, 0);
  }
}

TEST(Scenarios, UnknownNameListsTheAvailableOnes) {
  try {
    load_scenario("tank-lnie");
    FAIL() << "expected an error";
  } catch (const io::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown scenario name 'tank-lnie'"), std::string::npos) << m;
    EXPECT_NE(m.find("tank-line"), std::string::npos) << m;
  }
}

TEST(Scenarios, UnknownTopLevelKeyIsRejected) {
  const auto dir = std::filesystem::temp_directory_path() / "netpen_scenario_test";
  std::filesystem::create_directories(dir);
  std::string text;
  std::ifstream in(config("scenarios/tank-line.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  // Make relative paths resolve from the temp copy by pointing them at the shipped config.
  for (const char* key : {"vehicle", "camera", "controller", "estimator", "localizer", "map_builder"}) {
    const std::string k = std::string("\n") + key + ": ../";
    const auto pos = text.find(k);
    ASSERT_NE(pos, std::string::npos) << key;
    text.replace(pos, k.size(), std::string("\n") + key + ": " + NETPEN_CONFIG_DIR + "/");
  }
  std::ofstream(dir / "ok.yaml") << text;
  EXPECT_NO_THROW(load_scenario((dir / "ok.yaml").string()));
  std::ofstream(dir / "bad.yaml") << text << "\nmision: {}\n";
  try {
    load_scenario((dir / "bad.yaml").string());
    FAIL() << "expected an error";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mision: unknown key"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace netpen::mission
