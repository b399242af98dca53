#include "netpen/simvehicle/ardusub_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "netpen/core/angles.hpp"
#include "netpen/core/pose.hpp"

namespace netpen::simvehicle {
namespace {

std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

// MAVLink enums used here (common.xml).
constexpr std::uint8_t kMavTypeSubmarine = 12;
constexpr std::uint8_t kMavAutopilotArdupilotmega = 3;
constexpr std::uint8_t kModeFlagCustomModeEnabled = 1;
constexpr std::uint8_t kModeFlagGuidedEnabled = 8;
constexpr std::uint8_t kModeFlagStabilizeEnabled = 16;
constexpr std::uint8_t kModeFlagManualInputEnabled = 64;
constexpr std::uint8_t kModeFlagSafetyArmed = 128;
constexpr std::uint8_t kMavStateStandby = 3, kMavStateActive = 4, kMavStateCritical = 5;
constexpr std::uint8_t kSeverityCritical = 2, kSeverityWarning = 4, kSeverityInfo = 6;
constexpr std::uint8_t kResultAccepted = 0, kResultDenied = 2, kResultUnsupported = 3, kResultFailed = 4;
constexpr std::uint16_t kCmdDoSetMode = 176, kCmdComponentArmDisarm = 400, kCmdSetMessageInterval = 511;
constexpr float kMagicForceArm = 2989.0f, kMagicForceArmDisarm = 21196.0f;

std::int64_t interval_from_hz(double hz) { return hz > 0 ? static_cast<std::int64_t>(std::llround(1e6 / hz)) : 0; }

std::int16_t saturate_int16(double v) {
  if (!std::isfinite(v)) return 0;
  return static_cast<std::int16_t>(std::clamp(std::round(v), -32768.0, 32767.0));
}

std::uint32_t boot_ms(Time t) { return static_cast<std::uint32_t>(t / 1'000'000); }

}  // namespace

ArduSubEmulator::ArduSubEmulator(const ArduSubParams& params) : params_(params), rc_(neutral_rc(params)) {
  pwm_us_.fill(1500.0);
  const auto add = [&](std::uint32_t id, double hz) {
    const std::int64_t iv = interval_from_hz(hz);
    streams_.push_back({id, iv, iv, 0});
  };
  add(mavlink::Heartbeat::kId, params.heartbeat_hz);
  add(mavlink::SysStatus::kId, params.sys_status_hz);
  add(mavlink::SystemTime::kId, params.system_time_hz);
  add(mavlink::Attitude::kId, params.attitude_hz);
  add(mavlink::ScaledImu2::kId, params.scaled_imu2_hz);
  add(mavlink::ScaledPressure2::kId, params.scaled_pressure2_hz);
  add(mavlink::ServoOutputRaw::kId, params.servo_output_raw_hz);
}

std::int64_t ArduSubEmulator::interval_us(std::uint32_t msgid) const {
  for (const Stream& s : streams_) {
    if (s.msgid == msgid) return s.interval_us;
  }
  return 0;
}

std::vector<EmulatorEvent> ArduSubEmulator::take_events() {
  std::vector<EmulatorEvent> e;
  e.swap(events_);
  return e;
}

void ArduSubEmulator::event(Time t, std::string kind, std::string detail) {
  events_.push_back({t, std::move(kind), std::move(detail)});
}

template <class Msg>
void ArduSubEmulator::emit(const Msg& msg) {
  std::vector<mavlink::Frame>& out = out_ != nullptr ? *out_ : pending_;
  out.push_back(make_frame(mavlink::FrameHeader{seq_++, params_.sysid, params_.compid}, msg));
}

void ArduSubEmulator::text(std::uint8_t severity, const std::string& message) {
  mavlink::StatusText st;
  st.severity = severity;
  std::copy_n(message.begin(), std::min(message.size(), st.text.size()), st.text.begin());
  emit(st);
}

void ArduSubEmulator::set_neutral() {
  // Sub::set_neutral_controls: every pilot channel back to its trim.
  for (int c : {kRcPitch, kRcRoll, kRcThrottle, kRcYaw, kRcForward, kRcLateral}) rc_[c] = params_.rc_trim_us;
}

// ---- input -------------------------------------------------------------------------------------

void ArduSubEmulator::on_frame(const mavlink::Frame& f, Time now) {
  ++counters_.frames_in;
  now_ = now;
  const bool from_gcs = f.sysid == params_.gcs_sysid;
  switch (f.msgid) {
    case mavlink::Heartbeat::kId: {
      mavlink::Heartbeat hb;
      mavlink::decode(f, hb);
      // GCS_MAVLINK: a heartbeat from MAV_GCS_SYSID refreshes sysid_mygcs_last_seen.
      if (from_gcs) {
        ++counters_.gcs_heartbeats;
        last_gcs_seen_ = now;
      }
      break;
    }
    case mavlink::ManualControl::kId: {
      mavlink::ManualControl mc;
      mavlink::decode(f, mc);
      // GCS_MAVLink_Sub.cpp: only from our GCS, only aimed at us.
      if (!from_gcs || mc.target != params_.sysid) {
        ++counters_.manual_control_ignored;
        break;
      }
      ++counters_.manual_control;
      const RcChannels in = joystick_to_rc(params_, mc.x, mc.y, mc.z, mc.r, mc.s, mc.t);
      for (int c = 0; c < 8; ++c) rc_[c] = in[c];
      last_override_ = now;
      last_pilot_input_ = now;
      last_gcs_seen_ = now;  // ArduSub counts MANUAL_CONTROL as a GCS heartbeat
      break;
    }
    case mavlink::RcChannelsOverride::kId: {
      mavlink::RcChannelsOverride ov;
      mavlink::decode(f, ov);
      if (!from_gcs || (ov.target_system != params_.sysid && ov.target_system != 0)) {
        ++counters_.rc_override_ignored;
        break;
      }
      ++counters_.rc_override;
      last_pilot_input_ = now;
      const std::array<std::uint16_t, 8> v{ov.chan1_raw, ov.chan2_raw, ov.chan3_raw, ov.chan4_raw,
                                           ov.chan5_raw, ov.chan6_raw, ov.chan7_raw, ov.chan8_raw};
      for (int c = 0; c < 8; ++c) {
        if (v[c] == std::numeric_limits<std::uint16_t>::max()) continue;  // "ignore this field"
        // 0 releases the channel back to the RC receiver; the sim vehicle has none, so trim.
        rc_[c] = v[c] == 0 ? params_.rc_trim_us : std::clamp<double>(v[c], params_.rc_min_us, params_.rc_max_us);
      }
      last_override_ = now;
      break;
    }
    case mavlink::CommandLong::kId: {
      mavlink::CommandLong c;
      mavlink::decode(f, c);
      if (c.target_system != params_.sysid && c.target_system != 0) {
        ++counters_.not_for_us;
        break;
      }
      handle_command(c.command, {c.param1, c.param2, c.param3, c.param4, c.param5, c.param6, c.param7}, f.sysid,
                     f.compid, now);
      break;
    }
    case mavlink::CommandInt::kId: {
      mavlink::CommandInt c;
      mavlink::decode(f, c);
      if (c.target_system != params_.sysid && c.target_system != 0) {
        ++counters_.not_for_us;
        break;
      }
      handle_command(c.command, {c.param1, c.param2, c.param3, c.param4, static_cast<float>(c.x),
                                 static_cast<float>(c.y), c.z},
                     f.sysid, f.compid, now);
      break;
    }
    case mavlink::Timesync::kId: {
      mavlink::Timesync ts;
      mavlink::decode(f, ts);
      if (ts.tc1 != 0) break;  // an answer to a request of ours: ArduSub sends none here
      mavlink::Timesync answer;
      answer.tc1 = now;  // the receive time on the vehicle clock, ns
      answer.ts1 = ts.ts1;
      answer.target_system = f.sysid;
      answer.target_component = f.compid;
      ++counters_.timesync_answered;
      emit(answer);
      break;
    }
    default:
      break;  // other messages are parsed and ignored, as ArduSub ignores what it does not handle
  }
}

void ArduSubEmulator::handle_command(std::uint16_t command, const std::array<float, 7>& p, std::uint8_t src_sys,
                                     std::uint8_t src_comp, Time now) {
  ++counters_.commands;
  std::uint8_t result = kResultUnsupported;
  switch (command) {
    case kCmdComponentArmDisarm: result = command_arm_disarm(p[0], p[1], now); break;
    case kCmdDoSetMode: result = command_set_mode(p[0], p[1], now); break;
    case kCmdSetMessageInterval: result = command_message_interval(p[0], p[1], p[2], now); break;
    default:
      ++counters_.commands_unsupported;
      event(now, "command_unsupported", "command " + std::to_string(command) + " is not emulated: MAV_RESULT_UNSUPPORTED");
      break;
  }
  mavlink::CommandAck ack;
  ack.command = command;
  ack.result = result;
  ack.target_system = src_sys;
  ack.target_component = src_comp;
  emit(ack);
}

std::uint8_t ArduSubEmulator::command_arm_disarm(float p1, float p2, Time now) {
  // GCS_MAVLINK::handle_command_component_arm_disarm
  if (p1 == 1.0f) {
    if (armed_) return kResultAccepted;
    const bool checks = p2 != kMagicForceArm && p2 != kMagicForceArmDisarm;
    if (!checks) {
      armed_ = true;
      text(kSeverityInfo, "Arming motors");
      event(now, "arm", "armed by COMMAND (forced, checks skipped)");
      return kResultAccepted;
    }
    return arm(now, "COMMAND") ? kResultAccepted : kResultFailed;
  }
  if (p1 == 0.0f) {
    if (armed_) disarm(now, "COMMAND");
    return kResultAccepted;
  }
  return kResultUnsupported;
}

bool ArduSubEmulator::arm(Time now, const std::string& reason) {
  if (armed_) return true;
  std::string refused;
  if (!last_sensors_.imu) {
    refused = "PreArm: AHRS: not ready (no IMU sample yet)";
  } else if (params_.arming_requires_gcs_heartbeat && !last_gcs_seen_) {
    refused = "PreArm: no GCS heartbeat yet";
  }
  if (!refused.empty()) {
    text(kSeverityCritical, refused);
    event(now, "arm_refused", reason + ": " + refused);
    return false;
  }
  armed_ = true;
  set_neutral();  // so that stale sticks do not jump the vehicle; the pilot's next input counts
  heading_initialised_ = false;
  depth_target_valid_ = false;
  text(kSeverityInfo, "Arming motors");
  event(now, "arm", "armed by " + reason + " in " + mode_name(mode_));
  return true;
}

void ArduSubEmulator::disarm(Time now, const std::string& reason) {
  if (!armed_) return;
  armed_ = false;
  text(kSeverityInfo, "Disarming motors");
  event(now, "disarm", "disarmed by " + reason);
}

std::uint8_t ArduSubEmulator::command_set_mode(float base_mode, float custom_mode, Time now) {
  // GCS_MAVLINK::_set_mode_common: only custom modes.
  if ((static_cast<std::uint32_t>(base_mode) & kModeFlagCustomModeEnabled) == 0) return kResultDenied;
  if (!(custom_mode >= 0.0f) || custom_mode > 1e6f) return kResultFailed;
  return set_mode(static_cast<std::uint32_t>(custom_mode), now, "COMMAND") ? kResultAccepted : kResultFailed;
}

bool ArduSubEmulator::set_mode(std::uint32_t m, Time now, const std::string& reason) {
  if (m == mode_) return true;
  const SubMode sm = static_cast<SubMode>(m);
  const bool emulated = sm == SubMode::kManual || sm == SubMode::kStabilize || sm == SubMode::kAltHold ||
                        sm == SubMode::kSurface;
  if (!is_ardusub_mode(m)) {
    event(now, "mode_refused", reason + ": " + mode_name(m) + " is not an ArduSub mode");
    return false;
  }
  if (!emulated) {
    text(kSeverityWarning, "Mode " + mode_name(m) + " not emulated by netpen");
    event(now, "mode_refused", reason + ": " + mode_name(m) + " is not emulated");
    return false;
  }
  if ((sm == SubMode::kAltHold) && !last_sensors_.depth) {
    text(kSeverityWarning, "Depth sensor is not connected.");  // Sub::control_check_barometer
    event(now, "mode_refused", reason + ": ALT_HOLD without a depth sample");
    return false;
  }
  // The stabilised modes start holding what the vehicle has now.
  heading_initialised_ = false;
  depth_target_valid_ = false;
  if (sm == SubMode::kManual) set_neutral();  // ModeManual::init
  event(now, "mode", mode_name(mode_) + " -> " + mode_name(m) + " (" + reason + ")");
  mode_ = m;
  return true;
}

std::uint8_t ArduSubEmulator::command_message_interval(float msgid_f, float interval_f, float p3, Time now) {
  // GCS_MAVLINK::handle_command_set_message_interval / set_message_interval
  if (p3 != 0.0f) return kResultDenied;
  const auto msgid = static_cast<std::uint32_t>(msgid_f);
  const auto interval = static_cast<std::int32_t>(interval_f);
  Stream* s = nullptr;
  for (Stream& st : streams_) {
    if (st.msgid == msgid) s = &st;
  }
  if (s == nullptr) {
    event(now, "interval_refused", "message " + std::to_string(msgid) + " is not sent by the emulator");
    return kResultDenied;
  }
  std::int64_t us = 0;
  if (interval == 0) {
    us = s->default_interval_us;
  } else if (interval == -1) {
    us = 0;
  } else if (interval < 0) {
    return kResultDenied;
  } else {
    us = std::clamp<std::int64_t>(interval, 1000, 60'000'000);  // ms resolution, at most a minute
    us = us / 1000 * 1000;
  }
  s->interval_us = us;
  s->next_due = now;
  const mavlink::MessageDef* def = mavlink::find_message(msgid);
  event(now, "interval", std::string(def != nullptr ? def->name : "?") + " every " + std::to_string(us) + " us");
  return kResultAccepted;
}

// ---- the loop ----------------------------------------------------------------------------------

void ArduSubEmulator::run_failsafes(Time now) {
  // RC overrides time out (RC_OVERRIDE_TIME): the channels go back to the (absent) receiver: trim.
  if (last_override_ && now - *last_override_ > from_seconds(params_.rc_override_timeout_s)) {
    set_neutral();
    last_override_.reset();
  }
  // Sub::failsafe_pilot_input_check
  if (params_.pilot_input_failsafe != PilotInputFailsafe::kDisabled) {
    const Time last = last_pilot_input_.value_or(0);
    if (now < last + from_seconds(params_.pilot_input_timeout_s)) {
      if (fs_pilot_) event(now, "failsafe_cleared", "pilot input");
      fs_pilot_ = false;
    } else if (!fs_pilot_) {
      fs_pilot_ = true;
      text(kSeverityCritical, "Lost manual control");
      event(now, "failsafe", "pilot input: none for " + seconds_text(params_.pilot_input_timeout_s));
      set_neutral();
      if (params_.pilot_input_failsafe == PilotInputFailsafe::kDisarm) disarm(now, "pilot input failsafe");
    }
  }
  // Sub::failsafe_gcs_check
  if (params_.gcs_failsafe != GcsFailsafe::kDisabled && last_gcs_seen_) {
    if (now - *last_gcs_seen_ < from_seconds(params_.gcs_timeout_s)) {
      if (fs_gcs_) {
        text(kSeverityWarning, "GCS Failsafe Cleared");
        event(now, "failsafe_cleared", "GCS heartbeat");
      }
      fs_gcs_ = false;
    } else {
      if (!last_gcs_warn_ || now - *last_gcs_warn_ > from_seconds(30.0)) {
        last_gcs_warn_ = now;
        text(kSeverityWarning, "MYGCS: " + std::to_string(params_.gcs_sysid) + ", heartbeat lost");
      }
      if (!fs_gcs_ && armed_) {
        fs_gcs_ = true;
        event(now, "failsafe", "GCS heartbeat: none for " + seconds_text(params_.gcs_timeout_s));
        switch (params_.gcs_failsafe) {
          case GcsFailsafe::kDisarm: disarm(now, "GCS failsafe"); break;
          case GcsFailsafe::kHold:
            if (!set_mode(static_cast<std::uint32_t>(SubMode::kAltHold), now, "GCS failsafe")) disarm(now, "GCS failsafe (hold failed)");
            break;
          case GcsFailsafe::kSurface:
            if (!set_mode(static_cast<std::uint32_t>(SubMode::kSurface), now, "GCS failsafe")) disarm(now, "GCS failsafe (surface failed)");
            break;
          default: break;
        }
      }
    }
  }
}

MotorInputs ArduSubEmulator::run_mode(Time now, const SensorView& s) {
  const ArduSubParams& p = params_;
  MotorInputs in = manual_inputs(p, rc_);
  const SubMode sm = static_cast<SubMode>(mode_);
  if (sm == SubMode::kManual || !s.attitude_valid) return in;

  // The AHRS estimate: truth with the configured error.
  const Eigen::Vector3d rpy = rpy_from_rotation(s.q_WB.toRotationMatrix()) + p.ahrs_error_rpy_rad;
  const Eigen::Vector3d& w = s.w_B_rad_s;
  // Roll and pitch levelled (the pilot's roll/pitch sticks are lean targets in ArduSub; here level).
  in.roll = std::clamp(-(p.stabilize_kp * rpy.x() + p.stabilize_kd * w.x()), -1.0, 1.0);
  in.pitch = std::clamp(-(p.stabilize_kp * rpy.y() + p.stabilize_kd * w.y()), -1.0, 1.0);
  // Yaw: the stick is a rate demand; centred, the heading is held (after 250 ms to slow down).
  const double yaw_stick = rc_norm_input(p, rc_[kRcYaw]);
  if (!heading_initialised_) {
    heading_target_rad_ = rpy.z();
    heading_initialised_ = true;
  }
  double yaw_rate_target = 0.0;
  if (std::abs(yaw_stick) > 0.05) {
    yaw_rate_target = yaw_stick * p.yaw_rate_max_rad_s;
    heading_target_rad_ = rpy.z();
    last_yaw_input_ = now;
  } else if (now < last_yaw_input_ + from_seconds(0.25)) {
    heading_target_rad_ = rpy.z();
  } else {
    yaw_rate_target = p.yaw_heading_kp * wrap_pi(heading_target_rad_ - rpy.z());
  }
  in.yaw = std::clamp(p.yaw_rate_kp * (yaw_rate_target - w.z()), -1.0, 1.0);

  if (sm == SubMode::kStabilize || !s.depth) return in;  // STABILIZE: throttle stays the pilot's

  // ALT_HOLD and SURFACE: depth from the Bar30, its rate from successive samples.
  const double z = s.depth->depth_m;
  if (!depth_target_valid_) {
    depth_target_m_ = z;
    depth_target_valid_ = true;
  }
  const double dt = last_step_ ? to_seconds(now - *last_step_) : 0.0;
  double climb_demand_m_s = 0.0;  // up positive
  if (sm == SubMode::kSurface) {
    climb_demand_m_s = p.surface_climb_m_s;
  } else {
    const double thr = rc_norm_input(p, rc_[kRcThrottle]);
    if (std::abs(thr) > p.throttle_deadzone) {
      climb_demand_m_s = (thr - std::copysign(p.throttle_deadzone, thr)) / (1.0 - p.throttle_deadzone) * p.pilot_speed_m_s;
    }
  }
  depth_target_m_ -= climb_demand_m_s * dt;
  const bool at_surface = z < p.surface_depth_m;
  if (at_surface || depth_target_m_ < p.surface_depth_m) depth_target_m_ = std::max(depth_target_m_, p.surface_depth_m * 0.5);
  in.throttle = std::clamp(p.depth_kp * (z - depth_target_m_) + p.depth_kd * depth_rate_m_s_, -1.0, 1.0);
  if (sm == SubMode::kSurface && at_surface) set_mode(static_cast<std::uint32_t>(SubMode::kAltHold), now, "SURFACE_COMPLETE");
  return in;
}

std::vector<mavlink::Frame> ArduSubEmulator::step(Time now, const SensorView& s) {
  std::vector<mavlink::Frame> out;
  out.swap(pending_);
  out_ = &out;
  now_ = now;
  // The depth rate from the newest two depth samples (low-passed, 0.2 s).
  if (s.depth && (!prev_depth_ || s.depth->stamp != prev_depth_->stamp)) {
    if (prev_depth_ && s.depth->stamp > prev_depth_->stamp) {
      const double dt = to_seconds(s.depth->stamp - prev_depth_->stamp);
      const double rate = (s.depth->depth_m - prev_depth_->depth_m) / dt;
      const double a = dt / (dt + 0.2);
      depth_rate_m_s_ += a * (rate - depth_rate_m_s_);
    }
    prev_depth_ = s.depth;
  }
  last_sensors_ = s;

  run_failsafes(now);
  std::array<double, kThrusterCount> motor_out{};
  if (armed_) motor_out = mix_vectored(params_, run_mode(now, s));
  for (std::size_t i = 0; i < kThrusterCount; ++i) pwm_us_[i] = armed_ ? thrust_to_pwm(params_, motor_out[i]) : 1500.0;
  if (last_step_ && now > *last_step_) {
    const double current_A = s.electrical_power_W / params_.battery_voltage_v;
    consumed_mah_ += current_A * to_seconds(now - *last_step_) / 3.6;
  }
  last_step_ = now;

  // Telemetry due now.
  for (Stream& st : streams_) {
    if (st.interval_us <= 0 || now < st.next_due) continue;
    st.next_due += st.interval_us * 1000;
    if (st.next_due <= now) st.next_due = now + st.interval_us * 1000;  // late (a slow caller): no burst
    switch (st.msgid) {
      case mavlink::Heartbeat::kId: {
        mavlink::Heartbeat hb;
        hb.type = kMavTypeSubmarine;
        hb.autopilot = kMavAutopilotArdupilotmega;
        hb.base_mode = kModeFlagStabilizeEnabled | kModeFlagManualInputEnabled | kModeFlagCustomModeEnabled;
        const SubMode sm = static_cast<SubMode>(mode_);
        if (sm == SubMode::kAuto || sm == SubMode::kGuided || sm == SubMode::kCircle || sm == SubMode::kPosHold) {
          hb.base_mode |= kModeFlagGuidedEnabled;
        }
        if (armed_) hb.base_mode |= kModeFlagSafetyArmed;
        hb.custom_mode = mode_;
        hb.system_status = failsafe_active() ? kMavStateCritical : armed_ ? kMavStateActive : kMavStateStandby;
        emit(hb);
        break;
      }
      case mavlink::SysStatus::kId: {
        mavlink::SysStatus ss;
        ss.voltage_battery = static_cast<std::uint16_t>(std::llround(params_.battery_voltage_v * 1000.0));
        ss.current_battery = saturate_int16(s.electrical_power_W / params_.battery_voltage_v * 100.0);
        ss.battery_remaining = static_cast<std::int8_t>(
            std::clamp(std::round(100.0 * (1.0 - consumed_mah_ / params_.battery_capacity_mah)), 0.0, 100.0));
        emit(ss);
        break;
      }
      case mavlink::SystemTime::kId: {
        mavlink::SystemTime t;
        t.time_unix_usec = 0;  // no GPS and no time from a GCS: ArduSub has no UNIX time
        t.time_boot_ms = boot_ms(now);
        emit(t);
        break;
      }
      case mavlink::Attitude::kId: {
        if (!s.attitude_valid) break;
        const Eigen::Vector3d rpy = rpy_from_rotation(s.q_WB.toRotationMatrix()) + params_.ahrs_error_rpy_rad;
        mavlink::Attitude a;
        a.time_boot_ms = boot_ms(now);
        a.roll = static_cast<float>(wrap_pi(rpy.x()));
        a.pitch = static_cast<float>(wrap_pi(rpy.y()));
        a.yaw = static_cast<float>(wrap_pi(rpy.z()));
        a.rollspeed = static_cast<float>(s.w_B_rad_s.x());
        a.pitchspeed = static_cast<float>(s.w_B_rad_s.y());
        a.yawspeed = static_cast<float>(s.w_B_rad_s.z());
        emit(a);
        break;
      }
      case mavlink::ScaledImu2::kId: {
        if (!s.imu) break;
        mavlink::ScaledImu2 m;
        m.time_boot_ms = boot_ms(s.imu->stamp);
        const double to_mg = 1000.0 / params_.gravity_m_s2;
        m.xacc = saturate_int16(s.imu->accel_m_s2.x() * to_mg);
        m.yacc = saturate_int16(s.imu->accel_m_s2.y() * to_mg);
        m.zacc = saturate_int16(s.imu->accel_m_s2.z() * to_mg);
        m.xgyro = saturate_int16(s.imu->gyro_rad_s.x() * 1000.0);
        m.ygyro = saturate_int16(s.imu->gyro_rad_s.y() * 1000.0);
        m.zgyro = saturate_int16(s.imu->gyro_rad_s.z() * 1000.0);
        m.temperature = saturate_int16(params_.water_temperature_degc * 100.0);
        emit(m);
        break;
      }
      case mavlink::ScaledPressure2::kId: {
        if (!s.depth) break;
        mavlink::ScaledPressure2 m;
        m.time_boot_ms = boot_ms(s.depth->stamp);
        m.press_abs = static_cast<float>(params_.atmospheric_pressure_hpa +
                                         params_.water_density_kg_m3 * params_.gravity_m_s2 * s.depth->depth_m / 100.0);
        m.press_diff = 0.0f;
        m.temperature = saturate_int16(params_.water_temperature_degc * 100.0);
        emit(m);
        break;
      }
      case mavlink::ServoOutputRaw::kId: {
        mavlink::ServoOutputRaw m;
        m.time_usec = static_cast<std::uint32_t>(now / 1000);  // wraps after 71 min, as on the wire
        m.port = 0;
        std::array<std::uint16_t*, kThrusterCount> servo{&m.servo1_raw, &m.servo2_raw, &m.servo3_raw,
                                                         &m.servo4_raw, &m.servo5_raw, &m.servo6_raw};
        for (std::size_t i = 0; i < kThrusterCount; ++i) *servo[i] = static_cast<std::uint16_t>(pwm_us_[i]);
        emit(m);
        break;
      }
      default: break;
    }
  }
  out_ = nullptr;
  counters_.frames_out += out.size();
  return out;
}

ThrusterCommands ArduSubEmulator::motor_commands() const {
  ThrusterCommands c{};
  for (std::size_t i = 0; i < kThrusterCount; ++i) {
    c[static_cast<std::size_t>(params_.outputs[i].thruster)] = (pwm_us_[i] - 1500.0) / 400.0;
  }
  return c;
}

}  // namespace netpen::simvehicle
