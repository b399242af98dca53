#include "netpen/vehicle/command_sequencer.hpp"

#include <algorithm>
#include <cmath>

namespace netpen::vehicle {

const char* ardusub_mode_name(std::uint32_t mode) {
  switch (mode) {
    case 0: return "STABILIZE";
    case 1: return "ACRO";
    case 2: return "ALT_HOLD";
    case 3: return "AUTO";
    case 4: return "GUIDED";
    case 7: return "CIRCLE";
    case 9: return "SURFACE";
    case 16: return "POSHOLD";
    case 19: return "MANUAL";
    case 20: return "MOTOR_DETECT";
    default: return "UNKNOWN";
  }
}

CommandRequest set_mode_request(std::uint32_t custom_mode) {
  CommandRequest r;
  r.name = std::string("set_mode ") + ardusub_mode_name(custom_mode);
  r.command = kCmdDoSetMode;
  r.params[0] = 1.0f;  // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
  r.params[1] = static_cast<float>(custom_mode);
  return r;
}

CommandRequest arm_request(bool arm) {
  CommandRequest r;
  r.name = arm ? "arm" : "disarm";
  r.command = kCmdComponentArmDisarm;
  r.params[0] = arm ? 1.0f : 0.0f;
  return r;
}

CommandRequest message_interval_request(std::uint32_t message_id, double rate_hz, const std::string& what) {
  CommandRequest r;
  r.name = "message_interval " + what;
  r.command = kCmdSetMessageInterval;
  r.params[0] = static_cast<float>(message_id);
  r.params[1] = static_cast<float>(std::lround(1e6 / rate_hz));  // interval in us
  return r;
}

const char* to_string(CommandOutcome o) {
  switch (o) {
    case CommandOutcome::kQueued: return "queued";
    case CommandOutcome::kInFlight: return "in_flight";
    case CommandOutcome::kAccepted: return "accepted";
    case CommandOutcome::kRejected: return "rejected";
    case CommandOutcome::kTimedOut: return "timed_out";
    case CommandOutcome::kCancelled: return "cancelled";
  }
  return "?";
}

CommandSequencer::CommandSequencer(const CommandTimings& timings, std::uint8_t target_sysid, std::uint8_t target_compid,
                                   std::uint8_t own_sysid)
    : timings_(timings), target_sysid_(target_sysid), target_compid_(target_compid), own_sysid_(own_sysid) {}

std::size_t CommandSequencer::enqueue(const CommandRequest& request) {
  records_.push_back(CommandRecord{request});
  queue_.push_back(records_.size() - 1);
  return records_.size() - 1;
}

mavlink::CommandLong CommandSequencer::message(const CommandRecord& r) const {
  mavlink::CommandLong m;
  m.target_system = target_sysid_;
  m.target_component = target_compid_;
  m.command = r.request.command;
  m.confirmation = static_cast<std::uint8_t>(std::min(r.attempts - 1, 255));
  m.param1 = r.request.params[0];
  m.param2 = r.request.params[1];
  m.param3 = r.request.params[2];
  m.param4 = r.request.params[3];
  m.param5 = r.request.params[4];
  m.param6 = r.request.params[5];
  m.param7 = r.request.params[6];
  return m;
}

void CommandSequencer::finish(CommandOutcome outcome, Time now, EventLog& log, const std::string& detail) {
  CommandRecord& r = records_[*in_flight_];
  r.outcome = outcome;
  r.finished = now;
  log.add(now, std::string("command_") + to_string(outcome), r.request.name + detail);
  in_flight_.reset();
}

std::optional<mavlink::CommandLong> CommandSequencer::tick(Time now, EventLog& log) {
  if (in_flight_ && now >= deadline_) {
    CommandRecord& r = records_[*in_flight_];
    if (r.attempts > timings_.retries) {
      ++stats_.timed_out;
      finish(CommandOutcome::kTimedOut, now, log,
             ": no COMMAND_ACK after " + std::to_string(r.attempts) + " attempts of " +
                 std::to_string(timings_.timeout_s) + " s");
      return std::nullopt;
    } else {
      ++r.attempts;
      ++stats_.sent;
      ++stats_.resent;
      deadline_ = now + from_seconds(timings_.timeout_s);
      log.add(now, "command_retry", r.request.name + ": attempt " + std::to_string(r.attempts));
      return message(r);
    }
  }
  if (!in_flight_ && !queue_.empty()) {
    in_flight_ = queue_.front();
    queue_.pop_front();
    CommandRecord& r = records_[*in_flight_];
    r.outcome = CommandOutcome::kInFlight;
    r.attempts = 1;
    r.first_sent = now;
    ++stats_.sent;
    deadline_ = now + from_seconds(timings_.timeout_s);
    log.add(now, "command_sent", r.request.name);
    return message(r);
  }
  return std::nullopt;
}

void CommandSequencer::cancel_queued(Time now, EventLog& log) {
  for (const std::size_t h : queue_) {
    records_[h].outcome = CommandOutcome::kCancelled;
    records_[h].finished = now;
    log.add(now, "command_cancelled", records_[h].request.name);
  }
  queue_.clear();
}

void CommandSequencer::on_ack(const mavlink::CommandAck& ack, Time now, EventLog& log) {
  const bool for_us = ack.target_system == 0 || ack.target_system == own_sysid_;
  if (!in_flight_ || !for_us || ack.command != records_[*in_flight_].request.command) {
    ++stats_.acks_ignored;
    return;
  }
  CommandRecord& r = records_[*in_flight_];
  r.result = ack.result;
  if (ack.result == kMavResultInProgress) {
    deadline_ = now + from_seconds(timings_.timeout_s);
    return;
  }
  if (ack.result == kMavResultAccepted) {
    ++stats_.accepted;
    finish(CommandOutcome::kAccepted, now, log, "");
  } else {
    ++stats_.rejected;
    finish(CommandOutcome::kRejected, now, log, ": MAV_RESULT " + std::to_string(ack.result));
  }
}

}  // namespace netpen::vehicle
