// Injected faults on short seeded tank-line runs (the map of the ctest fixture tank_line_map): the
// onboard stack must find each fault in its data and react as docs/faults.md says. The nominal run
// (seed 1): WaitForLocalization -> Descend 1.1 s, Approach 6.5 s, FollowNet 16.3 s, Return 34.2 s,
// Surface 44.1 s, Done 50.1 s. Bounds are fixed from the docs' rules, not tuned per run.
#include <filesystem>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "netpen/control/load.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/sil_runner.hpp"

namespace netpen::mission {
namespace {

class Faults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(load_scenario(std::string(NETPEN_CONFIG_DIR) + "/scenarios/tank-line.yaml"));
    if (!std::filesystem::exists(NETPEN_INTEGRATION_MAP)) {
      GTEST_FAIL() << NETPEN_INTEGRATION_MAP << " is missing: it is made by test_integration_survey_map (fixture "
                   << "tank_line_map); run this test through ctest";
    }
    map_ = new mapping::TagMap(mapping::load_tag_map(NETPEN_INTEGRATION_MAP));
  }
  static void TearDownTestSuite() {
    delete scenario_;
    delete map_;
  }
  static RunResult run(const std::vector<std::string>& specs, double duration_s, const Scenario* sc = nullptr) {
    if (!map_) throw std::runtime_error("no map (see the set-up failure)");
    RunOptions o;
    o.threads = 1;  // the pipeline's own test: test_pipeline.cpp
    o.seed = 1;
    o.duration_s = duration_s;
    o.show_progress = false;
    o.print_events = false;
    for (const std::string& s : specs) o.faults.push_back(sim::parse_fault_spec(s));
    return run_mission(sc ? *sc : *scenario_, *map_, o);
  }
  static bool has_transition(const nlohmann::json& reaction, const std::string& from, const std::string& to,
                             const std::string& reason_part = "") {
    for (const auto& t : reaction) {
      if (t["from"] == from && t["to"] == to && t["reason"].get<std::string>().find(reason_part) != std::string::npos) return true;
    }
    return false;
  }
  static Scenario* scenario_;
  static mapping::TagMap* map_;
};
Scenario* Faults::scenario_ = nullptr;
mapping::TagMap* Faults::map_ = nullptr;

TEST_F(Faults, CameraLossHoldsThenResumes) {
  const RunResult r = run({"camera_loss@20+4"}, 32.0);
  const auto& s = r.summary;
  ASSERT_EQ(s["faults"].size(), 1u) << s.dump(2);
  const auto& f = s["faults"][0];
  EXPECT_EQ(f["name"], "camera_loss");
  EXPECT_EQ(f["end_s"], 24.0);
  EXPECT_TRUE(has_transition(f["fsm_reaction"], "FollowNet", "Hold", "no localizer pose")) << f.dump(2);
  EXPECT_TRUE(has_transition(f["fsm_reaction"], "Hold", "FollowNet")) << f.dump(2);
  EXPECT_TRUE(f["survived"].get<bool>());
  EXPECT_FALSE(f["recovered_s"].is_null()) << f.dump(2);
  // The events: start and end, in the summary.
  int fault_events = 0;
  for (const auto& e : s["events"]) fault_events += e["what"].get<std::string>().rfind("fault ", 0) == 0;
  EXPECT_EQ(fault_events, 2) << s["events"].dump(2);
}

TEST_F(Faults, NoTagsForTenSecondsIsSurvivedInABlindHold) {
  // Ten seconds on the IMU alone: the FSM holds, the covariance grows past the blind-hold level and
  // the stack stops pushing horizontally (docs/mission-fsm.md). Before the blind hold, Hold
  // station-kept on the drifting estimate and drove the vehicle 2.5 m through the net (Abort).
  const RunResult r = run({"no_tags@20+10"}, 60.0);
  const auto& s = r.summary;
  const auto& f = s["faults"][0];
  EXPECT_TRUE(has_transition(f["fsm_reaction"], "FollowNet", "Hold", "no localizer pose")) << f.dump(2);
  EXPECT_TRUE(has_transition(f["fsm_reaction"], "Hold", "FollowNet")) << f.dump(2);
  EXPECT_TRUE(f["survived"].get<bool>()) << f.dump(2);
  ASSERT_FALSE(f["recovered_s"].is_null()) << f.dump(2);
  EXPECT_GE(s["health"]["blind_holds"].get<int>(), 1) << s["health"].dump();
  EXPECT_GT(s["health"]["blind_hold_s"].get<double>(), 1.0) << s["health"].dump();
  EXPECT_EQ(s["contacts"]["by_surface"].value("net", 0), 0) << s["contacts"].dump();
  EXPECT_GT(s["min_net_distance_m"].get<double>(), 0.3);
}

TEST_F(Faults, ImuDropoutOfTwoSecondsIsSurvived) {
  const RunResult r = run({"imu_dropout@20+2"}, 32.0);
  const auto& s = r.summary;
  const auto& f = s["faults"][0];
  EXPECT_EQ(s["health"]["imu_timeouts"], 1) << s["health"].dump();
  EXPECT_TRUE(has_transition(f["fsm_reaction"], "FollowNet", "Hold", "IMU silent")) << f.dump(2);
  EXPECT_TRUE(has_transition(f["fsm_reaction"], "Hold", "FollowNet")) << f.dump(2);
  EXPECT_TRUE(f["survived"].get<bool>());
  EXPECT_FALSE(f["recovered_s"].is_null()) << f.dump(2);
  EXPECT_LT(f["peak_position_error_m"].get<double>(), 0.1) << f.dump(2);
}

