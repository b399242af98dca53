#include "netpen/vehicle/link_failsafe.hpp"

#include <algorithm>
#include <cctype>

#include "netpen/vehicle/command_sequencer.hpp"

namespace netpen::vehicle {

const char* to_string(FailsafeState s) {
  switch (s) {
    case FailsafeState::kNominal: return "nominal";
    case FailsafeState::kHold: return "hold";
    case FailsafeState::kSurface: return "surface";
    case FailsafeState::kStopped: return "stopped";
  }
  return "?";
}

LinkFailsafe::LinkFailsafe(const FailsafeTimings& timings) : t_(timings) {}

void LinkFailsafe::start(Time now) {
  started_ = true;
  start_ = now;
  if (last_vehicle_hb_ < 0) last_vehicle_hb_ = now;
  if (last_gcs_hb_ok_ < 0) last_gcs_hb_ok_ = now;
  last_camera_ = now;
}

void LinkFailsafe::enter(FailsafeState s, Time now, const std::string& why, EventLog& log) {
  state_ = s;
  entered_at_ = now;
  if (s == FailsafeState::kHold) {
    cause_ = why;
    ++stats_.entered_hold;
  } else if (s == FailsafeState::kSurface) {
    ++stats_.entered_surface;
  } else if (s == FailsafeState::kStopped) {
    ++stats_.entered_stopped;
  }
  log.add(now, std::string("failsafe_") + to_string(s), why);
}

void LinkFailsafe::trigger(Time now, const std::string& cause, EventLog& log) {
  if (state_ == FailsafeState::kNominal) enter(FailsafeState::kHold, now, cause, log);
}

void LinkFailsafe::on_vehicle_heartbeat(Time now, bool armed, std::uint32_t custom_mode, EventLog& log) {
  last_vehicle_hb_ = now;
  const bool was_armed = armed_.value_or(false);
  armed_ = armed;
  if (!started_ || state_ != FailsafeState::kNominal) return;
  if (was_armed && !armed) {
    if (disarm_expected_) {
      disarm_expected_ = false;
    } else {
      trigger(now, "vehicle_disarmed: the vehicle disarmed without a command from netpen", log);
      return;
    }
  }
  if (expected_mode_ && custom_mode != *expected_mode_) {
    trigger(now, std::string("vehicle_mode_changed: ") + ardusub_mode_name(*expected_mode_) + " -> " +
                     ardusub_mode_name(custom_mode) + " (" + std::to_string(custom_mode) + ")",
            log);
  }
}

void LinkFailsafe::on_gcs_heartbeat(Time now, bool sent_ok) {
  if (sent_ok) last_gcs_hb_ok_ = now;
}

void LinkFailsafe::on_statustext(Time now, std::uint8_t /*severity*/, std::string_view text, EventLog& log) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool alarm = (lower.find("failsafe") != std::string::npos || lower.find("leak") != std::string::npos) &&
                     lower.find("clear") == std::string::npos;
  if (!alarm) return;
  ++stats_.statustext_failsafes;
  if (started_) trigger(now, "vehicle_failsafe: " + std::string(text), log);
}

void LinkFailsafe::on_camera_frame(Time now, EventLog& log) {
  last_camera_ = now;
  if (camera_lost_) {
    camera_lost_ = false;
    log.add(now, "camera_restored");
  }
}

FailsafeState LinkFailsafe::tick(Time now, EventLog& log) {
  if (!started_) return state_;
  const Time timeout = from_seconds(t_.heartbeat_timeout_s);
  if (!camera_lost_ && now - last_camera_ > from_seconds(t_.camera_timeout_s)) {
    camera_lost_ = true;
    ++stats_.camera_losses;
    log.add(now, "camera_lost", "no frame for " + std::to_string(t_.camera_timeout_s) + " s");
  }
  switch (state_) {
    case FailsafeState::kNominal:
      if (now - last_vehicle_hb_ > timeout) {
        trigger(now, "vehicle_heartbeat_lost: none for " + std::to_string(t_.heartbeat_timeout_s) + " s", log);
      } else if (now - last_gcs_hb_ok_ > timeout) {
        trigger(now, "gcs_heartbeat_not_sent: none sent for " + std::to_string(t_.heartbeat_timeout_s) + " s", log);
      }
      break;
    case FailsafeState::kHold:
      if (now - entered_at_ >= from_seconds(t_.hold_s)) enter(FailsafeState::kSurface, now, "after hold_s", log);
      break;
    case FailsafeState::kSurface:
      if (now - entered_at_ >= from_seconds(t_.surface_s)) enter(FailsafeState::kStopped, now, "after surface_s", log);
      break;
    case FailsafeState::kStopped:
      break;
  }
  return state_;
}

}  // namespace netpen::vehicle
