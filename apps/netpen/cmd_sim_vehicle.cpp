// netpen sim-vehicle: netpen's plant behind an ArduSub-like MAVLink endpoint, in real time. What a
// developer without a vehicle runs, and what the two-process tests run (docs/sim-vehicle.md).
//   netpen sim-vehicle --scenario NAME|FILE [--seed N] [--mavlink URL] [--out DIR] [--duration S]
//                      [--start-armed BOOL] [--autopilot NAME|FILE] [--camera udp:HOST:PORT]
//                      [--dvl tcpin:ADDR:PORT]
// The plant steps at its own rate (1 kHz) paced to the steady clock; the vehicle's boot time is the
// simulated time since the start. Ctrl-C or SIGTERM ends it cleanly: the outputs are complete.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/atomic_stream.hpp"
#include "netpen/io/tum.hpp"
#include "netpen/mavlink/parser.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/net/link.hpp"
#include "netpen/simvehicle/sim_vehicle.hpp"
#include "netpen/dvl/client.hpp"
#include "netpen/dvl/protocol.hpp"
#include "netpen/video/rtp_sender.hpp"
#include "signals.hpp"

namespace netpen::app {
namespace {

struct SimVehicleOptions {
  std::string scenario;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::string mavlink = "tcpin:127.0.0.1:5760";
  std::string out = "out/sim-vehicle";
  double duration_s = 0.0;
  bool start_armed = false;
  std::string autopilot = "ardusub";
  std::string camera = "udp:127.0.0.1:5600";
  std::string dvl = "tcpin:127.0.0.1:16171";
  double log_hz = 50.0;
  bool no_camera = false;
  bool hold_until_armed = true;
  // Injected faults of the link (world side), [start, start + duration) in simulated seconds.
  std::vector<double> mavlink_silent;  // start, duration: nothing sent, everything received dropped
  std::vector<double> camera_off;      // start, duration: no camera frames sent
};

bool in_window(const std::vector<double>& w, Time t) {
  return w.size() == 2 && to_seconds(t) >= w[0] && to_seconds(t) < w[0] + w[1];
}

struct CameraEndpoint {
  std::string host;
  int port = 0;
};

// "udp:HOST:PORT" (the RTP H.264 destination). Throws CommandError (exit 2) naming what is wrong.
CameraEndpoint parse_camera_endpoint(const std::string& url) {
  const std::string prefix = "udp:";
  const std::size_t colon = url.rfind(':');
  if (url.rfind(prefix, 0) != 0 || colon == std::string::npos || colon < prefix.size()) {
    throw CommandError("--camera " + url + ": expected udp:HOST:PORT", 2);
  }
  CameraEndpoint e;
  e.host = url.substr(prefix.size(), colon - prefix.size());
  try {
    std::size_t used = 0;
    e.port = std::stoi(url.substr(colon + 1), &used);
    if (used != url.size() - colon - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw CommandError("--camera " + url + ": port is not a number", 2);
  }
  if (e.host.empty() || e.port < 1 || e.port > 65535) throw CommandError("--camera " + url + ": expected udp:HOST:PORT with PORT 1..65535", 2);
  return e;
}

// ---- the two outputs the video and dvl modules provide ---------------------------------------------
// What the outputs did, for summary.json.
struct OutputCounters {
  std::uint64_t camera_sent = 0, camera_failed = 0, camera_suppressed = 0;
  std::uint64_t mavlink_suppressed_out = 0, mavlink_dropped_in_bytes = 0;
  std::uint64_t dvl_sent = 0, dvl_not_connected = 0;
  std::string camera_pipeline;
};

// The rendered camera frames as BlueOS streams them: RTP H.264 over UDP (video::RtpH264Sender). A
// frame is queued at capture and sent once the world's camera latency (`latency_s`: capture to readout
// at the host) has passed on the vehicle's clock (flush()), so what the onboard side sees is that
// latency plus the encoder's, the network's and its decoder's.
class CameraOutput {
 public:
  CameraOutput(const CameraEndpoint& endpoint, const vision::CameraModel& camera, double rate_hz, Time latency,
               std::shared_ptr<OutputCounters> counters, std::vector<double> off_window)
      : latency_(latency), counters_(std::move(counters)), off_window_(std::move(off_window)) {
    video::RtpSenderOptions o;
    o.host = endpoint.host;
    o.port = endpoint.port;
    o.width = camera.width_px();
    o.height = camera.height_px();
    o.fps = rate_hz;
    o.key_int = std::max(1, static_cast<int>(std::lround(rate_hz)));
    try {
      sender_ = std::make_unique<video::RtpH264Sender>(o);
    } catch (const std::exception& e) {
      throw CommandError(std::string("--camera: ") + e.what(), 2);
    }
    counters_->camera_pipeline = sender_->pipeline();
  }
  void capture(const ImageU8& image, Time capture) {
    if (in_window(off_window_, capture)) {
      ++counters_->camera_suppressed;
      return;
    }
    if (queue_.size() >= 16) queue_.pop_front();  // bounded: a stalled flush cannot grow it
    queue_.emplace_back(capture + latency_, image);
  }
  // Sends every queued frame whose readout time has come.
  void flush(Time now) {
    while (!queue_.empty() && queue_.front().first <= now) {
      if (sender_->send(queue_.front().second)) {
        ++counters_->camera_sent;
      } else {
        ++counters_->camera_failed;
      }
      queue_.pop_front();
    }
  }

 private:
  Time latency_;
  std::shared_ptr<OutputCounters> counters_;
  std::vector<double> off_window_;
  std::unique_ptr<video::RtpH264Sender> sender_;
  std::deque<std::pair<Time, ImageU8>> queue_;
};

// The simulated DVL samples as a Water Linked A50 on TCP (dvl::ReportServer, dvl::encode): a velocity
// report per sample, in the DVL frame, with the A50's fields (transducers, covariance, the time of
// validity as the vehicle's boot time in µs: the simulated unit has no Unix clock).
simvehicle::SimVehicle::DvlHook make_dvl_output(const net::LinkUrl& url, bool dvl_enabled,
                                                std::shared_ptr<OutputCounters> counters) {
  std::shared_ptr<dvl::ReportServer> server;
  try {
    server = std::make_shared<dvl::ReportServer>(url.text);
  } catch (const std::exception& e) {
    throw CommandError(std::string("--dvl: ") + e.what(), 2);
  }
  if (!dvl_enabled) std::fprintf(stderr, "netpen sim-vehicle: the world's DVL is disabled: %s serves no reports\n", url.text.c_str());
  auto last = std::make_shared<Time>(-1);
  return [server, counters, last](const DvlSample& sample, Time stamp) {
    server->poll(0);  // accept a client, read its commands
    while (server->next_command()) {
    }
    dvl::VelocityReport r;
    r.time_ms = *last >= 0 ? to_seconds(stamp - *last) * 1e3 : 0.0;
    *last = stamp;
    r.v_D_m_s = sample.velocity_m_s;
    r.velocity_valid = sample.valid;
    r.fom = sample.valid ? 0.002 : 2.6;
    r.covariance = Eigen::Matrix3d::Identity() * (r.fom * r.fom);
    r.altitude_m = sample.valid ? 0.5 : -1.0;
    r.time_of_validity_us = stamp / 1000;
    r.time_of_transmission_us = stamp / 1000;
    for (int i = 0; i < 4; ++i) {
      r.transducers[static_cast<std::size_t>(i)].id = i;
      r.transducers[static_cast<std::size_t>(i)].beam_valid = sample.valid;
      r.transducers[static_cast<std::size_t>(i)].distance_m = sample.valid ? 0.55 : -1.0;
    }
    if (server->send_line(dvl::encode(r))) {
      ++counters->dvl_sent;
    } else {
      ++counters->dvl_not_connected;
    }
  };
}
// --------------------------------------------------------------------------------------------------

std::string csv_text(std::string s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// The link's state for events.csv: connections and rejected frames (good frames are not events).
std::string link_counters(const net::LinkStats& l, const mavlink::ParserStats& p) {
  return "connects " + std::to_string(l.connects) + ", disconnects " + std::to_string(l.disconnects) +
         ", socket_errors " + std::to_string(l.socket_errors) + ", rejected frames " + std::to_string(p.rejected()) +
         " (bad_crc " + std::to_string(p.bad_crc) + ", unknown_msgid " + std::to_string(p.unknown_msgid) +
         ", bad_length " + std::to_string(p.bad_length) + ", bad_incompat_flags " + std::to_string(p.bad_incompat_flags) +
         ", signed_unsupported " + std::to_string(p.signed_unsupported) + ")";
}

void run_sim_vehicle(const SimVehicleOptions& o) {
  mission::Scenario scenario = mission::load_scenario(o.scenario);
  const std::uint64_t seed = o.seed_given ? o.seed : scenario.seed;
  simvehicle::ArduSubParams autopilot = simvehicle::load_ardusub_params(o.autopilot);
  net::LinkUrl mav_url, dvl_url;
  try {
    mav_url = net::parse_link_url(o.mavlink);
    dvl_url = net::parse_link_url(o.dvl);
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what(), 2);
  }
  const CameraEndpoint camera = parse_camera_endpoint(o.camera);

  simvehicle::SimVehicle vehicle(scenario, seed, autopilot);
  vehicle.set_hold_until_armed(o.hold_until_armed);
  auto outputs = std::make_shared<OutputCounters>();
  std::unique_ptr<CameraOutput> camera_out;
  if (!o.no_camera) {
    camera_out = std::make_unique<CameraOutput>(camera, vehicle.environment().camera,
                                                vehicle.environment().camera_params.rate_hz,
                                                from_seconds(vehicle.environment().camera_params.latency_s), outputs,
                                                o.camera_off);
    vehicle.set_camera_hook([c = camera_out.get()](const ImageU8& image, Time capture) { c->capture(image, capture); });
  }
  vehicle.set_dvl_hook(make_dvl_output(dvl_url, scenario.sim.sensors.dvl.enabled, outputs));

  const std::filesystem::path out(o.out);
  std::filesystem::create_directories(out);
  std::filesystem::remove(out / "summary.json");
  io::AtomicOutputFile tum(out / "truth.tum");
  io::AtomicOutputFile truth_csv(out / "truth.csv");
  io::AtomicOutputFile events_csv(out / "events.csv");
  const auto put = [](io::AtomicOutputFile& f, const std::string& s) { f.write(s.data(), s.size()); };
  put(tum, "# t x y z qx qy qz qw  (ENU map frame, FLU base_link; netpen truth; t = vehicle boot time)\n");
  put(truth_csv, "t_ns,t_boot_ns,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,u_m_s,v_m_s,w_m_s,p_rad_s,q_rad_s,r_rad_s,"
                 "pwm1_us,pwm2_us,pwm3_us,pwm4_us,pwm5_us,pwm6_us,custom_mode,armed\n");
  put(events_csv, "t_boot_s,kind,detail\n");
  const auto log_event = [&](Time t, const std::string& kind, const std::string& detail) {
    char ts[32];
    std::snprintf(ts, sizeof ts, "%.3f", to_seconds(t));
    put(events_csv, std::string(ts) + "," + kind + "," + csv_text(detail) + "\n");
  };

  net::Link link(mav_url, 1000);
  log_event(0, "link", "MAVLink endpoint " + mav_url.text + (link.last_error().empty() ? "" : ": " + link.last_error()));
  if (o.start_armed) {
    vehicle.step();  // one step so the IMU has a sample (the arming check)
    vehicle.emulator().arm(vehicle.boot_time(), "--start-armed");
  }

  const auto* stop = install_interrupt_handler();
  using Clock = std::chrono::steady_clock;
  const double dt_s = vehicle.plant_dt_s();
  const Time log_period = period_from_hz(o.log_hz);
  const Time end_time = o.duration_s > 0 ? from_seconds(o.duration_s) : std::numeric_limits<Time>::max();
  const bool tty = isatty(STDERR_FILENO) != 0;
  std::vector<std::uint8_t> buffer(65536);
  std::uint64_t steps = 0, overruns = 0, late_resyncs = 0, frames_sent = 0;
  double worst_lag_s = 0.0;
  Time next_log = 0;
  std::string last_counters;
  const Time sim_start = vehicle.boot_time();
  Clock::time_point start = Clock::now();
  Clock::time_point last_status = start;
  const Clock::time_point wall_start = start;
  bool fault_silent = false, fault_camera_off = false;

  const auto write_truth = [&]() {
    const sim::TruthState& t = vehicle.truth();
    std::string line;
    io::append_tum_line(line, to_seconds(t.stamp), t.X_WB());
    put(tum, line);
    const Eigen::Vector3d rpy = rpy_from_rotation(t.q_WB.toRotationMatrix());
    const auto& pwm = vehicle.emulator().motor_pwm_us();
    const long long t_ns =
        static_cast<long long>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - wall_start).count());
    char row[512];
    std::snprintf(row, sizeof row, "%lld,%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.0f,%.0f,%.0f,%.0f,%.0f,%.0f,%u,%d\n",
                  t_ns, static_cast<long long>(t.stamp), t.p_WB_m.x(), t.p_WB_m.y(), t.p_WB_m.z(), rpy.x(), rpy.y(), rpy.z(),
                  t.v_B_m_s.x(), t.v_B_m_s.y(), t.v_B_m_s.z(), t.w_B_rad_s.x(), t.w_B_rad_s.y(), t.w_B_rad_s.z(), pwm[0],
                  pwm[1], pwm[2], pwm[3], pwm[4], pwm[5], static_cast<unsigned>(vehicle.emulator().mode()),
                  vehicle.emulator().armed() ? 1 : 0);
    put(truth_csv, row);
  };

