// netpen vehicle: the onboard stack on a live ArduSub vehicle (issue 17). The I/O loop around
// vehicle::VehicleRuntime (src/netpen/vehicle/vehicle_runtime.hpp), on a steady clock: MAVLink over
// net::Link + mavlink::Parser with bounded polls, the camera and the DVL through open_camera /
// open_dvl, the runtime's frames sent as they come. Writes OUT/onboard.csv, estimate.tum, events.csv
// and summary.json (docs/vehicle.md). Ctrl-C: neutral sticks, a disarm if netpen armed, exit 130.
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "commands.hpp"
#include "ros2_options.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/config_paths.hpp"
#include "netpen/io/tum.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/mavlink/parser.hpp"
#include "netpen/net/link.hpp"
#include "netpen/onboard/profile.hpp"
#include "netpen/onboard/scenario_profile.hpp"
#include "netpen/onboard/step_log.hpp"
#include "netpen/vehicle/vehicle_runtime.hpp"
#include "netpen/video/camera_source.hpp"
#include "netpen/dvl/client.hpp"
#include "netpen/dvl/protocol.hpp"
#include "signals.hpp"

namespace netpen::app {

namespace {

// Polls one source: returns what arrived (at most one read), stamped on the runtime's clock.
using FramePoller = std::function<std::optional<ImageFrame>(int timeout_ms)>;
using DvlPoller = std::function<std::vector<DvlSample>(int timeout_ms)>;

// ---- the camera and the DVL: completed when the video and dvl modules are merged ---------------
// open_camera: video::CameraSource on URL (udp:5600, rtsp://..., v4l2:/dev/video0, file:PATH). Each
// frame's capture stamp is arrival - camera_latency_s (the stream's own time stamps are not on this
// clock, docs/video.md), its delivery stamp the arrival. `source` is kept for the summary's counters.
FramePoller open_camera(const std::string& url, const vehicle::LinkConfig& config, std::function<Time()> clock,
                        std::shared_ptr<video::CameraSource>* source) {
  video::CameraUrl parsed;
  try {
    parsed = video::parse_camera_url(url);
  } catch (const std::invalid_argument& e) {
    throw CommandError(std::string("--camera: ") + e.what(), 2);
  }
  try {
    *source = std::make_shared<video::CameraSource>(parsed, video::CameraSourceOptions{}, std::move(clock));
  } catch (const std::exception& e) {
    throw CommandError(std::string("--camera: ") + e.what(), 2);
  }
  const Time latency = from_seconds(config.camera_latency_s);
  return [src = *source, latency](int timeout_ms) -> std::optional<ImageFrame> {
    std::optional<video::CapturedFrame> f = src->read(timeout_ms);
    if (!f) return std::nullopt;
    ImageFrame out;
    out.capture_stamp = f->arrival_stamp - latency;
    out.delivery_stamp = f->arrival_stamp;
    out.image = std::move(f->image);
    return out;
  };
}
// open_dvl: dvl::DvlClient on URL (tcp:HOST:16171). Each velocity report becomes a DvlSample stamped
// at arrival minus the DVL's own delay (time_of_transmission - time_of_validity, dvl::validity_stamp).
DvlPoller open_dvl(const std::string& url, std::function<Time()> clock, std::shared_ptr<dvl::DvlClient>* client) {
  try {
    *client = std::make_shared<dvl::DvlClient>(url, dvl::DvlClient::Options{}, clock);
  } catch (const std::exception& e) {
    throw CommandError(std::string("--dvl: ") + e.what(), 2);
  }
  return [c = *client, clock](int timeout_ms) {
    std::vector<DvlSample> out;
    for (const dvl::Report& r : c->poll(timeout_ms)) {
      if (const auto* v = std::get_if<dvl::VelocityReport>(&r)) {
        out.push_back(dvl::to_dvl_sample(*v, dvl::validity_stamp(*v, clock())));
      }
    }
    return out;
  };
}
// ------------------------------------------------------------------------------------------------

}  // namespace

void register_vehicle(CLI::App& app) {
  struct Opts {
    std::string profile, scenario, map, link, mavlink, camera, dvl, out = "out/vehicle";
    bool arm = false, dry_run = false;
    double duration_s = 0.0;
    Ros2Cli ros2;
    std::vector<int> failed_thrusters;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "vehicle",
      "Fly the onboard stack on a live ArduSub vehicle: MAVLink (MANUAL_CONTROL or RC override), the camera and "
      "the DVL. Never arms unless --arm. Try --dry-run first.");
  auto* prof = sub->add_option("--profile", o->profile, "onboard profile (config/onboard/NAME.yaml or a path)");
  sub->add_option("--scenario", o->scenario, "take the onboard profile (and mission) a scenario names")->excludes(prof);
  sub->add_option("--map", o->map, "tag map (poses.yaml); default: the profile's map")->check(CLI::ExistingFile);
  sub->add_option("--link", o->link, "vehicle link file; default: the profile's vehicle_link")->check(CLI::ExistingFile);
  sub->add_option("--mavlink", o->mavlink, "MAVLink endpoint: udpin:0.0.0.0:14550, udpout:HOST:PORT, tcp:HOST:PORT")
      ->required();
  sub->add_option("--camera", o->camera, "camera URL: udp:5600, rtsp://HOST:PORT/PATH, v4l2:/dev/video0, file:PATH");
  sub->add_option("--dvl", o->dvl, "Water Linked DVL: tcp:HOST:16171");
  sub->add_flag("--arm", o->arm, "arm the vehicle after setting MANUAL (never otherwise)");
  sub->add_flag("--dry-run", o->dry_run, "compute commands but send only heartbeats, TIMESYNC and stream requests");
  sub->add_option("--out", o->out, "output folder (default out/vehicle)");
  sub->add_option("--duration", o->duration_s, "stop after this many seconds (0: until the mission ends or Ctrl-C)")
      ->check(kFinite)
      ->check(CLI::Range(0.0, 1e6));
  add_ros2_options(sub, o->ros2, /*paced=*/false);
  sub->add_option("--thruster-failed", o->failed_thrusters,
                  "thruster N (1..6, M1..M6) is out of service: the allocator works without it (repeatable). The "
                  "BlueROV2 Basic ESCs send no telemetry, so the stack cannot find a dead thruster by itself")
      ->check(CLI::Range(1, 6))
      ->allow_extra_args(false);
  sub->callback([o] {
    if (o->profile.empty() && o->scenario.empty()) throw CommandError("give --profile FILE or --scenario NAME", 2);
    const onboard::OnboardProfile profile = o->profile.empty() ? onboard::load_scenario_profile(io::resolve_config(o->scenario, "scenarios"))
                                                               : onboard::load_onboard_profile(o->profile);
    std::filesystem::path link_path = o->link;
    if (link_path.empty()) {
      if (!profile.vehicle_link_path) throw CommandError(profile.path.string() + ": no vehicle_link: give --link FILE", 2);
      link_path = *profile.vehicle_link_path;
    }
    const vehicle::LinkConfig config = vehicle::load_link_config(link_path);
    std::filesystem::path map_path = o->map;
    if (map_path.empty()) {
      if (!profile.map_path) throw CommandError(profile.path.string() + ": no map: give --map FILE", 2);
      map_path = *profile.map_path;
    }
    const mapping::TagMap map = mapping::load_tag_map(map_path);
    onboard::NavigationStack stack(profile, map, onboard::make_controller(profile));
    for (const int n : o->failed_thrusters) {
      try {
        stack.navigator().mark_thruster_failed(n - 1, 0, "declared by the operator");
      } catch (const std::invalid_argument& e) {
        throw CommandError(std::string("--thruster-failed: ") + e.what(), 2);
      }
      std::fprintf(stderr, "thruster M%d out of service: allocating without it\n", n);
    }
    vehicle::RuntimeOptions ro;
    ro.arm = o->arm;
    ro.dry_run = o->dry_run;
    ro.confirm_heartbeats = true;
    vehicle::VehicleRuntime runtime(config, stack, ro);
    // --ros2 (docs/dds.md): the stack's outputs and the camera images over DDS, stamped on this clock.
    std::optional<rosbridge::DdsRunLog> ros2;
    if (o->ros2.enabled) {
      const rosbridge::Ros2Options r = resolve_ros2(o->ros2);
      ros2.emplace(r, rosbridge::McapScene{rosbridge::installation_frames(profile.installation), &profile.net, &map,
                                           profile.cameras});
      ros2->log().write_static(0);
      std::printf("ros2: publishing on DDS domain %u (%s)\n", r.participant.domain_id,
                  r.participant.config.empty() ? "CYCLONEDDS_URI" : r.participant.config.c_str());
    }

    net::LinkUrl url;
    try {
      url = net::parse_link_url(o->mavlink);
    } catch (const std::invalid_argument& e) {
      throw CommandError(e.what(), 2);
    }
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    const auto now_ns = [start] { return static_cast<Time>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count()); };
    FramePoller camera;
    DvlPoller dvl;
    std::shared_ptr<video::CameraSource> camera_source;
    if (!o->camera.empty()) camera = open_camera(o->camera, config, now_ns, &camera_source);
    std::shared_ptr<dvl::DvlClient> dvl_client;
    if (!o->dvl.empty()) dvl = open_dvl(o->dvl, now_ns, &dvl_client);
    net::Link link(url, 2000);
    if (!link.last_error().empty()) std::fprintf(stderr, "netpen: %s\n", link.last_error().c_str());
    const auto* stop = install_interrupt_handler();
    mavlink::Parser parser;
    std::vector<std::uint8_t> buffer(65536);
    std::string onboard_csv = onboard::control_step_csv_header();
    std::string tum;
    const auto send_all = [&](const std::vector<mavlink::Frame>& frames, Time t) {
      for (const mavlink::Frame& f : frames) {
        const bool ok = link.send(vehicle::to_wire(f).view());
        if (f.msgid == mavlink::Heartbeat::kId) runtime.on_heartbeat_sent(t, ok);
      }
    };
    bool interrupted = false;
    while (true) {
      if (stop->load()) {
        interrupted = true;
        break;
      }
      const Time t = now_ns();
      if (o->duration_s > 0 && t >= from_seconds(o->duration_s)) break;
      if (runtime.phase() == vehicle::RuntimePhase::kFinished && runtime.commands().idle()) break;
      if (url.kind == net::LinkKind::kTcpClient && !link.can_send()) link.reconnect(200);
      const std::size_t n = link.receive(buffer, 5);
      parser.push(std::span<const std::uint8_t>(buffer.data(), n), [&](const mavlink::Frame& f) { runtime.on_mavlink(f, now_ns()); });
      if (camera) {
        if (const auto frame = camera(0)) {
          runtime.on_image(*frame);
          if (ros2) ros2->log().write_image(*frame);
        }
      }
      if (dvl) {
        for (const DvlSample& s : dvl(0)) runtime.on_dvl(s);
      }
      const Time tick_t = now_ns();
      send_all(runtime.tick(tick_t), tick_t);
      if (const onboard::ControlStep* step = runtime.step()) {
        onboard::append_control_step_csv(onboard_csv, *step);
        if (step->nav.valid) io::append_tum_line(tum, to_seconds(step->stamp), make_pose(step->nav.q_WB, step->nav.p_WB_m));
        if (ros2) {
          ros2->log().write_clock(step->stamp);
          ros2->log().write_step(*step, stack);
        }
      }
      if (runtime.phase() == vehicle::RuntimePhase::kFailed && runtime.commands().idle()) break;
    }
    const Time t_end = now_ns();
    send_all(runtime.shutdown(t_end), t_end);
    for (int k = 0; k < 5; ++k) link.receive(buffer, 1);  // flush TCP output
    if (ros2) ros2->finish();
    nlohmann::json summary = runtime.summary();
    summary["interrupted"] = interrupted;
    summary["duration_s"] = to_seconds(t_end);
    summary["mavlink_url"] = o->mavlink;
    summary["parser"] = mavlink::to_string(parser.stats());
    const net::LinkStats& ls = link.stats();
    summary["net"] = {{"bytes_received", ls.bytes_received}, {"bytes_sent", ls.bytes_sent}, {"send_dropped", ls.send_dropped},
                      {"connects", ls.connects}, {"disconnects", ls.disconnects}, {"socket_errors", ls.socket_errors},
                      {"last_error", link.last_error()}};
    if (dvl_client) {
      const dvl::ParserStats& ps = dvl_client->parser_stats();
      summary["dvl"] = {{"url", o->dvl},
                        {"connected", dvl_client->connected()},
                        {"connects", dvl_client->stats().connects},
                        {"disconnects", dvl_client->stats().disconnects},
                        {"reconnect_attempts", dvl_client->stats().reconnect_attempts},
                        {"velocity_reports", ps.velocity},
                        {"lines_rejected", ps.rejected()}};
    }
    if (camera_source) {
      const video::CameraStats cs = camera_source->stats();
      summary["camera"] = {{"url", o->camera},
                           {"frames", cs.frames},
                           {"dropped_overwritten", cs.dropped_overwritten},
                           {"empty_reads", cs.empty_reads},
                           {"reopens", cs.reopens},
                           {"failures", cs.failures},
                           {"ended", camera_source->ended()},
                           {"last_error", camera_source->last_error()}};
    }
    // CLOCK_MONOTONIC at this run's time zero: `netpen score-flight` joins this log with a simulated
    // vehicle's truth through it (evaluation only; the runtime's own offset estimate is runtime.clock()).
    summary["clock"]["monotonic_at_zero_ns"] = static_cast<std::int64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count());
    onboard::add_stack_counters(stack, summary);
    const std::filesystem::path out(o->out);
    std::filesystem::create_directories(out);
    io::write_file_atomic(out / "onboard.csv", onboard_csv);
    io::write_file_atomic(out / "estimate.tum", "# t x y z qx qy qz qw  (ENU map frame, FLU base_link; netpen EKF estimate)\n" + tum);
    io::write_file_atomic(out / "events.csv", runtime.events().csv());
    io::write_file_atomic(out / "summary.json", summary.dump(2) + "\n");
    std::printf("vehicle: %s, failsafe %s, %llu MANUAL_CONTROL, %llu RC override, clock offset %lld ns +- %lld ns; %s\n",
                vehicle::to_string(runtime.phase()), vehicle::to_string(runtime.failsafe_state()),
                static_cast<unsigned long long>(runtime.counters().manual_control_sent),
                static_cast<unsigned long long>(runtime.counters().rc_override_sent),
                static_cast<long long>(runtime.clock().offset_ns()), static_cast<long long>(runtime.clock().uncertainty_ns()),
                out.string().c_str());
    if (interrupted) throw CommandError("interrupted", 130);
    if (runtime.phase() == vehicle::RuntimePhase::kFailed) throw CommandError("vehicle: startup failed (see events.csv)", 1);
  });
}

}  // namespace netpen::app
