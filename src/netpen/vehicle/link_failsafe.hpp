#pragma once
// vehicle::LinkFailsafe: when netpen stops flying the mission, and what it does instead.
//
// Monitoring starts with start(now) (the runtime calls it when the startup commands are done). Any
// of these, while Nominal, enters Hold:
//   - no vehicle HEARTBEAT for heartbeat_timeout_s                       (vehicle_heartbeat_lost)
//   - no GCS heartbeat sent successfully for heartbeat_timeout_s         (gcs_heartbeat_not_sent)
//   - the vehicle disarmed without netpen commanding it                  (vehicle_disarmed)
//   - the vehicle left the mode netpen set (expect_mode)                 (vehicle_mode_changed)
//   - a STATUSTEXT naming a failsafe or a leak (not a "cleared" one)     (vehicle_failsafe)
//   - trigger(now, cause) by the runtime
// Hold lasts hold_s, then Surface for surface_s, then Stopped. The states latch: a heartbeat that
// comes back does not resume the mission (the operator restarts netpen). What each state sends is the
// runtime's business (vehicle_runtime.hpp). A camera with no frame for camera_timeout_s is counted
// and logged (camera_lost / camera_restored) but changes no state: the mission FSM's own loc_lost
// Hold handles localization. Every transition is an event with its time.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "netpen/vehicle/events.hpp"
#include "netpen/vehicle/link_config.hpp"

namespace netpen::vehicle {

enum class FailsafeState { kNominal, kHold, kSurface, kStopped };
const char* to_string(FailsafeState state);

struct FailsafeStats {
  std::uint64_t entered_hold = 0, entered_surface = 0, entered_stopped = 0;
  std::uint64_t camera_losses = 0, statustext_failsafes = 0;
};

class LinkFailsafe {
 public:
  explicit LinkFailsafe(const FailsafeTimings& timings);

  void start(Time now);
  bool started() const { return started_; }

  void on_vehicle_heartbeat(Time now, bool armed, std::uint32_t custom_mode, EventLog& log);
  void on_gcs_heartbeat(Time now, bool sent_ok);
  void on_statustext(Time now, std::uint8_t severity, std::string_view text, EventLog& log);
  void on_camera_frame(Time now, EventLog& log);
  // What netpen commanded: the next disarm / the mode is expected (not a failsafe).
  void expect_mode(std::optional<std::uint32_t> mode) { expected_mode_ = mode; }
  void expect_disarm() { disarm_expected_ = true; }
  void trigger(Time now, const std::string& cause, EventLog& log);

  // Advances the timers; returns the state now.
  FailsafeState tick(Time now, EventLog& log);

  FailsafeState state() const { return state_; }
  Time entered_at() const { return entered_at_; }
  const std::string& cause() const { return cause_; }
  bool camera_lost() const { return camera_lost_; }
  const FailsafeStats& stats() const { return stats_; }

 private:
  void enter(FailsafeState s, Time now, const std::string& why, EventLog& log);

  FailsafeTimings t_;
  bool started_ = false;
  FailsafeState state_ = FailsafeState::kNominal;
  Time entered_at_ = -1;
  std::string cause_;
  Time last_vehicle_hb_ = -1, last_gcs_hb_ok_ = -1, last_camera_ = -1, start_ = 0;
  std::optional<bool> armed_;
  std::optional<std::uint32_t> expected_mode_;
  bool disarm_expected_ = false;
  bool camera_lost_ = false;
  FailsafeStats stats_;
};

}  // namespace netpen::vehicle
