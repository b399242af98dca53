#include "netpen/replay/replay.hpp"

#include <stdexcept>

#include "netpen/io/atomic_file.hpp"
#include "netpen/io/progress.hpp"
#include "netpen/io/tum.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/onboard/step_log.hpp"
#include "netpen/planning/mission.hpp"

namespace netpen::replay {
namespace {

// Stamps of one stream must not go backwards: the stack's EKF takes each sensor in stamp order.
template <typename T, typename Stamp>
void check_order(const std::vector<T>& v, Stamp stamp, const char* what, const std::filesystem::path& dir) {
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (stamp(v[i]) < stamp(v[i - 1])) {
      throw std::runtime_error((dir / what).string() + ": record " + std::to_string(i + 1) +
                               ": stamp goes backwards");
    }
  }
}

}  // namespace

ReplayLog read_replay_log(const std::filesystem::path& dir) {
  ReplayLog log;
  log.dir = dir;
  const std::filesystem::path header = dir / "replay.yaml";
  if (!std::filesystem::is_regular_file(header)) {
    throw std::runtime_error(header.string() +
                             ": not found: a sensor log is the folder `netpen run --record-sensors` writes as OUT/sensors/");
  }
  const io::YamlNode y = io::YamlNode::load_file(header);
  const double period = y.get_double("tick_period_ns", io::Range::positive());
  const double end = y.get_double("end_ns", io::Range::non_negative());
  if (period != std::floor(period) || period > 1e12) y.fail("tick_period_ns", "must be a whole number of ns <= 1000 s");
  if (end != std::floor(end) || end > 9e18) y.fail("end_ns", "must be a whole number of ns");
  log.tick_period = static_cast<Time>(period);
  log.end = static_cast<Time>(end);
  log.interrupted = y.get_bool("interrupted", false);
  if (y.has("scenario")) log.scenario_path = y.get_path("scenario");
  if (y.has("profile")) log.profile_path = y.get_path("profile");
  if (!log.scenario_path.empty() && !log.profile_path.empty()) y.fail("profile", "give a scenario or a profile, not both");
  if (y.has("controller")) log.controller_path = y.get_path("controller");
  log.map_path = y.get_path("map");
  y.expect_done();

  log.recording = mapping::read_recording(dir);
  const auto& r = log.recording;
  check_order(r.imu, [](const ImuSample& m) { return m.stamp; }, "imu.csv", dir);
  check_order(r.depth, [](const DepthSample& m) { return m.stamp; }, "depth.csv", dir);
  check_order(r.dvl, [](const DvlSample& m) { return m.stamp; }, "dvl.csv", dir);
  check_order(r.frames, [](const DetectionFrame& m) { return m.capture_stamp; }, "frames.csv", dir);
  return log;
}

ReplayResult run_replay(const ReplayLog& log, onboard::NavigationStack& stack, const ReplayOptions& opt) {
  const mapping::SurveyRecording& r = log.recording;
  if (log.tick_period <= 0) throw std::invalid_argument("replay: tick period must be > 0");
  ReplayResult res;
  std::string tum;
  std::optional<io::ProgressBar> bar;
  if (opt.show_progress) bar.emplace("netpen replay", to_seconds(log.end));
  std::size_t i_imu = 0, i_depth = 0, i_dvl = 0, i_frame = 0;
  Time t = 0;
  Time next_progress = 0;
  std::optional<rosbridge::McapRunLog> mcap;
  if (!opt.out_dir.empty() && opt.mcap.enabled) {
    std::filesystem::create_directories(opt.out_dir);
    mcap.emplace(opt.out_dir / "run.mcap", opt.mcap_scene, opt.mcap);
    mcap->write_static(0);
  }
  for (; t < log.end; t += log.tick_period) {
    while (i_imu < r.imu.size() && r.imu[i_imu].stamp <= t) stack.add_imu(r.imu[i_imu++]);
    while (i_depth < r.depth.size() && r.depth[i_depth].stamp <= t) stack.add_depth(r.depth[i_depth++]);
    while (i_dvl < r.dvl.size() && r.dvl[i_dvl].stamp <= t) stack.add_dvl(r.dvl[i_dvl++]);
    while (i_frame < r.frames.size() && r.frames[i_frame].capture_stamp <= t) {
      const DetectionFrame& frame = r.frames[i_frame++];
      const std::optional<RigPoseMeasurement> pose = stack.add_detections(frame);
      if (mcap) {
        mcap->count_detections(frame);
        if (pose) mcap->write_localizer_pose(*pose);
      }
    }
    if (const onboard::ControlStep* step = stack.tick(t)) {
      if (mcap) mcap->write_step(*step, stack);
      onboard::append_control_step_csv(res.onboard_csv, *step);
      if (step->nav.valid) io::append_tum_line(tum, to_seconds(t), make_pose(step->nav.q_WB, step->nav.p_WB_m));
      ++res.control_steps;
    }
    if (bar && t >= next_progress) {
      bar->update(to_seconds(t));
      next_progress = t + from_seconds(0.5);
    }
  }
  if (bar) bar->finish();
  if (mcap) {
    mcap->write_diagnostics(t, &stack);
    mcap->close();
  }
  res.onboard_csv.insert(0, onboard::control_step_csv_header());

  const onboard::Navigator& nav = stack.navigator();
  nlohmann::json& s = res.summary;
  s["replayed_time_s"] = to_seconds(t);
  s["recording_interrupted"] = log.interrupted;
  s["inputs"] = {{"imu", i_imu}, {"depth", i_depth}, {"dvl", i_dvl}, {"frames", i_frame},
                 {"imu_after_end", r.imu.size() - i_imu}, {"frames_after_end", r.frames.size() - i_frame}};
  s["control_steps"] = res.control_steps;
  s["controller"] = nav.controller().name();
  s["fsm_transitions"] = nlohmann::json::array();
  for (const auto& tr : nav.mission().transitions()) {
    s["fsm_transitions"].push_back({{"t_s", to_seconds(tr.stamp)},
                                    {"from", planning::to_string(tr.from)},
                                    {"to", planning::to_string(tr.to)},
                                    {"reason", tr.reason}});
  }
  onboard::add_stack_counters(stack, s);

  if (!opt.out_dir.empty()) {
    std::filesystem::create_directories(opt.out_dir);
    io::write_file_atomic(opt.out_dir / "onboard.csv", res.onboard_csv);
    io::write_file_atomic(opt.out_dir / "estimate.tum",
                          "# t x y z qx qy qz qw  (ENU map frame, FLU base_link; netpen EKF estimate)\n" + tum);
    io::write_file_atomic(opt.out_dir / "summary.json", s.dump(2) + "\n");
  }
  return res;
}

}  // namespace netpen::replay
