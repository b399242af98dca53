// netpen ros2-localize: the onboard vision front end, tag-map localizer and EKF as a ROS 2 node over
// DDS (docs/dds.md). Subscribes to a camera's Image or CompressedImage and CameraInfo, and optionally
// Imu and FluidPressure; publishes the estimate (nav_msgs/Odometry), the localizer's pose
// (PoseWithCovarianceStamped), /tf map -> odom -> base_link, /tf_static and /diagnostics.
// The work is rosbridge::RosLocalizer's; this file is the DDS I/O around it.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "netpen/bag/typed_decode.hpp"
#include "netpen/dds/endpoint.hpp"
#include "netpen/dds/participant.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/onboard/profile.hpp"
#include "netpen/onboard/scenario_profile.hpp"
#include "netpen/ros2msg/messages.hpp"
#include "netpen/rosbridge/dds_sink.hpp"
#include "netpen/rosbridge/ros_localizer.hpp"
#include "signals.hpp"

namespace netpen::app {
namespace {

namespace r2 = ros2msg;

struct Opts {
  std::string profile = "tank";
  std::string scenario;
  std::string controller;
  std::string map;
  std::string installation;
  std::string camera;
  std::string image_topic = "/camera/image_raw";
  std::string image_type;  // "raw" | "compressed"; default from the topic name
  std::string camera_info_topic = "/camera/camera_info";
  std::string imu_topic = "/imu/data";
  std::string pressure_topic;
  double duration_s = 0;
  long long max_messages = 0;
  std::optional<long long> domain_id;
  std::string dds_config;
  double diagnostics_hz = 1.0;
  std::string summary_json;
  rosbridge::RosLocalizerOptions loc;
};

// One subscribed topic: its DDS reader, the type decoded, and how many samples did not decode.
struct Input {
  bag::TopicInfo info;
  std::unique_ptr<dds::RawReader> reader;
  long long received = 0;
  long long malformed = 0;
  std::string last_error;
};

Input make_input(dds::Participant& p, const std::string& topic, std::string_view type) {
  Input in;
  in.info.topic = topic;
  in.info.type = type;
  in.info.encoding = bag::Encoding::kCdr;
  in.info.encoding_name = "cdr / ros2msg";
  try {
    in.reader = std::make_unique<dds::RawReader>(p, topic, type, dds::ros_default_qos());
  } catch (const std::invalid_argument& e) {
    throw CommandError(topic + ": " + e.what(), 2);
  }
  return in;
}

void run(const Opts& o) {
  onboard::OnboardProfile profile =
      o.scenario.empty() ? onboard::load_onboard_profile(o.profile) : onboard::load_scenario_profile(o.scenario);
  if (!o.installation.empty()) onboard::replace_installation(profile, o.installation);
  std::filesystem::path map_path = o.map;
  if (map_path.empty()) {
    if (!profile.map_path) throw CommandError("the profile names no map: give --map FILE (a poses.yaml tag map)", 2);
    map_path = *profile.map_path;
  }
  const mapping::TagMap map = mapping::load_tag_map(map_path);
  std::optional<vision::CameraModel> camera;
  if (!o.camera.empty()) camera.emplace(vision::load_camera_file(o.camera));
  if (!camera && o.camera_info_topic.empty())
    throw CommandError("no calibration: give --camera FILE or a --camera-info-topic", 2);
  const bool compressed =
      o.image_type.empty() ? (o.image_topic.size() >= 11 && o.image_topic.ends_with("/compressed")) : o.image_type == "compressed";

  dds::ParticipantOptions po;
  try {
    po.domain_id = dds::choose_domain_id(o.domain_id, std::getenv("ROS_DOMAIN_ID"));
    po.config = dds::choose_config(o.dds_config, std::getenv("CYCLONEDDS_URI"),
                                   std::string(NETPEN_CONFIG_DIR) + "/dds/cyclonedds-loopback.xml");
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what(), 2);
  }
  dds::Participant participant(po);
  rosbridge::DdsTopicSink sink(participant);
  rosbridge::RunTopicOptions topics;
  topics.image_hz = 0;
  topics.diagnostics_hz = o.diagnostics_hz;
  rosbridge::RosRunLog log({rosbridge::installation_frames(profile.installation), &profile.net, &map, {}}, topics, sink);
  rosbridge::RunLogOutput output(log, /*control_topics=*/false);
  rosbridge::RosLocalizer loc(profile, map, o.controller, camera, o.loc, &output);

