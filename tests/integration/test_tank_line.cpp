// End-to-end, second half: closed-loop tank-line with the whole onboard stack (rendered camera,
// AprilTag detection, map-based localization, EKF, mission FSM, NFC, allocation) on the 6-DoF
// plant, localizing on the map that test_survey_map built from its survey (the ctest fixture
// `tank_line_map`). Short and seeded so that it runs in CI; the bounds are fixed, not tuned per run.
#include <filesystem>
#include <stdexcept>

#include <gtest/gtest.h>

#include "netpen/control/load.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/sil_runner.hpp"

namespace netpen::mission {
namespace {

class TankLine : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(load_scenario(std::string(NETPEN_CONFIG_DIR) + "/scenarios/tank-line.yaml"));
    if (!std::filesystem::exists(NETPEN_INTEGRATION_MAP)) {
      GTEST_FAIL() << NETPEN_INTEGRATION_MAP << " is missing: it is made by test_integration_survey_map, which ctest "
                   << "runs first (fixture tank_line_map); run that test, or run this one through ctest";
    }
    map_ = new mapping::TagMap(mapping::load_tag_map(NETPEN_INTEGRATION_MAP));
  }
  static void TearDownTestSuite() {
    delete scenario_;
    delete map_;
  }
  static RunResult run(const std::string& controller, std::uint64_t seed) {
    if (!map_) throw std::runtime_error("no map (see the set-up failure)");
    RunOptions o;
    o.controller_path = control::resolve_controller(controller);
    o.seed = seed;
    o.duration_s = 22.0;
    o.show_progress = false;
    return run_mission(*scenario_, *map_, o);
  }
  static Scenario* scenario_;
  static mapping::TagMap* map_;
};
Scenario* TankLine::scenario_ = nullptr;
mapping::TagMap* TankLine::map_ = nullptr;

TEST_F(TankLine, NfcClosedLoopTracksTheNet) {
  const RunResult r = run("nfc", 1);
  const auto& s = r.summary;
  ASSERT_GT(s["errors"]["samples"].get<long>(), 200) << s.dump(2);
  // The paper's NFC figures (8.1 mm, 15.7 mm, 0.120 rad) as the bounds.
  EXPECT_LT(s["mae_x_m"].get<double>(), 0.0081) << s.dump(2);
  EXPECT_LT(s["mae_z_m"].get<double>(), 0.0157) << s.dump(2);
  EXPECT_LT(s["mae_yaw_rad"].get<double>(), 0.120) << s.dump(2);
  EXPECT_LT(s["localization_rmse_m"].get<double>(), 0.01) << s.dump(2);
  EXPECT_GT(s["min_net_distance_m"].get<double>(), 0.3);
  EXPECT_GT(s["frames_with_detections"].get<long>(), s["frames"].get<long>() / 2);
  // Starting at 0.1 m depth the box breaks the surface (reported, harmless); nothing else may touch.
  for (const auto& [surface, steps] : s["contacts"]["by_surface"].items()) {
    EXPECT_EQ(surface, "water_surface") << steps;
  }
  EXPECT_EQ(s["state_source"], "estimate");

  // The timing breakdown must not count anything twice: the components' wall times fit inside
  // the run's wall time (with the camera pipeline, detect runs beside the loop's thread: the loop's
  // components fit, and detect alone fits), and the CPU-timed components inside the process CPU time.
  const auto& timing = s["timing"];
  const bool pipelined = timing["threads"].get<int>() == 2;
  double component_wall_s = 0.0;
  for (const auto& [name, c] : timing["components"].items()) {
    if (name == "rest_cpu") continue;
    EXPECT_GE(c["wall_s"].get<double>(), 0.0) << name;
    if (!(pipelined && name == "detect")) component_wall_s += c["wall_s"].get<double>();
  }
  EXPECT_LE(component_wall_s, timing["wall_time_s"].get<double>()) << timing.dump(2);
  EXPECT_LE(timing["components"]["detect"]["wall_s"].get<double>(), timing["wall_time_s"].get<double>());
  for (const char* name : {"render", "detect", "localize"}) {
    EXPECT_GT(timing["components"][name]["cpu_s"].get<double>(), 0.0) << name;
  }
  EXPECT_GE(timing["components"]["rest_cpu"]["cpu_s"].get<double>(), 0.0) << timing.dump(2);
}

TEST_F(TankLine, SameSeedGivesIdenticalSummaryApartFromTiming) {
  RunResult a = run("pid", 3);
  RunResult b = run("pid", 3);
  a.summary.erase("timing");
  b.summary.erase("timing");
  EXPECT_EQ(a.summary.dump(), b.summary.dump());
  RunResult c = run("pid", 4);
  c.summary.erase("timing");
  EXPECT_NE(a.summary.dump(), c.summary.dump());
}

}  // namespace
}  // namespace netpen::mission
