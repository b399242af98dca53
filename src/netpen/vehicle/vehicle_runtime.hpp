#pragma once
// vehicle::VehicleRuntime: the onboard stack on a live autopilot, with no I/O and no clock. The
// caller (apps/netpen/cmd_vehicle.cpp, or a test with a scripted autopilot) passes the companion
// time `now` (ns) with every call, feeds what arrives and sends what tick() returns.
//
//   on_mavlink(frame, now)  from the vehicle (sysid/compid of the link file; others are counted and
//                           dropped): HEARTBEAT (link + failsafe), TIMESYNC (answers -> ClockSync;
//                           the vehicle's own requests are answered), COMMAND_ACK (sequencer),
//                           STATUSTEXT (failsafe, log), SCALED_IMU2 / RAW_IMU / SCALED_PRESSURE2 /
//                           ATTITUDE (SensorAdapter -> the stack)
//   on_image(frame)         capture and delivery stamps on the companion clock (the caller sets
//                           delivery = the `now` it hands the frame over): detect + localize now
//   on_dvl(sample)          a DVL sample stamped on the companion clock
//   tick(now)               the frames to send now, in order
//
// Startup: GCS heartbeats at 1 Hz and TIMESYNC requests from the first tick. On the first vehicle
// heartbeat: SET_MESSAGE_INTERVAL for each configured stream, then DO_SET_MODE MANUAL, then (only
// with options.arm) ARM. Running starts once every startup command is done and the clock is
// synced; a refused or unanswered mode or arm command is a startup failure (phase kFailed: nothing
// but heartbeats is sent). A stream request that fails is logged, not fatal.
// Running: the stack ticks at every tick(now); each control step's tau_B is mapped (wrench mode:
// MANUAL_CONTROL, rc_override: RC_CHANNELS_OVERRIDE) and sent at most command_rate_hz.
// Failsafes (link_failsafe.hpp): Hold sends neutral sticks (and requests ALT_HOLD when configured);
// Surface requests SURFACE (or sends upward heave in MANUAL); Stopped sends no MANUAL_CONTROL (rc
// override: one release, channels back to the pilot), so ArduSub's own pilot-input failsafe acts.
// The mission's end: Abort disarms at once or when its ascent is done (abort_disarm); Done sends
// neutral sticks and disarms when netpen armed. Dry run (options.dry_run): heartbeats, TIMESYNC
// and the stream requests only; mode, arm, disarm and MANUAL_CONTROL are computed and logged
// ("dry_run_would_send") but never returned.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/core/msgs.hpp"
#include "netpen/mavlink/codec.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/vehicle/clock_sync.hpp"
#include "netpen/vehicle/command_sequencer.hpp"
#include "netpen/vehicle/events.hpp"
#include "netpen/vehicle/link_config.hpp"
#include "netpen/vehicle/link_failsafe.hpp"
#include "netpen/vehicle/sensor_adapter.hpp"
#include "netpen/vehicle/wrench_mapper.hpp"

namespace netpen::vehicle {

struct RuntimeOptions {
  bool arm = false;      // arm the vehicle (the command line's --arm); never otherwise
  bool dry_run = false;  // compute everything, send only heartbeats, TIMESYNC and stream requests
  // The caller reports each GCS heartbeat's send result (on_heartbeat_sent); otherwise every
  // heartbeat tick() returns counts as sent.
  bool confirm_heartbeats = false;
};

enum class RuntimePhase { kWaitVehicle, kStarting, kRunning, kFinished, kFailed };
const char* to_string(RuntimePhase phase);

struct RuntimeCounters {
  std::uint64_t frames_in = 0, frames_other_system = 0, frames_out = 0;
  std::uint64_t vehicle_heartbeats = 0, gcs_heartbeats = 0, gcs_heartbeats_failed = 0;
  std::uint64_t timesync_requests_answered = 0, statustexts = 0;
  std::uint64_t manual_control_sent = 0, rc_override_sent = 0, dry_run_suppressed = 0;
  std::uint64_t images = 0, poses = 0, dvl = 0, dvl_out_of_order = 0, control_steps = 0;
};

// A frame to send, built like the parser's frames (payload zero-extended, trailing zeros cut).
template <class Msg>
mavlink::Frame make_frame(const mavlink::FrameHeader& header, const Msg& msg) {
  mavlink::Frame f;
  f.seq = header.seq;
  f.sysid = header.sysid;
  f.compid = header.compid;
  f.msgid = Msg::kId;
  f.def = mavlink::find_message(Msg::kId);
  std::size_t n = mavlink::pack_payload(msg, std::span<std::uint8_t, mavlink::kMaxPayloadBytes>(f.payload));
  while (n > 1 && f.payload[n - 1] == 0) --n;
  f.payload_length = n;
  return f;
}
// The wire bytes of a frame (MAVLink 2, unsigned).
mavlink::EncodedFrame to_wire(const mavlink::Frame& frame);

class VehicleRuntime {
 public:
  // `stack` is the caller's (built from the same profile); its allocator is the mapper's belief of
  // the thrusters. Throws std::invalid_argument for an unusable mixer belief.
  VehicleRuntime(const LinkConfig& config, onboard::NavigationStack& stack, const RuntimeOptions& options);