  Input image = make_input(participant, o.image_topic,
                           compressed ? r2::sensor_msgs::CompressedImage::kTypeName : r2::sensor_msgs::Image::kTypeName);
  std::optional<Input> info, imu, pressure;
  if (o.camera_info_topic.size() && !camera) info = make_input(participant, o.camera_info_topic, r2::sensor_msgs::CameraInfo::kTypeName);
  if (!o.imu_topic.empty()) imu = make_input(participant, o.imu_topic, r2::sensor_msgs::Imu::kTypeName);
  if (!o.pressure_topic.empty()) pressure = make_input(participant, o.pressure_topic, r2::sensor_msgs::FluidPressure::kTypeName);
  std::printf("ros2-localize: DDS domain %u (%s); image %s (%s)%s%s%s%s\n", po.domain_id,
              po.config.empty() ? "CYCLONEDDS_URI" : po.config.c_str(), o.image_topic.c_str(),
              compressed ? "CompressedImage" : "Image", info ? (", camera_info " + o.camera_info_topic).c_str() : "",
              camera ? (", calibration " + o.camera).c_str() : "", imu ? (", imu " + o.imu_topic).c_str() : "",
              pressure ? (", pressure " + o.pressure_topic).c_str() : "");
  std::printf("ros2-localize: publishing /netpen/estimate, /netpen/localizer/pose, /tf, /tf_static, /diagnostics\n");
  std::fflush(stdout);

  const auto* stop = install_interrupt_handler();
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  long long messages = 0;
  long long warnings = 0;
  std::string last_problem;
  const auto warn_new_problem = [&] {
    const std::string& p = loc.stats().last_problem;
    if (p.empty() || p == last_problem) return;
    last_problem = p;
    if (++warnings <= 10) std::fprintf(stderr, "ros2-localize: warning: %s%s\n", p.c_str(), warnings == 10 ? " (further warnings are only counted)" : "");
  };
  // Takes what one reader has; `take` decodes one sample and hands it to the localizer.
  const auto drain = [&](Input& in, auto&& take) {
    std::size_t n = 0;
    in.reader->take(64, [&](std::span<const std::uint8_t> bytes) {
      ++in.received;
      ++messages;
      bag::BagMessage m{&in.info, 0, bytes};
      std::string error;
      if (!take(m, error)) {
        ++in.malformed;
        in.last_error = error;
      }
      ++n;
    });
    return n;
  };
  std::string end = "interrupted";
  for (;;) {
    if (stop->load()) break;
    if (o.duration_s > 0 && Clock::now() - start >= std::chrono::duration<double>(o.duration_s)) {
      end = "--duration reached";
      break;
    }
    if (o.max_messages > 0 && messages >= o.max_messages) {
      end = "--max-messages reached";
      break;
    }
    std::size_t took = 0;
    if (info) took += drain(*info, [&](const bag::BagMessage& m, std::string& e) {
      bag::BagCameraInfo c;
      if (!bag::decode_camera_info(m, c, e)) return false;
      loc.add_camera_info(c);
      return true;
    });
    if (imu) took += drain(*imu, [&](const bag::BagMessage& m, std::string& e) {
      ImuSample s;
      if (!bag::decode_imu(m, s, e)) return false;
      loc.add_imu(s);
      return true;
    });
    if (pressure) took += drain(*pressure, [&](const bag::BagMessage& m, std::string& e) {
      DepthSample s;
      if (!bag::decode_depth(m, o.loc.pressure, s, e)) return false;
      loc.add_depth(s);
      return true;
    });
    took += drain(image, [&](const bag::BagMessage& m, std::string& e) {
      bag::BagImage im;
      if (!bag::decode_image(m, im, e)) return false;
      loc.add_image(im);
      return true;
    });
    warn_new_problem();
    if (took == 0) image.reader->wait(std::chrono::milliseconds(20));
  }
  loc.flush();
  warn_new_problem();
  sink.wait_for_acks(std::chrono::milliseconds(1000));

  const rosbridge::RosLocalizerStats& s = loc.stats();
  nlohmann::json j{{"end", end},
                   {"wall_s", std::chrono::duration<double>(Clock::now() - start).count()},
                   {"images", s.images},
                   {"frames", s.frames},
                   {"frames_with_tags", s.frames_with_tags},
                   {"tags", s.tags},
                   {"poses", s.poses},
                   {"rejected", s.rejected},
                   {"bad_encoding", s.bad_encoding},
                   {"bad_images", s.bad_images},
                   {"wrong_size", s.wrong_size},
                   {"camera_infos", s.camera_infos},
                   {"bad_camera_info", s.bad_camera_info},
                   {"camera_info_changed", s.camera_info_changed},
                   {"imu", s.imu},
                   {"depth", s.depth},
                   {"before_calibration", s.before_calibration},
                   {"late", s.late},
                   {"released_early", s.released_early},
                   {"control_steps", s.control_steps},
                   {"published", sink.stats().written},
                   {"publish_failed", sink.stats().failed}};
  nlohmann::json inputs = nlohmann::json::object();
  for (const Input* in : {&image, info ? &*info : nullptr, imu ? &*imu : nullptr, pressure ? &*pressure : nullptr}) {
    if (!in) continue;
    inputs[in->info.topic] = {{"received", in->received}, {"malformed", in->malformed}, {"last_error", in->last_error}};
  }
  j["inputs"] = inputs;
  if (!s.last_problem.empty()) j["last_problem"] = s.last_problem;
  if (const onboard::NavigationStack* st = loc.stack()) {
    const NavState nav = st->navigator().state();
    j["ekf_valid"] = nav.valid;
  }
  std::printf("ros2-localize: %s after %.1f s: %lld images, %lld frames, %lld with tags, %lld tags, %lld poses, %lld rejected; "
              "%lld IMU, %lld pressure; %lld bad encoding, %lld bad images, %lld wrong size, %lld late; %lld control steps\n",
              end.c_str(), j["wall_s"].get<double>(), s.images, s.frames, s.frames_with_tags, s.tags, s.poses, s.rejected,
              s.imu, s.depth, s.bad_encoding, s.bad_images, s.wrong_size, s.late, s.control_steps);
  for (const auto& [topic, v] : inputs.items()) {
    if (v["malformed"].get<long long>() > 0)
      std::printf("ros2-localize: %s: %lld of %lld samples malformed (last: %s)\n", topic.c_str(), v["malformed"].get<long long>(),
                  v["received"].get<long long>(), v["last_error"].get<std::string>().c_str());
  }
  if (!o.summary_json.empty()) io::write_file_atomic(o.summary_json, j.dump(2) + "\n");
}

}  // namespace