  while (!stop->load() && vehicle.boot_time() - sim_start < end_time) {
    // Wait for input until the next step is due (the poll is the sleep), then read what is there.
    // poll() waits in whole ms, so the rest of the wait (under 1 ms) is a sleep to the due time.
    const Clock::time_point due =
        start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(static_cast<double>(steps + 1) * dt_s));
    const double wait_s = std::chrono::duration<double>(due - Clock::now()).count();
    const int wait_ms = wait_s > 0 ? static_cast<int>(wait_s * 1000.0) : 0;
    for (int reads = 0; reads < 16; ++reads) {
      const std::size_t n = link.receive(buffer, reads == 0 ? wait_ms : 0);
      if (n == 0) break;
      if (in_window(o.mavlink_silent, vehicle.boot_time())) {
        outputs->mavlink_dropped_in_bytes += n;
        continue;
      }
      vehicle.receive(std::span<const std::uint8_t>(buffer.data(), n));
    }
    if (Clock::now() < due) std::this_thread::sleep_until(due);
    if (mav_url.kind == net::LinkKind::kTcpClient && !link.can_send() && steps % 1000 == 0) link.reconnect(0);
    // Run every step that is due by now (a few at most; far behind, start again from now).
    const double elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
    int catch_up = 0;
    while (static_cast<double>(steps + 1) * dt_s <= elapsed_s && catch_up < 50 && !stop->load()) {
      const double lag_s = elapsed_s - static_cast<double>(steps + 1) * dt_s;
      worst_lag_s = std::max(worst_lag_s, lag_s);
      if (lag_s > dt_s) ++overruns;
      const bool silent = in_window(o.mavlink_silent, vehicle.boot_time());
      const std::vector<mavlink::Frame> frames = vehicle.step();
      if (camera_out) camera_out->flush(vehicle.boot_time());
      for (const mavlink::Frame& f : frames) {
        if (silent) {
          ++outputs->mavlink_suppressed_out;
        } else if (link.send(simvehicle::encode_frame(f).view())) {
          ++frames_sent;
        }
      }
      ++steps;
      ++catch_up;
      for (const simvehicle::EmulatorEvent& e : vehicle.emulator().take_events()) log_event(e.t, e.kind, e.detail);
      const bool camera_off_now = in_window(o.camera_off, vehicle.boot_time());
      if (silent != fault_silent) {
        log_event(vehicle.boot_time(), "fault", silent ? "MAVLink silent (injected): nothing sent, nothing read" : "MAVLink silence ends");
        fault_silent = silent;
      }
      if (camera_off_now != fault_camera_off) {
        log_event(vehicle.boot_time(), "fault", camera_off_now ? "camera stream off (injected)" : "camera stream back");
        fault_camera_off = camera_off_now;
      }
      if (vehicle.boot_time() >= next_log) {
        write_truth();
        next_log += log_period;
      }
      if (vehicle.boot_time() - sim_start >= end_time) break;
    }
    if (catch_up == 50) {  // more than 50 ms behind: the schedule restarts from now (counted)
      ++late_resyncs;
      start = Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(static_cast<double>(steps) * dt_s));
    }
    const std::string counters = link_counters(link.stats(), vehicle.parser_stats());
    if (counters != last_counters) {
      log_event(vehicle.boot_time(), "link", counters);
      last_counters = counters;
    }
    if (tty && Clock::now() - last_status > std::chrono::milliseconds(500)) {
      last_status = Clock::now();
      const double wall = std::chrono::duration<double>(last_status - wall_start).count();
      const sim::TruthState& t = vehicle.truth();
      std::fprintf(stderr, "\r\033[Kt %7.1f s  %-9s %-8s depth %5.2f m  rtf %4.2f  link %s  frames in %llu out %llu",
                   to_seconds(t.stamp), simvehicle::mode_name(vehicle.emulator().mode()).c_str(),
                   vehicle.emulator().armed() ? "ARMED" : "disarmed", t.p_WB_m.z(),
                   wall > 0 ? to_seconds(t.stamp - sim_start) / wall : 0.0, link.can_send() ? "up" : "down",
                   static_cast<unsigned long long>(vehicle.emulator().counters().frames_in),
                   static_cast<unsigned long long>(frames_sent));
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const double sim_s = to_seconds(vehicle.boot_time() - sim_start);
  write_truth();
  log_event(vehicle.boot_time(), stop->load() ? "stop" : "end", stop->load() ? "interrupted (signal)" : "duration reached");
  tum.commit();
  truth_csv.commit();
  events_csv.commit();

  const simvehicle::EmulatorCounters& c = vehicle.emulator().counters();
  const mavlink::ParserStats& p = vehicle.parser_stats();
  const net::LinkStats& l = link.stats();
  nlohmann::ordered_json j;
  j["scenario"] = scenario.name;
  j["seed"] = seed;
  j["autopilot_file"] = autopilot.path.string();
  j["mavlink"] = mav_url.text;
  j["interrupted"] = stop->load();
  j["sim_time_s"] = sim_s;
  j["final"] = {{"armed", vehicle.emulator().armed()}, {"mode", simvehicle::mode_name(vehicle.emulator().mode())},
                {"p_WB_m", {vehicle.truth().p_WB_m.x(), vehicle.truth().p_WB_m.y(), vehicle.truth().p_WB_m.z()}}};
  j["emulator"] = {{"frames_in", c.frames_in}, {"frames_out", c.frames_out}, {"gcs_heartbeats", c.gcs_heartbeats},
                   {"manual_control", c.manual_control}, {"manual_control_ignored", c.manual_control_ignored},
                   {"rc_override", c.rc_override}, {"rc_override_ignored", c.rc_override_ignored},
                   {"commands", c.commands}, {"commands_unsupported", c.commands_unsupported},
                   {"timesync_answered", c.timesync_answered}, {"not_for_us", c.not_for_us}};
  j["parser"] = {{"bytes", p.bytes}, {"frames", p.frames}, {"bad_crc", p.bad_crc}, {"unknown_msgid", p.unknown_msgid},
                 {"bad_length", p.bad_length}, {"bad_incompat_flags", p.bad_incompat_flags},
                 {"signed_unsupported", p.signed_unsupported}, {"truncated", p.truncated},
                 {"skipped_bytes", p.skipped_bytes}};
  j["link"] = {{"bytes_received", l.bytes_received}, {"bytes_sent", l.bytes_sent}, {"frames_sent", frames_sent},
               {"send_dropped", l.send_dropped}, {"connects", l.connects}, {"disconnects", l.disconnects},
               {"socket_errors", l.socket_errors}};
  j["sensors"] = {{"camera_frames", vehicle.camera_frames()}, {"dvl_samples", vehicle.dvl_samples()}};
  j["outputs"] = {{"camera_frames_sent", outputs->camera_sent}, {"camera_send_failures", outputs->camera_failed},
                  {"camera_pipeline", outputs->camera_pipeline}, {"camera_frames_suppressed", outputs->camera_suppressed},
                  {"mavlink_frames_suppressed", outputs->mavlink_suppressed_out},
                  {"mavlink_bytes_dropped", outputs->mavlink_dropped_in_bytes}, {"dvl_reports_sent", outputs->dvl_sent},
                  {"dvl_reports_without_client", outputs->dvl_not_connected}};
  // CLOCK_MONOTONIC at this run's time zero (truth.csv's t_ns): `netpen score-flight` joins the truth
  // with an onboard log through it. The vehicle's boot time (t_boot_ns) is the simulated time.
  j["clock"] = {{"monotonic_at_zero_ns", static_cast<std::int64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                             wall_start.time_since_epoch()).count())}};
  j["timing"] = {{"plant_steps", steps}, {"wall_time_s", wall_s}, {"realtime_factor", wall_s > 0 ? sim_s / wall_s : 0.0},
                 {"overruns", overruns}, {"resyncs", late_resyncs}, {"worst_lag_s", worst_lag_s}};
  io::write_file_atomic(out / "summary.json", j.dump(2) + "\n");
  std::printf("sim-vehicle: %.1f s simulated in %.1f s (real-time factor %.3f, %llu overruns); %s, %s; outputs: %s/{summary.json,truth.tum,truth.csv,events.csv}\n",
              sim_s, wall_s, wall_s > 0 ? sim_s / wall_s : 0.0, static_cast<unsigned long long>(overruns),
              simvehicle::mode_name(vehicle.emulator().mode()).c_str(), vehicle.emulator().armed() ? "armed" : "disarmed",
              out.string().c_str());
  if (stop->load()) throw CommandError("interrupted", 130);
}

}  // namespace

