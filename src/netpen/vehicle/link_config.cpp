#include "netpen/vehicle/link_config.hpp"

#include "netpen/io/yaml_node.hpp"

namespace netpen::vehicle {

FirmwareBelief FirmwareBelief::ardusub_vectored() {
  FirmwareBelief f;
  //            yaw  thr  fwd  lat  dir coupling
  f.motors[0] = {1, 0, -1, 1, 1, -1};
  f.motors[1] = {-1, 0, -1, -1, 1, -1};
  f.motors[2] = {-1, 0, 1, 1, 1, 1};
  f.motors[3] = {1, 0, 1, -1, 1, 1};
  f.motors[4] = {0, -1, 0, 0, 1, 0};
  f.motors[5] = {0, -1, 0, 0, 1, 0};
  return f;
}

const char* to_string(ControlMode mode) { return mode == ControlMode::kWrench ? "wrench" : "rc_override"; }

namespace {

FirmwareBelief parse_firmware(const io::YamlNode& n) {
  FirmwareBelief f;
  const io::YamlNode motors = n.at("motors");
  if (!motors.is_sequence() || motors.size() != kThrusterCount) {
    motors.fail("expected a list of 6 motors (M1..M6, ArduSub's order)");
  }
  for (std::size_t i = 0; i < kThrusterCount; ++i) {
    const io::YamlNode m = motors[i];
    MotorFactors& mf = f.motors[i];
    const io::Range factor = io::Range::closed(-1.0, 1.0);
    mf.yaw = m.get_double("yaw", factor);
    mf.throttle = m.get_double("throttle", factor);
    mf.forward = m.get_double("forward", factor);
    mf.lateral = m.get_double("lateral", factor);
    const int dir = m.get_int("direction", 1, io::Range::closed(-1, 1));
    if (dir == 0) m.fail("direction", "must be 1 (normal) or -1 (reversed)");
    mf.direction = dir;
    mf.forward_coupling_direction = m.get_int("forward_coupling", 0, io::Range::closed(-1, 1));
    m.mark_used("name");
    m.expect_done();
  }
  f.joystick_gain = n.get_double("joystick_gain", f.joystick_gain, io::Range{0.0, 1.0, true, false});
  f.throttle_gain = n.get_double("throttle_gain", f.throttle_gain, io::Range{0.0, 10.0, true, false});
  f.yaw_scale = n.get_double("yaw_scale", f.yaw_scale, io::Range{0.0, 10.0, true, false});
  f.fv_coupling_k = n.get_double("fv_coupling_k", f.fv_coupling_k, io::Range::closed(0.0, 1.5));
  if (const auto p = n.find("pwm")) {
    f.pwm_neutral_us = p->get_double("neutral_us", f.pwm_neutral_us, io::Range::closed(800, 2200));
    f.pwm_half_range_us = p->get_double("half_range_us", f.pwm_half_range_us, io::Range{0.0, 1000.0, true, false});
    f.pwm_min_us = p->get_double("min_us", f.pwm_min_us, io::Range::closed(800, 2200));
    f.pwm_max_us = p->get_double("max_us", f.pwm_max_us, io::Range::closed(800, 2200));
    if (!(f.pwm_min_us < f.pwm_neutral_us && f.pwm_neutral_us < f.pwm_max_us)) {
      p->fail("expected min_us < neutral_us < max_us");
    }
    p->expect_done();
  }
  n.expect_done();
  return f;
}

double rate(const io::YamlNode& n, const std::string& key, double fallback) {
  return n.get_double(key, fallback, io::Range::closed(0.0, 1000.0));
}

}  // namespace

LinkConfig parse_link_config(const io::YamlNode& root, const std::filesystem::path& path) {
  LinkConfig c;
  c.path = path;
  const io::YamlNode n = root.at("vehicle_link");
  c.control_mode = n.get_enum("control_mode", {"wrench", "rc_override"}) == "wrench" ? ControlMode::kWrench
                                                                                     : ControlMode::kRcOverride;
  c.firmware = parse_firmware(n.at("firmware"));
  if (const auto ids = n.find("ids")) {
    c.vehicle_sysid = static_cast<std::uint8_t>(ids->get_int("vehicle_sysid", c.vehicle_sysid, io::Range::closed(1, 255)));
    c.vehicle_compid = static_cast<std::uint8_t>(ids->get_int("vehicle_compid", c.vehicle_compid, io::Range::closed(0, 255)));
    c.gcs_sysid = static_cast<std::uint8_t>(ids->get_int("gcs_sysid", c.gcs_sysid, io::Range::closed(1, 255)));
    c.gcs_compid = static_cast<std::uint8_t>(ids->get_int("gcs_compid", c.gcs_compid, io::Range::closed(0, 255)));
    ids->expect_done();
  }
  c.command_rate_hz = n.get_double("command_rate_hz", c.command_rate_hz, io::Range{0.0, 500.0, true, false});
  c.imu_message = n.get_enum("imu_message", {"scaled_imu2", "raw_imu"}, "scaled_imu2") == "raw_imu"
                      ? ImuMessage::kRawImu
                      : ImuMessage::kScaledImu2;
  const io::YamlNode s = n.at("streams_hz");
  c.streams.imu_hz = rate(s, "imu", c.streams.imu_hz);
  c.streams.pressure_hz = rate(s, "pressure", c.streams.pressure_hz);
  c.streams.attitude_hz = rate(s, "attitude", c.streams.attitude_hz);
  c.streams.sys_status_hz = rate(s, "sys_status", c.streams.sys_status_hz);
  c.streams.servo_output_hz = rate(s, "servo_output", c.streams.servo_output_hz);
  c.streams.system_time_hz = rate(s, "system_time", c.streams.system_time_hz);
  s.expect_done();

  const io::YamlNode f = n.at("failsafe");
  FailsafeTimings& fs = c.failsafe;
  fs.heartbeat_timeout_s = f.get_double("heartbeat_timeout_s", io::Range{0.0, 600.0, true, false});
  fs.hold_s = f.get_double("hold_s", io::Range::closed(0.0, 3600.0));
  fs.surface_s = f.get_double("surface_s", io::Range::closed(0.0, 3600.0));
  fs.camera_timeout_s = f.get_double("camera_timeout_s", io::Range{0.0, 600.0, true, false});
  fs.hold_action = f.get_enum("hold", {"neutral", "alt_hold"}) == "neutral" ? HoldAction::kNeutral : HoldAction::kAltHold;
  fs.surface_action =
      f.get_enum("surface", {"surface_mode", "heave"}) == "heave" ? SurfaceAction::kHeave : SurfaceAction::kSurfaceMode;
  fs.surface_heave = f.get_double("surface_heave", fs.surface_heave, io::Range{0.0, 1.0, true, false});
  fs.abort_disarm = f.get_enum("abort_disarm", {"after_ascent", "immediately"}) == "immediately"
                        ? AbortDisarm::kImmediately
                        : AbortDisarm::kAfterAscent;
  f.expect_done();

  const io::YamlNode cmd = n.at("commands");
  c.commands.timeout_s = cmd.get_double("timeout_s", io::Range{0.0, 60.0, true, false});
  c.commands.retries = cmd.get_int("retries", io::Range::closed(0, 20));
  cmd.expect_done();

  const io::YamlNode ts = n.at("timesync");
  c.timesync.period_s = ts.get_double("period_s", io::Range{0.0, 600.0, true, false});
  c.timesync.startup_period_s = ts.get_double("startup_period_s", c.timesync.startup_period_s, io::Range{0.0, 600.0, true, false});
  c.timesync.window_s = ts.get_double("window_s", io::Range{0.0, 3600.0, true, false});
  c.timesync.max_rtt_s = ts.get_double("max_rtt_s", c.timesync.max_rtt_s, io::Range{0.0, 60.0, true, false});
  ts.expect_done();

  c.camera_latency_s = n.get_double("camera_latency_s", io::Range::closed(0.0, 5.0));

  const io::YamlNode d = n.at("depth");
  c.depth.water_density_kg_m3 = d.get_double("water_density_kg_m3", io::Range::closed(900.0, 1100.0));
  c.depth.gravity_m_s2 = d.get_double("gravity_m_s2", c.depth.gravity_m_s2, io::Range::closed(9.7, 9.9));
  const io::YamlNode sp = d.at("surface_pressure_hpa");
  if (sp.is_scalar() && sp.as_string() == "calibrate") {
    c.depth.calibrate_surface = true;
    c.depth.calibration_samples = d.get_int("calibration_samples", c.depth.calibration_samples, io::Range::closed(1, 10000));
  } else {
    c.depth.surface_pressure_hpa = d.get_double("surface_pressure_hpa", io::Range::closed(500.0, 1200.0));
    if (d.has("calibration_samples")) d.fail("calibration_samples", "only with surface_pressure_hpa: calibrate");
  }
  d.expect_done();

  if (const auto l = n.find("limits")) {
    SensorLimits& L = c.limits;
    L.max_accel_m_s2 = l->get_double("max_accel_m_s2", L.max_accel_m_s2, io::Range::positive());
    L.max_gyro_rad_s = l->get_double("max_gyro_rad_s", L.max_gyro_rad_s, io::Range::positive());
    L.min_pressure_hpa = l->get_double("min_pressure_hpa", L.min_pressure_hpa, io::Range::non_negative());
    L.max_pressure_hpa = l->get_double("max_pressure_hpa", L.max_pressure_hpa, io::Range::positive());
    if (!(L.min_pressure_hpa < L.max_pressure_hpa)) l->fail("expected min_pressure_hpa < max_pressure_hpa");
    L.max_future_s = l->get_double("max_future_s", L.max_future_s, io::Range::non_negative());
    l->expect_done();
  }
  n.expect_done();
  root.expect_done();
  return c;
}

LinkConfig load_link_config(const std::filesystem::path& path) {
  return parse_link_config(io::YamlNode::load_file(path), path);
}

}  // namespace netpen::vehicle
