#include "netpen/replay/bag_replay.hpp"

#include <map>

#include "netpen/bag/typed_decode.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/progress.hpp"
#include "netpen/io/tum.hpp"
#include "netpen/onboard/step_log.hpp"
#include "netpen/planning/mission.hpp"

namespace netpen::replay {
namespace {

// The localizer's outputs into run.mcap (when open), onboard.csv and estimate.tum.
class Outputs : public rosbridge::RosLocalizerObserver {
 public:
  explicit Outputs(rosbridge::RosRunLog* log) {
    if (log) mcap_.emplace(*log, /*control_topics=*/true);
  }
  void on_stack(onboard::NavigationStack& stack, Time stamp) override {
    if (mcap_) mcap_->on_stack(stack, stamp);
  }
  void on_frame(const DetectionFrame& frame, const std::optional<RigPoseMeasurement>& pose) override {
    if (mcap_) mcap_->on_frame(frame, pose);
  }
  void on_step(const onboard::ControlStep& step, const onboard::NavigationStack& stack) override {
    if (mcap_) mcap_->on_step(step, stack);
    onboard::append_control_step_csv(csv, step);
    if (step.nav.valid) io::append_tum_line(tum, to_seconds(step.stamp), make_pose(step.nav.q_WB, step.nav.p_WB_m));
    last_stamp = step.stamp;
  }
  std::string csv, tum;
  Time last_stamp = 0;