void register_sim_vehicle(CLI::App& app) {
  auto o = std::make_shared<SimVehicleOptions>();
  CLI::App* sub = app.add_subcommand(
      "sim-vehicle",
      "netpen's simulated BlueROV2 behind an ArduSub-like MAVLink endpoint, in real time: heartbeat, arming, modes, "
      "MANUAL_CONTROL / RC override through ArduSub's vectored mixer, failsafes, telemetry (docs/sim-vehicle.md).");
  sub->add_option("--scenario", o->scenario, "scenario name (config/scenarios/) or file: its world is simulated")->required();
  sub->add_option("--seed", o->seed, "seed of the simulated world (default: the scenario's)")
      ->each([o](const std::string&) { o->seed_given = true; });
  sub->add_option("--mavlink", o->mavlink, "MAVLink endpoint (default tcpin:127.0.0.1:5760, as ArduSub SITL)");
  sub->add_option("--out", o->out, "output folder: summary.json, truth.tum, truth.csv, events.csv (default out/sim-vehicle)");
  sub->add_option("--duration", o->duration_s, "seconds of simulated time, then stop (default 0: until Ctrl-C)")
      ->check(kFinite)->check(CLI::Range(0.0, 1e7));
  sub->add_option("--start-armed", o->start_armed, "arm at start, with the arming checks (default false)");
  sub->add_option("--autopilot", o->autopilot, "firmware parameters: name under config/worlds/autopilots/ or file (default ardusub)");
  sub->add_option("--camera", o->camera, "RTP H.264 destination of the rendered camera (default udp:127.0.0.1:5600)");
  sub->add_option("--dvl", o->dvl, "simulated Water Linked A50 endpoint (default tcpin:127.0.0.1:16171)");
  sub->add_flag("--no-camera", o->no_camera, "render and stream no camera frames");
  sub->add_option("--hold-until-armed", o->hold_until_armed,
                  "hold the vehicle at its start pose until it is first armed, as a crew does at launch (default true; "
                  "the plant has no free surface, so a buoyant vehicle left alone rises out of the water)");
  sub->add_option("--fault-mavlink-silent", o->mavlink_silent,
                  "START DURATION (simulated s): the vehicle's link goes silent both ways (heartbeat loss)")
      ->expected(2)->check(kFinite)->check(CLI::NonNegativeNumber);
  sub->add_option("--fault-camera-off", o->camera_off, "START DURATION (simulated s): no camera frames are streamed")
      ->expected(2)->check(kFinite)->check(CLI::NonNegativeNumber);
  sub->add_option("--log-hz", o->log_hz, "rows per second in truth.csv and truth.tum (default 50)")
      ->check(kFinite)->check(CLI::Range(1.0, 1000.0));
  sub->callback([o] { run_sim_vehicle(*o); });
}

}  // namespace netpen::app
