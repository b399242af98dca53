// The honest twin's draw machinery (sim/perturbation.hpp): reproducible named streams, and a
// world file without `perturbations:` is its own truth.
#include <gtest/gtest.h>

#include <set>

#include "netpen/io/yaml_node.hpp"
#include "netpen/sim/perturbation.hpp"
#include "netpen/sim/sim_world.hpp"

namespace netpen::sim {
namespace {

TEST(PerturbationRng, AStreamIsAFunctionOfTheSeedAndItsNameAlone) {
  const PerturbationRng a(42), b(42), c(43);
  EXPECT_EQ(a.stream("camera")(), b.stream("camera")());
  EXPECT_NE(a.stream("camera")(), c.stream("camera")());
  EXPECT_NE(a.stream("camera")(), a.stream("thrusters")());
  // Names differing in one character, and seeds 0..999, give distinct first draws.
  std::set<std::uint64_t> firsts;
  for (std::uint64_t s = 0; s < 1000; ++s) firsts.insert(PerturbationRng(s).stream("imu")());
  firsts.insert(PerturbationRng(0).stream("imv")());
  EXPECT_EQ(firsts.size(), 1001u);
}

TEST(PerturbationRng, DrawsAreUniformlySpread) {
  // The mean of 1e4 unit draws from one stream: 0.5 within 4 standard errors (0.0029 each).
  auto e = PerturbationRng(7).stream("tags");
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double sum = 0.0;
  for (int i = 0; i < 10000; ++i) sum += u(e);
  EXPECT_NEAR(sum / 10000.0, 0.5, 4 * 0.0029);
}

TEST(Perturbation, AWorldWithoutTheSectionIsItsOwnTruth) {
  const SimWorld design = load_sim_world("tank");
  EXPECT_FALSE(design.perturbations.enabled);
  PerturbationDraw d;
  d.add("stale", 1.0);
  const SimWorld w = draw_true_world(design, 123, &d);
  EXPECT_TRUE(d.values.empty());
  EXPECT_EQ(w.vehicle.body.mass_kg, design.vehicle.body.mass_kg);
  EXPECT_EQ(w.cameras.front().intrinsics().fx, design.cameras.front().intrinsics().fx);
}

TEST(Perturbation, UnknownKeysAreRejectedWithTheirLine) {
  const auto node = io::YamlNode::parse_string("enabled: true\nsensing: {}\nactuaton: {}\n", "w.yaml");
  try {
    parse_perturbation_spec(node);
    FAIL() << "accepted an unknown key";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("w.yaml:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("actuaton"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace netpen::sim

namespace netpen::sim {
namespace {

TEST(PerturbationDraw, FindReturnsTheFirstValueOfANameOrNothing) {
  PerturbationDraw d;
  d.add("camera.fx", 1.5);
  d.add("camera.fy", -2.0);
  d.add("camera.fx", 9.0);
  EXPECT_EQ(d.find("camera.fx"), 1.5);
  EXPECT_EQ(d.find("camera.fy"), -2.0);
  EXPECT_FALSE(d.find("camera.cx").has_value());
  EXPECT_FALSE(PerturbationDraw{}.find("camera.fx").has_value());
}

TEST(PerturbationSelection, GroupsSelectTheirEffectsAndNothingElse) {
  const auto s = PerturbationSelection::parse("camera,thrusters.scale");
  EXPECT_TRUE(s.enabled("camera.intrinsics"));
  EXPECT_TRUE(s.enabled("camera"));
  EXPECT_FALSE(s.enabled("cameras.intrinsics"));
  EXPECT_TRUE(s.enabled("thrusters.scale"));
  EXPECT_FALSE(s.enabled("thrusters.deadband"));
  EXPECT_FALSE(s.enabled("thrusters"));
  EXPECT_EQ(s.describe(), "camera,thrusters.scale");
  EXPECT_TRUE(PerturbationSelection::parse("all").enabled("anything"));
  EXPECT_FALSE(PerturbationSelection::parse("none").enabled("camera.intrinsics"));
  EXPECT_THROW(PerturbationSelection::parse("camera,,imu"), std::invalid_argument);
  EXPECT_THROW(PerturbationSelection::parse(""), std::invalid_argument);
}

}  // namespace
}  // namespace netpen::sim
