// netpen replay: the onboard stack on a recorded sensor log, or on a ROS 1 / ROS 2 MCAP bag's camera,
// IMU and pressure topics (--bag), with no simulator. This file uses the replay, bag and onboard modules
// only (the `netpen` binary links the simulator for its other commands).
#include <cstdio>

#include "bag_listing.hpp"
#include "commands.hpp"
#include "netpen/replay/bag_replay.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/onboard/scenario_profile.hpp"
#include "mcap_options.hpp"
#include "netpen/replay/replay.hpp"

namespace netpen::app {

namespace {

struct Opts {
  std::string log;
  std::string profile;
  std::string scenario;
  std::string controller;
  std::string map;
  std::string out;
  bool quiet = false;
  rosbridge::McapLogOptions mcap;
  // --bag
  std::string bag;
  replay::BagTopics topics;
  std::string camera;
  std::string installation;
  rosbridge::RosLocalizerOptions localizer;
};

void replay_bag(const Opts& o) {
  onboard::OnboardProfile profile;
  if (!o.profile.empty()) {
    profile = onboard::load_onboard_profile(o.profile);
  } else if (!o.scenario.empty()) {
    profile = onboard::load_scenario_profile(o.scenario);
  } else {
    throw CommandError("--bag: give --profile FILE or --scenario NAME (what the vehicle believes)", 2);
  }
  if (!o.installation.empty()) onboard::replace_installation(profile, o.installation);
  std::filesystem::path map_path = o.map;
  if (map_path.empty()) {
    if (!profile.map_path) throw CommandError("--bag: the profile names no map: give --map FILE", 2);
    map_path = *profile.map_path;
  }
  if (o.topics.image.empty()) throw CommandError("--bag needs --image-topic", 2);
  std::optional<vision::CameraModel> camera;
  if (!o.camera.empty()) camera.emplace(vision::load_camera_file(o.camera));
  if (!camera && o.topics.camera_info.empty()) throw CommandError("--bag: give --camera FILE or --camera-info-topic T", 2);
  const mapping::TagMap map = mapping::load_tag_map(map_path);
  const auto b = open_bag_or_fail(o.bag);
  replay::BagReplayOptions ro;
  ro.out_dir = o.out.empty() ? std::filesystem::path(o.bag).parent_path() / (std::filesystem::path(o.bag).stem().string() + "-replay")
                             : std::filesystem::path(o.out);
  ro.show_progress = !o.quiet;
  ro.mcap = o.mcap;
  ro.localizer = o.localizer;
  replay::BagReplayResult r;
  try {
    r = replay::run_bag_replay(*b, o.topics, profile, map, o.controller, camera, ro);
  } catch (const bag::BagError& e) {
    throw CommandError(e.what(), 2);
  }
  const auto& in = r.summary["localizer_input"];
  std::printf("replayed %.1f s of %s: %lld control steps; %lld images, %lld frames with tags, %lld poses, %lld rejected; "
              "%lld IMU, %lld pressure\n",
              r.summary["log_time_span_s"].get<double>(), o.bag.c_str(), static_cast<long long>(r.control_steps),
              in["images"].get<long long>(), in["frames_with_tags"].get<long long>(), in["poses"].get<long long>(),
              in["rejected"].get<long long>(), in["imu"].get<long long>(), in["depth"].get<long long>());
  long long skipped = 0;
  for (const auto& [topic, c] : r.summary["topics"].items()) {
    const long long u = c["undecodable"].get<long long>();
    skipped += u;
    if (u > 0)
      std::fprintf(stderr, "netpen replay: warning: %s: %lld message(s) did not decode (last: %s)\n", topic.c_str(), u,
                   c["last_error"].get<std::string>().c_str());
  }
  for (const char* k : {"bad_encoding", "bad_images", "wrong_size", "bad_camera_info", "late"}) {
    if (in[k].get<long long>() > 0)
      std::fprintf(stderr, "netpen replay: warning: %lld image/message(s) counted as %s (last: %s)\n", in[k].get<long long>(), k,
                   in.value("last_problem", std::string()).c_str());
  }
  for (const auto& p : r.summary["problems"]) std::fprintf(stderr, "netpen replay: warning: %s\n", p.get<std::string>().c_str());
  std::printf("outputs: %s/{onboard.csv,estimate.tum,summary.json%s}\n", ro.out_dir.c_str(), o.mcap.enabled ? ",run.mcap" : "");
  if (!r.summary["problems"].empty()) throw CommandError(o.bag + ": problem(s) reading the bag (see above)");
}

}  // namespace

void register_replay(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "replay",
      "Run the onboard stack on a recorded sensor log (`netpen run --record-sensors` writes OUT/sensors/), with no "
      "simulator; or on a ROS 1 / ROS 2 MCAP bag's camera, IMU and pressure topics (--bag). Writes onboard.csv (the "
      "stack's outputs, one row per control step), estimate.tum, summary.json and run.mcap.");
  sub->add_option("LOG", o->log, "sensor log folder")->check(CLI::ExistingDirectory);
  sub->add_option("--bag", o->bag, "a ROS 1 bag or ROS 2 MCAP bag instead of a sensor log (needs --image-topic, a map, "
                                   "and --profile or --scenario)")
      ->check(CLI::ExistingFile)
      ->excludes(sub->get_option("LOG"));
  sub->add_option("--image-topic", o->topics.image, "--bag: the sensor_msgs/Image or CompressedImage topic");
  sub->add_option("--camera-info-topic", o->topics.camera_info,
                  "--bag: the calibration from this sensor_msgs/CameraInfo topic's first usable message");
  sub->add_option("--camera", o->camera, "--bag: the calibration from a file (ROS camera_info or Kalibr YAML)")
      ->check(CLI::ExistingFile)
      ->excludes(sub->get_option("--camera-info-topic"));
  sub->add_option("--imu-topic", o->topics.imu, "--bag: sensor_msgs/Imu topic (in the installation's imu axes)");
  sub->add_option("--pressure-topic", o->topics.pressure, "--bag: sensor_msgs/FluidPressure topic (absolute Pa)");
  sub->add_option("--installation", o->installation, "--bag: installation file instead of the profile's")->check(CLI::ExistingFile);
  sub->add_option("--water-density", o->localizer.pressure.water_density_kg_m3, "--bag: for pressure -> depth (kg/m^3)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--surface-pressure", o->localizer.pressure.surface_pressure_pa, "--bag: pressure at the surface (Pa)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--reorder-window", o->localizer.reorder_window_s,
                  "--bag: seconds each message waits for older-stamped ones (stamp order)")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  sub->add_option("--profile", o->profile, "onboard profile (config/onboard/NAME.yaml or FILE); default: the log's");
  sub->add_option("--scenario", o->scenario,
                  "take the onboard profile a scenario names (with its mission override); default: the log's")
      ->excludes(sub->get_option("--profile"));
  sub->add_option("--controller", o->controller, "controller file; default: the log's, else the profile's");
  sub->add_option("--map", o->map, "tag map (poses.yaml); default: the log's map.yaml");
  sub->add_option("--out", o->out, "output folder (default: LOG/replay)");
  sub->add_flag("--quiet", o->quiet, "no progress bar");
  add_mcap_options(sub, o->mcap);
  sub->callback([o] {
    if (!o->bag.empty()) return replay_bag(*o);
    if (o->log.empty()) throw CommandError("give a sensor log folder (LOG) or --bag BAG", 2);
    const replay::ReplayLog log = replay::read_replay_log(o->log);
    onboard::OnboardProfile profile;
    if (!o->profile.empty()) {
      profile = onboard::load_onboard_profile(o->profile);
    } else if (!o->scenario.empty()) {
      profile = onboard::load_scenario_profile(o->scenario);
    } else if (!log.profile_path.empty()) {
      profile = onboard::load_onboard_profile(log.profile_path.string());
    } else if (!log.scenario_path.empty()) {
      profile = onboard::load_scenario_profile(log.scenario_path);
    } else {
      throw CommandError(o->log + "/replay.yaml names no profile or scenario: give --profile FILE");
    }
    const std::filesystem::path controller =
        !o->controller.empty() ? std::filesystem::path(o->controller) : log.controller_path;
    const std::filesystem::path map_path = o->map.empty() ? log.map_path : std::filesystem::path(o->map);
    const mapping::TagMap map = mapping::load_tag_map(map_path);
    onboard::NavigationStack stack(profile, map, onboard::make_controller(profile, controller));
    replay::ReplayOptions ro;
    ro.out_dir = o->out.empty() ? std::filesystem::path(o->log) / "replay" : std::filesystem::path(o->out);
    ro.show_progress = !o->quiet;
    ro.mcap = o->mcap;
    ro.mcap_scene = {rosbridge::installation_frames(profile.installation), &profile.net, &map, {}};
    const replay::ReplayResult r = replay::run_replay(log, stack, ro);
    std::printf("replayed %.1f s: %lld control steps, FSM %s; localizer %ld/%ld frames\n",
                r.summary["replayed_time_s"].get<double>(), static_cast<long long>(r.control_steps),
                r.summary["fsm_final_state"].get<std::string>().c_str(),
                r.summary["localizer"]["frames_localized"].get<long>(), r.summary["localizer"]["frames"].get<long>());
    std::printf("outputs: %s/{onboard.csv,estimate.tum,summary.json%s}\n", ro.out_dir.c_str(),
                o->mcap.enabled ? ",run.mcap" : "");
  });
}

}  // namespace netpen::app