void register_ros2_localize(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "ros2-localize",
      "The onboard vision front end, tag-map localizer and EKF as a ROS 2 node over DDS: subscribes to a camera's "
      "sensor_msgs/Image or CompressedImage and CameraInfo (and optionally Imu and FluidPressure), publishes "
      "/netpen/estimate (nav_msgs/Odometry), /netpen/localizer/pose, /tf map->odom->base_link, /tf_static and "
      "/diagnostics (docs/dds.md). Runs until Ctrl-C, --duration or --max-messages; prints a summary.");
  sub->add_option("--profile", o->profile, "onboard profile (config/onboard/NAME.yaml or FILE): calibration, installation, "
                                           "detector, localizer, EKF")->capture_default_str();
  sub->add_option("--scenario", o->scenario, "take the onboard profile a scenario names instead")->excludes(sub->get_option("--profile"));
  sub->add_option("--map", o->map, "tag map (poses.yaml); default: the profile's map")->check(CLI::ExistingFile);
  sub->add_option("--installation", o->installation, "installation file (the frame tree) instead of the profile's")
      ->check(CLI::ExistingFile);
  sub->add_option("--controller", o->controller, "controller file (the stack's navigator runs it; nothing is commanded)")
      ->check(CLI::ExistingFile);
  sub->add_option("--camera", o->camera, "calibration file (ROS camera_info or Kalibr YAML) instead of the CameraInfo topic")
      ->check(CLI::ExistingFile);
  sub->add_option("--image-topic", o->image_topic, "camera image topic")->capture_default_str();
  sub->add_option("--image-type", o->image_type, "raw (sensor_msgs/Image) or compressed (CompressedImage); default: "
                                                 "compressed when the topic ends in /compressed")
      ->check(CLI::IsMember({"raw", "compressed"}));
  sub->add_option("--camera-info-topic", o->camera_info_topic, "sensor_msgs/CameraInfo topic: the calibration from its first "
                                                               "usable message (ignored with --camera)")->capture_default_str();
  sub->add_option("--imu-topic", o->imu_topic, "sensor_msgs/Imu topic, in the installation's imu axes; \"\" = none")
      ->capture_default_str();
  sub->add_option("--pressure-topic", o->pressure_topic, "sensor_msgs/FluidPressure topic (absolute Pa) for depth; default none");
  sub->add_option("--water-density", o->loc.pressure.water_density_kg_m3, "water density for pressure -> depth (kg/m^3)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  sub->add_option("--surface-pressure", o->loc.pressure.surface_pressure_pa, "pressure at the surface (Pa)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  sub->add_option("--reorder-window", o->loc.reorder_window_s, "seconds (message time) each message waits for older ones")
      ->check(CLI::Range(0.0, 60.0))->capture_default_str();
  sub->add_option("--diagnostics-hz", o->diagnostics_hz, "/diagnostics per second of message time; 0 = none")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  sub->add_option("--duration", o->duration_s, "stop after S wall-clock seconds; 0 = until Ctrl-C")->check(CLI::NonNegativeNumber);
  sub->add_option("--max-messages", o->max_messages, "stop after N input messages; 0 = no limit")->check(CLI::NonNegativeNumber);
  sub->add_option("--ros-domain-id", o->domain_id, "ROS domain id 0..232 (default: $ROS_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
  sub->add_option("--dds-config", o->dds_config, "Cyclone DDS XML configuration (overrides CYCLONEDDS_URI; default: loopback only, "
                                                 "config/dds/cyclonedds-loopback.xml)")->check(CLI::ExistingFile);
  sub->add_option("--summary-json", o->summary_json, "also write the exit summary (counts) to FILE as JSON");
  sub->callback([o] { run(*o); });
}

}  // namespace netpen::app
