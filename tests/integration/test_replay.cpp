// The onboard boundary, proven: a SIL run records its stack's inputs (netpen run --record-sensors),
// and replaying that log through a fresh onboard::NavigationStack (replay module: no simulator)
// reproduces the run's onboard outputs byte for byte: every control step's state, mission state,
// reference, wrench and thruster commands (onboard.csv) and the estimate trajectory (estimate.tum).
// A damaged log (one IMU sample removed) must give different outputs, so the comparison can fail.
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "netpen/control/load.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/mcap/reader.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/sil_runner.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/onboard/scenario_profile.hpp"
#include "netpen/onboard/step_log.hpp"
#include "netpen/replay/replay.hpp"

namespace netpen {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw std::runtime_error(p.string() + ": cannot read");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("netpen-replay-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The messages of the topics the stack produces (not the truth, not the images), in file order.
std::map<std::string, std::vector<std::vector<std::uint8_t>>> stack_topics(const std::filesystem::path& mcap_path) {
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> out;
  mcap::McapReader r = mcap::McapReader::open(mcap_path);
  r.read_messages([&](const mcap::MessageView& m) {
    const std::string& t = m.channel->topic;
    if (t == "/netpen/estimate" || t == "/tf" || t == "/netpen/wrench" || t == "/netpen/thrusters" ||
        t == "/netpen/localizer/pose" || t == "/netpen/mission/state" || t == "/netpen/path") {
      out[t].emplace_back(m.data.begin(), m.data.end());
    }
  });
  return out;
}

replay::ReplayResult replay_log(const replay::ReplayLog& log, const std::filesystem::path& out) {
  const onboard::OnboardProfile profile = onboard::load_scenario_profile(log.scenario_path);
  const mapping::TagMap map = mapping::load_tag_map(log.map_path);
  onboard::NavigationStack stack(profile, map, onboard::make_controller(profile, log.controller_path));
  replay::ReplayOptions ro;
  ro.out_dir = out;
  return replay::run_replay(log, stack, ro);
}

// The two halves on two threads, pipelined as a vehicle runtime would run them: the front end
// localizes each frame on its own thread (with the navigator's gravity hint at capture) while the
// navigator goes on with the IMU; the navigator waits for a pose only at its delivery stamp.
std::string threaded_replay(const replay::ReplayLog& log) {
  const onboard::OnboardProfile profile = onboard::load_scenario_profile(log.scenario_path);
  const mapping::TagMap map = mapping::load_tag_map(log.map_path);
  onboard::Navigator nav(profile, onboard::make_controller(profile, log.controller_path));
  onboard::VisionFrontEnd front(profile, map);
  struct Job {
    const DetectionFrame* frame;
    Eigen::Vector3d hint;
  };
  std::mutex m;
  std::condition_variable cv;
  std::deque<Job> jobs;
  std::vector<std::optional<RigPoseMeasurement>> results;
  bool done = false;
  std::thread worker([&] {
    for (;;) {
      Job j;
      {
        std::unique_lock<std::mutex> lk(m);
        cv.wait(lk, [&] { return done || !jobs.empty(); });
        if (jobs.empty()) return;
        j = jobs.front();
        jobs.pop_front();
      }
      std::optional<RigPoseMeasurement> pose = front.localize(*j.frame, j.hint);
      {
        std::lock_guard<std::mutex> lk(m);
        results.push_back(std::move(pose));
      }
      cv.notify_all();
    }
  });
  const auto& r = log.recording;
  std::string csv = onboard::control_step_csv_header();
  std::size_t i_imu = 0, i_depth = 0, i_dvl = 0, i_frame = 0, i_delivered = 0;
  for (Time t = 0; t < log.end; t += log.tick_period) {
    while (i_imu < r.imu.size() && r.imu[i_imu].stamp <= t) nav.add_imu(r.imu[i_imu++]);
    while (i_depth < r.depth.size() && r.depth[i_depth].stamp <= t) nav.add_depth(r.depth[i_depth++]);
    while (i_dvl < r.dvl.size() && r.dvl[i_dvl].stamp <= t) nav.add_dvl(r.dvl[i_dvl++]);
    while (i_frame < r.frames.size() && r.frames[i_frame].capture_stamp <= t) {
      {
        std::lock_guard<std::mutex> lk(m);
        jobs.push_back({&r.frames[i_frame++], nav.gravity_hint_rig_m_s2()});
      }
      cv.notify_all();
    }
    // Poses due now: wait for the front end only if it has not finished them yet.
    while (i_delivered < i_frame && r.frames[i_delivered].delivery_stamp <= t) {
      std::unique_lock<std::mutex> lk(m);
      cv.wait(lk, [&] { return results.size() > i_delivered; });
      const std::optional<RigPoseMeasurement> pose = results[i_delivered++];
      lk.unlock();
      if (pose) nav.add_pose(*pose);
    }
    if (const onboard::ControlStep* step = nav.tick(t)) onboard::append_control_step_csv(csv, *step);
  }
  {
    std::lock_guard<std::mutex> lk(m);
    done = true;
  }
  cv.notify_all();
  worker.join();
  return csv;
}

TEST(Replay, ReproducesTheSilRunsOnboardOutputsExactly) {
  if (!std::filesystem::exists(NETPEN_INTEGRATION_MAP)) {
    GTEST_FAIL() << NETPEN_INTEGRATION_MAP << " is missing: ctest makes it first (fixture tank_line_map)";
  }
  const std::filesystem::path out = fresh_dir("sil");
  const mission::Scenario sc = mission::load_scenario(std::string(NETPEN_CONFIG_DIR) + "/scenarios/tank-line.yaml");
  const mapping::TagMap map = mapping::load_tag_map(NETPEN_INTEGRATION_MAP);
  mission::RunOptions o;
  o.controller_path = control::resolve_controller("nfc");
  o.seed = 3;
  o.duration_s = 25.0;  // past the descent and approach: FollowNet with tags in view
  o.show_progress = false;
  o.write_plots = false;
  o.out_dir = out;
  o.map_path = NETPEN_INTEGRATION_MAP;
  o.record_sensors = true;
  const mission::RunResult run = mission::run_mission(sc, map, o);
  ASSERT_FALSE(run.interrupted);
  // The run must have exercised the whole stack, or the equality below proves little.
  ASSERT_GT(run.summary["localizer"]["frames_localized"].get<long>(), 100) << run.summary.dump(2);
  ASSERT_GT(run.summary["errors"]["samples"].get<long>(), 100) << run.summary.dump(2);

  const replay::ReplayLog log = replay::read_replay_log(out / "sensors");
  ASSERT_GT(log.recording.imu.size(), 4000u);
  ASSERT_GT(log.recording.frames.size(), 400u);
  const std::filesystem::path rep = fresh_dir("replay");
  const replay::ReplayResult r = replay_log(log, rep);

  const std::string sil_csv = slurp(out / "onboard.csv");
  EXPECT_EQ(r.control_steps, run.summary["stack"]["control_steps"].get<long>());
  EXPECT_EQ(r.onboard_csv.size(), sil_csv.size());
  EXPECT_TRUE(r.onboard_csv == sil_csv) << "onboard.csv differs between the SIL run and its replay";
  EXPECT_TRUE(slurp(rep / "onboard.csv") == sil_csv);
  EXPECT_TRUE(slurp(rep / "estimate.tum") == slurp(out / "estimate.tum"));
  // run.mcap: the replay logs the stack's topics with the same bytes as the SIL run.
  const auto sil_mcap = stack_topics(out / "run.mcap");
  EXPECT_EQ(sil_mcap.size(), 7u);
  EXPECT_TRUE(stack_topics(rep / "run.mcap") == sil_mcap) << "run.mcap's stack topics differ between the SIL run and its replay";
  EXPECT_EQ(r.summary["fsm_final_state"], run.summary["fsm_final_state"]);
  EXPECT_EQ(r.summary["localizer"], run.summary["localizer"]);

  // The front end on its own thread, pipelined against the navigator: the same decisions.
  EXPECT_TRUE(threaded_replay(log) == sil_csv) << "the two-thread stack decided differently";

  // One IMU sample fewer in the middle of the log: the outputs must change.
  replay::ReplayLog damaged = log;
  damaged.recording.imu.erase(damaged.recording.imu.begin() + static_cast<long>(damaged.recording.imu.size() / 2));
  const replay::ReplayResult d = replay_log(damaged, {});
  EXPECT_FALSE(d.onboard_csv == sil_csv) << "a damaged log replayed identically: the comparison cannot fail";

  std::filesystem::remove_all(out);
  std::filesystem::remove_all(rep);
}

TEST(Replay, RejectsAMissingOrDamagedLog) {
  const std::filesystem::path d = fresh_dir("bad");
  try {
    replay::read_replay_log(d);
    FAIL() << "an empty folder was read as a log";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("replay.yaml: not found"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(d / "replay.yaml");
    f << "tick_period_ns: 1000000\nend_ns: -5\nmap: map.yaml\n";
  }
  try {
    replay::read_replay_log(d);
    FAIL() << "a negative end was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("replay.yaml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("end_ns"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(d);
}

}  // namespace
}  // namespace netpen
