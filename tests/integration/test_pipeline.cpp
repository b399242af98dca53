// The camera pipeline (RunOptions::threads = 2: each frame's detection on a second thread) gives the
// same run as one thread, through the faults that change the frame stream's timing: a frozen camera,
// extra latency (several frames in flight), a dropout of every tag and a lost stream. On the world's
// true tag map (the map's accuracy is not what is tested), so it needs no fixture and `make tsan`
// runs it under ThreadSanitizer (label threads).
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "netpen/mission/metrics.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/sil_runner.hpp"
#include "netpen/mission/sim_environment.hpp"

namespace netpen::mission {
namespace {

RunResult run(const Scenario& sc, const mapping::TagMap& map, int threads, double duration_s) {
  RunOptions o;
  o.threads = threads;
  o.seed = 1;
  o.duration_s = duration_s;
  o.show_progress = false;
  o.print_events = false;
  for (const char* f : {"camera_freeze@8+3", "camera_latency@13+5,extra_s=0.4", "no_tags@20+3", "camera_loss@25+2"}) {
    o.faults.push_back(sim::parse_fault_spec(f));
  }
  return run_mission(sc, map, o);
}

TEST(SilCameraPipeline, GivesTheSameRunAsOneThread) {
  const Scenario sc = load_scenario(std::string(NETPEN_CONFIG_DIR) + "/scenarios/tank-line.yaml");
  const mapping::TagMap map = true_tag_map(true_world(sc, 1).world);
  RunResult one = run(sc, map, 1, 30.0);
  RunResult two = run(sc, map, 2, 30.0);
  EXPECT_EQ(one.summary["timing"]["threads"], 1);
  EXPECT_EQ(two.summary["timing"]["threads"], 2);
  one.summary.erase("timing");
  two.summary.erase("timing");
  EXPECT_EQ(one.summary.dump(), two.summary.dump());
  ASSERT_EQ(one.samples.size(), two.samples.size());
  // Bit for bit (NaN where either is: memcmp of each field's bytes, not of the struct's padding).
  const auto same = [](const auto& a, const auto& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (std::size_t i = 0; i < one.samples.size(); ++i) {
    const LogSample& a = one.samples[i];
    const LogSample& b = two.samples[i];
    ASSERT_TRUE(same(a.t_s, b.t_s) && same(a.eta_true, b.eta_true) && same(a.eta_est, b.eta_est) &&
                same(a.eta_ref, b.eta_ref) && same(a.err_x_m, b.err_x_m) && same(a.err_yaw_rad, b.err_yaw_rad) &&
                a.measured == b.measured && a.fsm_state == b.fsm_state && same(a.commands, b.commands) &&
                same(a.pos_err_W_m, b.pos_err_W_m) && same(a.pos_cov_W_m2, b.pos_cov_W_m2))
        << "sample " << i << " at " << a.t_s << " s";
  }
  EXPECT_GT(one.summary["frames"].get<double>(), 0.0) << one.summary.dump(2);
  EXPECT_GT(one.summary["frames_with_detections"].get<double>(), 0.0);
}

}  // namespace
}  // namespace netpen::mission