  void on_mavlink(const mavlink::Frame& frame, Time now);
  void on_image(const ImageFrame& frame);
  void on_dvl(const DvlSample& sample);
  std::vector<mavlink::Frame> tick(Time now);
  void on_heartbeat_sent(Time now, bool ok);

  // Ctrl-C: neutral sticks now and, if netpen armed the vehicle, a disarm (sent once, unacknowledged
  // in the returned frames; the caller sends them and exits).
  std::vector<mavlink::Frame> shutdown(Time now);

  RuntimePhase phase() const { return phase_; }
  FailsafeState failsafe_state() const { return failsafe_.state(); }
  // The control step of the last tick (nullptr if it ran none).
  const onboard::ControlStep* step() const { return step_; }
  bool vehicle_armed() const { return vehicle_armed_; }
  std::uint32_t vehicle_mode() const { return vehicle_mode_; }
  const EventLog& events() const { return log_; }
  const RuntimeCounters& counters() const { return counters_; }
  const ClockSync& clock() const { return clock_; }
  const SensorAdapter& sensors() const { return sensors_; }
  const CommandSequencer& commands() const { return commands_; }
  const LinkFailsafe& failsafe() const { return failsafe_; }
  const std::optional<WrenchMapper>& wrench_mapper() const { return wrench_; }
  const std::optional<RcOverrideMapper>& rc_mapper() const { return rc_; }
  // Counters for summary.json: link, clock, sensors, commands, failsafe, mapper.
  nlohmann::json summary() const;

 private:
  template <class Msg>
  void emit(std::vector<mavlink::Frame>& out, const Msg& msg) {
    out.push_back(make_frame(mavlink::FrameHeader{seq_++, cfg_.gcs_sysid, cfg_.gcs_compid}, msg));
    ++counters_.frames_out;
  }
  void request(const CommandRequest& r, Time now, bool startup);
  void begin_startup(Time now);
  void on_failsafe_change(FailsafeState s, Time now);
  void send_sticks(std::vector<mavlink::Frame>& out, Time now);
  void update_sticks_from_step(const onboard::ControlStep& step, Time now);

  LinkConfig cfg_;
  onboard::NavigationStack& stack_;
  RuntimeOptions opt_;
  ClockSync clock_;
  SensorAdapter sensors_;
  CommandSequencer commands_;
  LinkFailsafe failsafe_;
  std::optional<WrenchMapper> wrench_;
  std::optional<RcOverrideMapper> rc_;
  EventLog log_;
  RuntimeCounters counters_;
  RuntimePhase phase_ = RuntimePhase::kWaitVehicle;
  std::uint8_t seq_ = 0;
  Time next_heartbeat_ = 0, next_timesync_ = 0, next_command_ = 0;
  Time last_dvl_ = -1;
  bool vehicle_seen_ = false, vehicle_armed_ = false;
  std::uint32_t vehicle_mode_ = 0;
  std::vector<std::size_t> startup_fatal_;   // mode / arm handles: must be accepted
  std::vector<std::size_t> startup_all_;
  bool netpen_armed_ = false;
  bool disarm_sent_ = false;
  bool released_ = false;
  FailsafeState last_failsafe_ = FailsafeState::kNominal;
  // The sticks sent while running: the latest control step's mapping (or a failsafe's).
  mavlink::ManualControl sticks_{};
  mavlink::RcChannelsOverride rc_sticks_{};
  bool have_sticks_ = false;
  bool mission_end_handled_ = false;
  const onboard::ControlStep* step_ = nullptr;
  std::optional<std::size_t> arm_handle_, disarm_handle_;
  bool was_synced_ = false, was_calibrated_ = false, dry_run_logged_ = false;
  std::vector<mavlink::Frame> pending_out_;  // answers to the vehicle's TIMESYNC requests
};

}  // namespace netpen::vehicle