TEST_F(Faults, CameraFreezeIsSeenAsNoFrames) {
  const RunResult r = run({"camera_freeze@20+3"}, 30.0);
  const auto& s = r.summary;
  EXPECT_GE(s["health"]["frames_frozen"].get<long>(), 55) << s["health"].dump();  // 3 s at 20 Hz, the first re-send on
  EXPECT_TRUE(has_transition(s["faults"][0]["fsm_reaction"], "FollowNet", "Hold", "no localizer pose"))
      << s["faults"][0].dump(2);
}

TEST_F(Faults, DepthStuckIsRejectedNotFused) {
  const RunResult r = run({"depth_stuck@20+5"}, 30.0);
  const auto& s = r.summary;
  // 5 s at 50 Hz, less the 24 samples it takes to be sure.
  EXPECT_GE(s["health"]["depth_rejected_stuck"].get<long>(), 250 - 25) << s["health"].dump();
  EXPECT_TRUE(s["faults"][0]["survived"].get<bool>());
}

TEST_F(Faults, DeadThrusterIsFoundReallocatedAndTheMissionEndsDone) {
  const RunResult r = run({"thruster_dead@20,thruster=2"}, 60.0);
  const auto& s = r.summary;
  EXPECT_EQ(s["health"]["thrusters_failed"], nlohmann::json::array({2})) << s["health"].dump();
  bool found = false, reallocated = false;
  for (const auto& e : s["events"]) {
    const std::string w = e["what"];
    if (w.find("thruster M2 marked failed") != std::string::npos) {
      found = true;
      // Two 0.5 s windows after the fault (M2 works hard in FollowNet; an idle thruster gives no evidence).
      EXPECT_LT(e["t_s"].get<double>(), 22.0) << w;
    }
    reallocated = reallocated || w.find("reallocated without M2") != std::string::npos;
  }
  EXPECT_TRUE(found) << s["events"].dump(2);
  EXPECT_TRUE(reallocated);
  EXPECT_EQ(s["outcome"], "Done") << s["fsm_transitions"].dump(2);
  EXPECT_TRUE(s["faults"][0]["survived"].get<bool>());

  // The same fault with the reallocation off: the controller keeps asking the dead thruster.
  Scenario off = *scenario_;
  off.onboard.health.thrusters.reallocate = false;
  const RunResult r_off = run({"thruster_dead@20,thruster=2"}, 60.0, &off);
  const auto& so = r_off.summary;
  EXPECT_EQ(so["health"]["thrusters_failed"], nlohmann::json::array({2}));
  const double mae_on = s["mae_x_m"].get<double>() + s["mae_z_m"].get<double>();
  const double mae_off = so["mae_x_m"].get<double>() + so["mae_z_m"].get<double>();
  EXPECT_GT(mae_off, mae_on) << "reallocated " << mae_on << " m, not " << mae_off << " m";
}

TEST_F(Faults, AConsistentlyWrongStartDoesNotLockTheEkfOut) {
  // The lock-out of issue 19: every tag the vehicle sees at the start is 0.15 m off its mapped pose
  // (moved along the net) for the first 5 s, so the filter starts from a consistent but wrong pose;
  // then the tags are back where the map says and the correct poses disagree with the filter.
  std::vector<std::string> specs;
  for (int tag : {1, 2, 3, 4, 5, 6, 9, 10, 11, 12, 13, 14}) specs.push_back("tag_moved@0+5,tag=" + std::to_string(tag) + ",offset_m=0.15");
  const RunResult r = run(specs, 16.0);
  const auto& s = r.summary;
  const auto& f = s["faults"][0];
  EXPECT_GT(f["peak_position_error_m"].get<double>(), 0.1) << f.dump(2);  // the start was wrong
  ASSERT_FALSE(f["recovered_s"].is_null()) << f.dump(2) << s["ekf"].dump(2);
  EXPECT_LE(f["recovered_s"].get<double>(), 10.0) << f.dump(2);
  EXPECT_GE(s["ekf"]["pose_resets"].get<long>(), 1) << s["ekf"].dump(2);
  EXPECT_TRUE(f["survived"].get<bool>());
}

TEST_F(Faults, ASpoofedTagIsRejectedByTheLocalizer) {
  const RunResult r = run({"tag_spoof@20+10,tag=4,offset_m=0.15"}, 32.0);
  const auto& s = r.summary;
  EXPECT_GT(s["localizer"]["tags_rejected"].get<long>(), 20) << s["localizer"].dump(2);
  EXPECT_LT(s["faults"][0]["peak_position_error_m"].get<double>(), 0.05) << s["faults"][0].dump(2);
  EXPECT_TRUE(s["faults"][0]["survived"].get<bool>());
}

TEST_F(Faults, WithoutFaultsTheSummaryHasEmptyListsAndTheOutcome) {
  const RunResult r = run({}, 3.0);
  EXPECT_TRUE(r.summary["faults"].is_array());
  EXPECT_TRUE(r.summary["faults"].empty());
  EXPECT_TRUE(r.summary["events"].empty());
  EXPECT_EQ(r.summary["outcome"], r.summary["fsm_final_state"]);
}

}  // namespace
}  // namespace netpen::mission
