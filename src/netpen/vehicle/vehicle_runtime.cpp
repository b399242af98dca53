#include "netpen/vehicle/vehicle_runtime.hpp"

#include <algorithm>
#include <cstring>

namespace netpen::vehicle {

namespace {
constexpr std::uint8_t kMavTypeGcs = 6, kMavAutopilotInvalid = 8, kMavStateActive = 4;
constexpr std::uint8_t kMavModeFlagSafetyArmed = 128, kMavModeFlagManualInputEnabled = 64;

std::string text_of(const mavlink::StatusText& m) {
  const auto end = std::find(m.text.begin(), m.text.end(), '\0');
  return std::string(m.text.begin(), end);
}
}  // namespace

const char* to_string(RuntimePhase p) {
  switch (p) {
    case RuntimePhase::kWaitVehicle: return "wait_vehicle";
    case RuntimePhase::kStarting: return "starting";
    case RuntimePhase::kRunning: return "running";
    case RuntimePhase::kFinished: return "finished";
    case RuntimePhase::kFailed: return "failed";
  }
  return "?";
}

mavlink::EncodedFrame to_wire(const mavlink::Frame& f) {
  return mavlink::encode_frame(mavlink::FrameHeader{f.seq, f.sysid, f.compid}, *f.def,
                               std::span<const std::uint8_t>(f.payload.data(), f.payload_length));
}

VehicleRuntime::VehicleRuntime(const LinkConfig& config, onboard::NavigationStack& stack, const RuntimeOptions& options)
    : cfg_(config),
      stack_(stack),
      opt_(options),
      clock_(config.timesync.window_s, config.timesync.max_rtt_s),
      sensors_(config.depth, config.limits),
      commands_(config.commands, config.vehicle_sysid, config.vehicle_compid, config.gcs_sysid),
      failsafe_(config.failsafe) {
  const model::ThrustAllocator& alloc = stack_.navigator().allocator();
  if (cfg_.control_mode == ControlMode::kWrench) {
    wrench_.emplace(cfg_.firmware, alloc);
  } else {
    rc_.emplace(cfg_.firmware, alloc);
  }
  sticks_ = WrenchMapper::neutral(cfg_.vehicle_sysid);
  if (rc_) rc_sticks_ = rc_->neutral(cfg_.vehicle_sysid, cfg_.vehicle_compid);
}

void VehicleRuntime::request(const CommandRequest& r, Time now, bool startup) {
  const bool actuating = r.command == kCmdDoSetMode || r.command == kCmdComponentArmDisarm;
  if (opt_.dry_run && actuating) {
    ++counters_.dry_run_suppressed;
    log_.add(now, "dry_run_would_send", r.name);
    return;
  }
  const std::size_t h = commands_.enqueue(r);
  if (startup) {
    startup_all_.push_back(h);
    if (actuating) startup_fatal_.push_back(h);
  }
  if (r.command == kCmdComponentArmDisarm) {
    if (r.params[0] != 0.0f) {
      arm_handle_ = h;
    } else {
      disarm_handle_ = h;
      disarm_sent_ = true;
      failsafe_.expect_disarm();
    }
  }
}

void VehicleRuntime::begin_startup(Time now) {
  const StreamRates& s = cfg_.streams;
  const bool raw = cfg_.imu_message == ImuMessage::kRawImu;
  const struct {
    std::uint32_t id;
    double hz;
    const char* name;
  } streams[] = {{raw ? mavlink::RawImu::kId : mavlink::ScaledImu2::kId, s.imu_hz, raw ? "RAW_IMU" : "SCALED_IMU2"},
                 {mavlink::ScaledPressure2::kId, s.pressure_hz, "SCALED_PRESSURE2"},
                 {mavlink::Attitude::kId, s.attitude_hz, "ATTITUDE"},
                 {mavlink::SysStatus::kId, s.sys_status_hz, "SYS_STATUS"},
                 {mavlink::ServoOutputRaw::kId, s.servo_output_hz, "SERVO_OUTPUT_RAW"},
                 {mavlink::SystemTime::kId, s.system_time_hz, "SYSTEM_TIME"}};
  for (const auto& st : streams) {
    if (st.hz > 0) request(message_interval_request(st.id, st.hz, st.name), now, true);
  }
  request(set_mode_request(kModeManual), now, true);
  if (opt_.arm) request(arm_request(true), now, true);
  phase_ = RuntimePhase::kStarting;
  log_.add(now, "startup", std::string("control_mode ") + to_string(cfg_.control_mode) + (opt_.arm ? ", arm" : ", no arm") +
                               (opt_.dry_run ? ", dry run" : ""));
}

void VehicleRuntime::on_mavlink(const mavlink::Frame& frame, Time now) {
  ++counters_.frames_in;
  if (frame.sysid != cfg_.vehicle_sysid || frame.compid != cfg_.vehicle_compid) {
    ++counters_.frames_other_system;
    return;
  }
  switch (frame.msgid) {
    case mavlink::Heartbeat::kId: {
      mavlink::Heartbeat m;
      mavlink::decode(frame, m);
      ++counters_.vehicle_heartbeats;
      const bool armed = (m.base_mode & kMavModeFlagSafetyArmed) != 0;
      if (!vehicle_seen_) {
        vehicle_seen_ = true;
        log_.add(now, "vehicle_heartbeat", "type " + std::to_string(m.type) + ", autopilot " + std::to_string(m.autopilot) +
                                               ", mode " + ardusub_mode_name(m.custom_mode) + (armed ? ", armed" : ", disarmed"));
        begin_startup(now);
      } else {
        if (armed != vehicle_armed_) log_.add(now, armed ? "vehicle_armed" : "vehicle_disarmed");
        if (m.custom_mode != vehicle_mode_) log_.add(now, "vehicle_mode", ardusub_mode_name(m.custom_mode));
      }
      vehicle_armed_ = armed;
      vehicle_mode_ = m.custom_mode;
      failsafe_.on_vehicle_heartbeat(now, armed, m.custom_mode, log_);
      break;
    }
    case mavlink::Timesync::kId: {
      mavlink::Timesync m;
      mavlink::decode(frame, m);
      if (m.tc1 == 0) {  // the vehicle asks: answer with our time, its ts1 echoed
        mavlink::Timesync a;
        a.tc1 = now;
        a.ts1 = m.ts1;
        a.target_system = frame.sysid;
        a.target_component = frame.compid;
        pending_out_.push_back(make_frame(mavlink::FrameHeader{seq_++, cfg_.gcs_sysid, cfg_.gcs_compid}, a));
        ++counters_.timesync_requests_answered;
      } else {
        clock_.on_answer(m.tc1, m.ts1, now);
        if (clock_.synced() && !was_synced_) {
          was_synced_ = true;
          log_.add(now, "clock_synced", "offset " + std::to_string(clock_.offset_ns()) + " ns, +- " +
                                            std::to_string(clock_.uncertainty_ns()) + " ns");
        }
      }
      break;
    }
    case mavlink::CommandAck::kId: {
      mavlink::CommandAck m;
      mavlink::decode(frame, m);
      commands_.on_ack(m, now, log_);
      break;
    }
    case mavlink::StatusText::kId: {
      mavlink::StatusText m;
      mavlink::decode(frame, m);
      ++counters_.statustexts;
      const std::string text = text_of(m);
      log_.add(now, "vehicle_statustext", "severity " + std::to_string(m.severity) + ": " + text);
      failsafe_.on_statustext(now, m.severity, text, log_);
      break;
    }
    case mavlink::ScaledImu2::kId:
    case mavlink::RawImu::kId: {
      std::optional<ImuSample> s;
      if (frame.msgid == mavlink::ScaledImu2::kId && cfg_.imu_message == ImuMessage::kScaledImu2) {
        mavlink::ScaledImu2 m;
        mavlink::decode(frame, m);
        s = sensors_.imu(m, clock_, now);
      } else if (frame.msgid == mavlink::RawImu::kId && cfg_.imu_message == ImuMessage::kRawImu) {
        mavlink::RawImu m;
        mavlink::decode(frame, m);
        s = sensors_.imu(m, clock_, now);
      }
      if (s) stack_.add_imu(*s);
      break;
    }
    case mavlink::ScaledPressure2::kId: {
      mavlink::ScaledPressure2 m;
      mavlink::decode(frame, m);
      const auto d = sensors_.depth(m, clock_, now);
      if (sensors_.surface_calibrated() && !was_calibrated_) {
        was_calibrated_ = true;
        log_.add(now, "depth_surface", "surface pressure " + std::to_string(sensors_.surface_pressure_hpa()) + " hPa");
      }
      if (d) stack_.add_depth(*d);
      break;
    }
    case mavlink::Attitude::kId: {
      mavlink::Attitude m;
      mavlink::decode(frame, m);
      sensors_.attitude(m, clock_, now);
      break;
    }
    default:
      break;
  }
}

void VehicleRuntime::on_image(const ImageFrame& frame) {
  ++counters_.images;
  failsafe_.on_camera_frame(frame.delivery_stamp, log_);
  if (stack_.add_image(frame)) ++counters_.poses;
}

void VehicleRuntime::on_dvl(const DvlSample& sample) {
  if (sample.stamp <= last_dvl_) {
    ++counters_.dvl_out_of_order;
    return;
  }
  last_dvl_ = sample.stamp;
  ++counters_.dvl;
  stack_.add_dvl(sample);
}

void VehicleRuntime::on_heartbeat_sent(Time now, bool ok) {
  if (!ok) ++counters_.gcs_heartbeats_failed;
  failsafe_.on_gcs_heartbeat(now, ok);
}

void VehicleRuntime::update_sticks_from_step(const onboard::ControlStep& step, Time /*now*/) {
  if (wrench_) {
    sticks_ = wrench_->map(step.tau_B, cfg_.vehicle_sysid);
  } else {
    rc_sticks_ = rc_->map(step.tau_B, cfg_.vehicle_sysid, cfg_.vehicle_compid);
  }
  have_sticks_ = true;
}

void VehicleRuntime::on_failsafe_change(FailsafeState s, Time now) {
  const FailsafeTimings& f = cfg_.failsafe;
  failsafe_.expect_mode(std::nullopt);  // netpen changes the mode itself from here on
  sticks_ = WrenchMapper::neutral(cfg_.vehicle_sysid);
  if (rc_) rc_sticks_ = rc_->neutral(cfg_.vehicle_sysid, cfg_.vehicle_compid);
  have_sticks_ = true;
  if (s == FailsafeState::kHold && f.hold_action == HoldAction::kAltHold) request(set_mode_request(kModeAltHold), now, false);
  if (s == FailsafeState::kSurface) {
    if (f.surface_action == SurfaceAction::kSurfaceMode) {
      request(set_mode_request(kModeSurface), now, false);
    } else {
      sticks_.z = static_cast<std::int16_t>(std::lround(500.0 + 500.0 * f.surface_heave));
      if (rc_) {
        rc_sticks_.chan3_raw = static_cast<std::uint16_t>(
            std::lround(cfg_.firmware.pwm_neutral_us + cfg_.firmware.pwm_half_range_us * f.surface_heave));
      }
    }
  }
}

void VehicleRuntime::send_sticks(std::vector<mavlink::Frame>& out, Time now) {
  if (now < next_command_) return;
  next_command_ = now + period_from_hz(cfg_.command_rate_hz);
  const FailsafeState fs = failsafe_.state();
  if (fs == FailsafeState::kStopped) {
    if (rc_ && !released_ && !opt_.dry_run) {
      emit(out, RcOverrideMapper::release(cfg_.vehicle_sysid, cfg_.vehicle_compid));
      released_ = true;
    }
    return;
  }
  if (!have_sticks_) return;
  if (opt_.dry_run) {
    ++counters_.dry_run_suppressed;
    if (!dry_run_logged_) {
      dry_run_logged_ = true;
      log_.add(now, "dry_run_would_send", wrench_ ? "MANUAL_CONTROL (every command period; counted, not logged again)"
                                                  : "RC_CHANNELS_OVERRIDE (every command period; counted, not logged again)");
    }
    return;
  }
  if (wrench_) {
    emit(out, sticks_);
    ++counters_.manual_control_sent;
  } else {
    emit(out, rc_sticks_);
    ++counters_.rc_override_sent;
  }
}

std::vector<mavlink::Frame> VehicleRuntime::tick(Time now) {
  std::vector<mavlink::Frame> out;
  out.swap(pending_out_);
  step_ = nullptr;
  if (now >= next_heartbeat_) {
    mavlink::Heartbeat hb;
    hb.type = kMavTypeGcs;
    hb.autopilot = kMavAutopilotInvalid;
    hb.base_mode = kMavModeFlagManualInputEnabled;
    hb.system_status = kMavStateActive;
    emit(out, hb);
    ++counters_.gcs_heartbeats;
    if (!opt_.confirm_heartbeats) failsafe_.on_gcs_heartbeat(now, true);
    next_heartbeat_ = now + kNanosecondsPerSecond;
  }
  if (now >= next_timesync_) {
    mavlink::Timesync ts;
    ts.tc1 = 0;
    ts.ts1 = clock_.make_request(now);
    ts.target_system = cfg_.vehicle_sysid;
    ts.target_component = cfg_.vehicle_compid;
    emit(out, ts);
    next_timesync_ = now + from_seconds(clock_.synced() ? cfg_.timesync.period_s : cfg_.timesync.startup_period_s);
  }
  if (phase_ == RuntimePhase::kStarting) {
    for (const std::size_t h : startup_fatal_) {
      const CommandRecord& r = commands_.record(h);
      if (r.outcome == CommandOutcome::kRejected || r.outcome == CommandOutcome::kTimedOut) {
        phase_ = RuntimePhase::kFailed;
        commands_.cancel_queued(now, log_);  // no arm after a refused mode
        log_.add(now, "startup_failed", r.request.name + " " + to_string(r.outcome) +
                                            (r.outcome == CommandOutcome::kRejected ? " (MAV_RESULT " + std::to_string(r.result) + ")"
                                                                                    : " after " + std::to_string(r.attempts) + " attempts") +
                                            "; netpen sends nothing but heartbeats");
        return out;
      }
    }
  }
  if (const auto c = commands_.tick(now, log_)) emit(out, *c);
  if (arm_handle_ && !netpen_armed_ && commands_.record(*arm_handle_).outcome == CommandOutcome::kAccepted) {
    netpen_armed_ = true;
  }

  if (phase_ == RuntimePhase::kStarting) {
    bool done = true;
    for (const std::size_t h : startup_all_) {
      const CommandOutcome o = commands_.record(h).outcome;
      done = done && o != CommandOutcome::kQueued && o != CommandOutcome::kInFlight;
    }
    for (const std::size_t h : startup_fatal_) {
      const CommandOutcome o = commands_.record(h).outcome;
      done = done && o == CommandOutcome::kAccepted;  // a failure is handled on the next tick
    }
    if (done && clock_.synced()) {
      phase_ = RuntimePhase::kRunning;
      failsafe_.start(now);
      if (!opt_.dry_run) failsafe_.expect_mode(kModeManual);
      log_.add(now, "running", "clock offset " + std::to_string(clock_.offset_ns()) + " ns +- " +
                                   std::to_string(clock_.uncertainty_ns()) + " ns");
    }
  }
  if (phase_ != RuntimePhase::kRunning && phase_ != RuntimePhase::kFinished) return out;

  const FailsafeState fs = failsafe_.tick(now, log_);
  if (fs != last_failsafe_) {
    last_failsafe_ = fs;
    on_failsafe_change(fs, now);
  }
  if (phase_ == RuntimePhase::kRunning) {
    step_ = stack_.tick(now);
    if (step_ != nullptr) {
      ++counters_.control_steps;
      if (const auto& tr = step_->mission.transition) {
        log_.add(now, "mission", std::string(planning::to_string(tr->from)) + " -> " + planning::to_string(tr->to) + ": " +
                                     tr->reason);
      }
      if (fs == FailsafeState::kNominal) update_sticks_from_step(*step_, now);
      const planning::Mission& mission = stack_.navigator().mission();
      const bool abort = step_->mission.state == planning::MissionState::kAbort;
      if (abort && cfg_.failsafe.abort_disarm == AbortDisarm::kImmediately && !disarm_sent_) {
        log_.add(now, "mission_abort", "disarm at once (abort_disarm: immediately)");
        request(arm_request(false), now, false);
        disarm_sent_ = true;
      }
      if (mission.finished()) {
        phase_ = RuntimePhase::kFinished;
        sticks_ = WrenchMapper::neutral(cfg_.vehicle_sysid);
        if (rc_) rc_sticks_ = rc_->neutral(cfg_.vehicle_sysid, cfg_.vehicle_compid);
        log_.add(now, "mission_finished", abort ? "Abort at the surface" : "Done");
        if (!disarm_sent_ && (abort || netpen_armed_)) {
          request(arm_request(false), now, false);
          disarm_sent_ = true;
        }
      }
    }
  }
  send_sticks(out, now);
  return out;
}

std::vector<mavlink::Frame> VehicleRuntime::shutdown(Time now) {
  std::vector<mavlink::Frame> out;
  log_.add(now, "shutdown", netpen_armed_ ? "neutral sticks, disarm" : "neutral sticks");
  if (opt_.dry_run) return out;
  if (wrench_) {
    emit(out, WrenchMapper::neutral(cfg_.vehicle_sysid));
  } else {
    emit(out, RcOverrideMapper::release(cfg_.vehicle_sysid, cfg_.vehicle_compid));
  }
  if (netpen_armed_) {
    mavlink::CommandLong c;
    c.target_system = cfg_.vehicle_sysid;
    c.target_component = cfg_.vehicle_compid;
    c.command = kCmdComponentArmDisarm;
    c.param1 = 0.0f;
    emit(out, c);
  }
  return out;
}

nlohmann::json VehicleRuntime::summary() const {
  nlohmann::json j;
  j["phase"] = to_string(phase_);
  j["control_mode"] = to_string(cfg_.control_mode);
  j["dry_run"] = opt_.dry_run;
  j["armed_by_netpen"] = netpen_armed_;
  const RuntimeCounters& c = counters_;
  j["link"] = {{"frames_in", c.frames_in}, {"frames_other_system", c.frames_other_system}, {"frames_out", c.frames_out},
               {"vehicle_heartbeats", c.vehicle_heartbeats}, {"gcs_heartbeats", c.gcs_heartbeats},
               {"gcs_heartbeats_failed", c.gcs_heartbeats_failed}, {"timesync_requests_answered", c.timesync_requests_answered},
               {"statustexts", c.statustexts}, {"manual_control_sent", c.manual_control_sent},
               {"rc_override_sent", c.rc_override_sent}, {"dry_run_suppressed", c.dry_run_suppressed}};
  const ClockSyncStats& cs = clock_.stats();
  j["clock"] = {{"synced", clock_.synced()}, {"offset_ns", clock_.offset_ns()}, {"uncertainty_ns", clock_.uncertainty_ns()},
                {"requests", cs.requests}, {"answers", cs.answers}, {"rejected_unknown", cs.rejected_unknown},
                {"rejected_rtt", cs.rejected_rtt}, {"rejected_invalid", cs.rejected_invalid}};
  const auto sensor = [](const SensorCounters& s) {
    return nlohmann::json{{"accepted", s.accepted}, {"pre_sync", s.pre_sync}, {"non_finite", s.non_finite},
                          {"out_of_range", s.out_of_range}, {"out_of_order", s.out_of_order}, {"future", s.future},
                          {"calibrating", s.calibrating}};
  };
  j["sensors"] = {{"imu", sensor(sensors_.imu_counters())}, {"depth", sensor(sensors_.depth_counters())},
                  {"attitude", sensor(sensors_.attitude_counters())},
                  {"surface_pressure_hpa", sensors_.surface_pressure_hpa()},
                  {"images", c.images}, {"poses", c.poses}, {"dvl", c.dvl}, {"dvl_out_of_order", c.dvl_out_of_order}};
  const CommandStats& k = commands_.stats();
  nlohmann::json list = nlohmann::json::array();
  for (const CommandRecord& r : commands_.records()) {
    list.push_back({{"name", r.request.name}, {"outcome", to_string(r.outcome)}, {"attempts", r.attempts}, {"result", r.result}});
  }
  j["commands"] = {{"sent", k.sent}, {"resent", k.resent}, {"accepted", k.accepted}, {"rejected", k.rejected},
                   {"timed_out", k.timed_out}, {"acks_ignored", k.acks_ignored}, {"list", list}};
  const FailsafeStats& f = failsafe_.stats();
  j["failsafe"] = {{"state", to_string(failsafe_.state())}, {"cause", failsafe_.cause()},
                   {"entered_hold", f.entered_hold}, {"entered_surface", f.entered_surface},
                   {"entered_stopped", f.entered_stopped}, {"camera_losses", f.camera_losses},
                   {"statustext_failsafes", f.statustext_failsafes}};
  const MapperStats& m = wrench_ ? wrench_->stats() : rc_->stats();
  j["mapper"] = {{"calls", m.calls}, {"saturated", m.saturated}, {"not_converged", m.not_converged}, {"non_finite", m.non_finite}};
  j["control_steps"] = c.control_steps;
  return j;
}

}  // namespace netpen::vehicle
