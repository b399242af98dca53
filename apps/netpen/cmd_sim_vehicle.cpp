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
};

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

// ---- LEAD: the two outputs that other modules provide -------------------------------------------
// The rendered camera frames as an RTP H.264 stream (module video, video::RtpH264Sender). Until it is
// wired, no hook is returned and nothing is rendered.
simvehicle::SimVehicle::CameraHook make_camera_output(const CameraEndpoint& endpoint, const vision::CameraModel& camera,
                                                      double rate_hz) {
  (void)camera;
  std::fprintf(stderr, "netpen sim-vehicle: camera stream to udp:%s:%d at %.0f Hz: not wired yet (video module)\n",
               endpoint.host.c_str(), endpoint.port, rate_hz);
  return {};
}
// The simulated DVL samples as a Water Linked A50 on TCP (module dvl, dvl::encode(VelocityReport)).
// Until it is wired, no hook is returned.
simvehicle::SimVehicle::DvlHook make_dvl_output(const net::LinkUrl& url, bool dvl_enabled) {
  std::fprintf(stderr, "netpen sim-vehicle: DVL A50 on %s (%s): not wired yet (dvl module)\n", url.text.c_str(),
               dvl_enabled ? "world DVL enabled" : "world DVL disabled");
  return {};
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
  vehicle.set_camera_hook(make_camera_output(camera, vehicle.environment().camera, vehicle.environment().camera_params.rate_hz));
  vehicle.set_dvl_hook(make_dvl_output(dvl_url, scenario.sim.sensors.dvl.enabled));

  const std::filesystem::path out(o.out);
  std::filesystem::create_directories(out);
  std::filesystem::remove(out / "summary.json");
  io::AtomicOutputFile tum(out / "truth.tum");
  io::AtomicOutputFile truth_csv(out / "truth.csv");
  io::AtomicOutputFile events_csv(out / "events.csv");
  const auto put = [](io::AtomicOutputFile& f, const std::string& s) { f.write(s.data(), s.size()); };
  put(tum, "# t x y z qx qy qz qw  (ENU map frame, FLU base_link; netpen truth; t = vehicle boot time)\n");
  put(truth_csv, "t_boot_ns,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,u_m_s,v_m_s,w_m_s,p_rad_s,q_rad_s,r_rad_s,"
                 "pwm1_us,pwm2_us,pwm3_us,pwm4_us,pwm5_us,pwm6_us,mode,armed\n");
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

  const auto write_truth = [&]() {
    const sim::TruthState& t = vehicle.truth();
    std::string line;
    io::append_tum_line(line, to_seconds(t.stamp), t.X_WB());
    put(tum, line);
    const Eigen::Vector3d rpy = rpy_from_rotation(t.q_WB.toRotationMatrix());
    const auto& pwm = vehicle.emulator().motor_pwm_us();
    char row[512];
    std::snprintf(row, sizeof row, "%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.0f,%.0f,%.0f,%.0f,%.0f,%.0f,%s,%d\n",
                  static_cast<long long>(t.stamp), t.p_WB_m.x(), t.p_WB_m.y(), t.p_WB_m.z(), rpy.x(), rpy.y(), rpy.z(),
                  t.v_B_m_s.x(), t.v_B_m_s.y(), t.v_B_m_s.z(), t.w_B_rad_s.x(), t.w_B_rad_s.y(), t.w_B_rad_s.z(), pwm[0],
                  pwm[1], pwm[2], pwm[3], pwm[4], pwm[5], simvehicle::mode_name(vehicle.emulator().mode()).c_str(),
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
      for (const mavlink::Frame& f : vehicle.step()) {
        if (link.send(simvehicle::encode_frame(f).view())) ++frames_sent;
      }
      ++steps;
      ++catch_up;
      for (const simvehicle::EmulatorEvent& e : vehicle.emulator().take_events()) log_event(e.t, e.kind, e.detail);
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
  sub->add_option("--log-hz", o->log_hz, "rows per second in truth.csv and truth.tum (default 50)")
      ->check(kFinite)->check(CLI::Range(1.0, 1000.0));
  sub->callback([o] { run_sim_vehicle(*o); });
}

}  // namespace netpen::app