 private:
  std::optional<rosbridge::RunLogOutput> mcap_;
};

void expect_kind(const bag::BagSource& b, const std::string& topic, const char* option,
                 std::initializer_list<bag::MessageKind> kinds, const char* expected) {
  const bag::TopicInfo& t = b.topic(topic);
  for (const bag::MessageKind k : kinds) {
    if (bag::kind_of(t) == k) return;
  }
  throw bag::BagError(b.path() + ": " + option + " " + topic + " is " + t.type + " (" + t.encoding_name + "), not " + expected);
}

}  // namespace

void check_topics(const bag::BagSource& b, const BagTopics& topics) {
  using K = bag::MessageKind;
  if (topics.image.empty()) throw bag::BagError(b.path() + ": no image topic given");
  expect_kind(b, topics.image, "--image-topic", {K::kImage, K::kCompressedImage}, "sensor_msgs/Image or CompressedImage");
  if (!topics.camera_info.empty())
    expect_kind(b, topics.camera_info, "--camera-info-topic", {K::kCameraInfo}, "sensor_msgs/CameraInfo");
  if (!topics.imu.empty()) expect_kind(b, topics.imu, "--imu-topic", {K::kImu}, "sensor_msgs/Imu");
  if (!topics.pressure.empty()) expect_kind(b, topics.pressure, "--pressure-topic", {K::kFluidPressure}, "sensor_msgs/FluidPressure");
}

BagReplayResult run_bag_replay(bag::BagSource& b, const BagTopics& topics, const onboard::OnboardProfile& profile,
                               const mapping::TagMap& map, const std::filesystem::path& controller,
                               const std::optional<vision::CameraModel>& camera, const BagReplayOptions& opt) {
  check_topics(b, topics);
  if (!camera && topics.camera_info.empty()) throw std::invalid_argument("no calibration: give a camera file or a CameraInfo topic");
  std::optional<rosbridge::McapRunLog> mcap;
  if (!opt.out_dir.empty() && opt.mcap.enabled) {
    std::filesystem::create_directories(opt.out_dir);
    rosbridge::McapLogOptions mo = opt.mcap;
    mcap.emplace(opt.out_dir / "run.mcap", rosbridge::McapScene{rosbridge::installation_frames(profile.installation), &profile.net, &map, {}},
                 mo);
  }
  Outputs out(mcap ? &*mcap : nullptr);
  rosbridge::RosLocalizer loc(profile, map, controller, camera, opt.localizer, &out);

  std::vector<std::string> names{topics.image};
  for (const std::string* t : {&topics.camera_info, &topics.imu, &topics.pressure}) {
    if (!t->empty()) names.push_back(*t);
  }
  struct TopicCount {
    long long read = 0, undecodable = 0;
    std::string last_error;
  };
  std::map<std::string, TopicCount> counts;
  Time first = 0, last = 0;
  bool any = false;
  Time span_ns = 0;
  for (const auto& n : names) {
    const bag::TopicInfo& t = b.topic(n);
    if (t.count > 0) span_ns = std::max(span_ns, t.last_ns - b.topic(names.front()).first_ns);
  }
  std::optional<io::ProgressBar> bar;
  if (opt.show_progress) bar.emplace("netpen replay", std::max(1e-9 * static_cast<double>(span_ns), 1e-3));
  Time next_progress = 0;
  const Time t_progress0 = b.topic(names.front()).first_ns;
  b.read(names, [&](const bag::BagMessage& m) {
    TopicCount& c = counts[m.topic->topic];
    ++c.read;
    std::string error;
    bool ok = false;
    switch (bag::kind_of(*m.topic)) {
      case bag::MessageKind::kImage:
      case bag::MessageKind::kCompressedImage: {
        bag::BagImage im;
        ok = bag::decode_image(m, im, error);
        if (ok) loc.add_image(im);
        break;
      }
      case bag::MessageKind::kCameraInfo: {
        bag::BagCameraInfo ci;
        ok = bag::decode_camera_info(m, ci, error);
        if (ok && !camera) loc.add_camera_info(ci);
        break;
      }
      case bag::MessageKind::kImu: {
        ImuSample s;
        ok = bag::decode_imu(m, s, error);
        if (ok) loc.add_imu(s);
        break;
      }
      case bag::MessageKind::kFluidPressure: {
        DepthSample s;
        ok = bag::decode_depth(m, opt.localizer.pressure, s, error);
        if (ok) loc.add_depth(s);
        break;
      }
      default:
        error = "not a type the replay reads";
    }
    if (!ok) {
      ++c.undecodable;
      c.last_error = error;
    }
    if (!any) first = m.log_time_ns;
    any = true;
    last = m.log_time_ns;
    if (bar && m.log_time_ns >= next_progress) {
      bar->update(1e-9 * static_cast<double>(m.log_time_ns - t_progress0));
      next_progress = m.log_time_ns + from_seconds(0.5);
    }
  });
  loc.flush();
  if (bar) bar->finish();
  if (mcap) {
    mcap->write_diagnostics(out.last_stamp, loc.stack());
    mcap->close();
  }

  BagReplayResult res;
  res.onboard_csv = onboard::control_step_csv_header() + out.csv;
  res.estimate_tum = "# t x y z qx qy qz qw  (ENU map frame, FLU base_link; netpen EKF estimate; t = the bag's stamps, s)\n" + out.tum;
  res.control_steps = loc.stats().control_steps;
  nlohmann::json& s = res.summary;
  s["bag"] = b.path();
  s["format"] = b.format();
  s["log_time_span_s"] = any ? 1e-9 * static_cast<double>(last - first) : 0.0;
  nlohmann::json in = nlohmann::json::object();
  for (const auto& [topic, c] : counts) {
    in[topic] = {{"read", c.read}, {"undecodable", c.undecodable}};
    if (!c.last_error.empty()) in[topic]["last_error"] = c.last_error;
  }
  s["topics"] = in;
  const rosbridge::RosLocalizerStats& st = loc.stats();
  s["localizer_input"] = {{"images", st.images},
                          {"frames", st.frames},
                          {"frames_with_tags", st.frames_with_tags},
                          {"tags", st.tags},
                          {"poses", st.poses},
                          {"rejected", st.rejected},
                          {"bad_encoding", st.bad_encoding},
                          {"bad_images", st.bad_images},
                          {"wrong_size", st.wrong_size},
                          {"camera_infos", st.camera_infos},
                          {"bad_camera_info", st.bad_camera_info},
                          {"camera_info_changed", st.camera_info_changed},
                          {"imu", st.imu},
                          {"depth", st.depth},
                          {"before_calibration", st.before_calibration},
                          {"late", st.late},
                          {"released_early", st.released_early}};
  if (!st.last_problem.empty()) s["localizer_input"]["last_problem"] = st.last_problem;
  s["problems"] = b.problems();
  s["control_steps"] = res.control_steps;
  if (const onboard::NavigationStack* stack = loc.stack()) {
    const onboard::Navigator& nav = stack->navigator();
    s["controller"] = nav.controller().name();
    s["fsm_transitions"] = nlohmann::json::array();
    for (const auto& tr : nav.mission().transitions()) {
      s["fsm_transitions"].push_back({{"t_s", to_seconds(tr.stamp)},
                                      {"from", planning::to_string(tr.from)},
                                      {"to", planning::to_string(tr.to)},
                                      {"reason", tr.reason}});
    }
    onboard::add_stack_counters(*stack, s);
  }
  if (!opt.out_dir.empty()) {
    std::filesystem::create_directories(opt.out_dir);
    io::write_file_atomic(opt.out_dir / "onboard.csv", res.onboard_csv);
    io::write_file_atomic(opt.out_dir / "estimate.tum", res.estimate_tum);
    io::write_file_atomic(opt.out_dir / "summary.json", s.dump(2) + "\n");
  }
  return res;
}

}  // namespace netpen::replay
