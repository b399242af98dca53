#pragma once
// vehicle::CommandSequencer: COMMAND_LONGs to the autopilot, one at a time, in the order queued.
// Each waits for the COMMAND_ACK of its command id for `timeout_s`; without one it is sent again
// with `confirmation` incremented, at most `retries` times, and then fails as timed out. An ACK
// MAV_RESULT_ACCEPTED (0) completes it; IN_PROGRESS (5) restarts its timeout; any other result
// fails it (rejected, with the result code). ACKs for another command, or addressed to another
// system, are ignored (counted). Every outcome is logged to the EventLog. Pure: the caller passes
// `now`, sends what tick() returns and feeds the ACKs back. The call that times a command out sends
// nothing else, so the caller can look at the outcome (and cancel_queued()) before the next one goes.
#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "netpen/mavlink/messages.hpp"
#include "netpen/vehicle/events.hpp"
#include "netpen/vehicle/link_config.hpp"

namespace netpen::vehicle {

// MAVLink ids netpen uses.
inline constexpr std::uint16_t kCmdSetMessageInterval = 511;
inline constexpr std::uint16_t kCmdDoSetMode = 176;
inline constexpr std::uint16_t kCmdComponentArmDisarm = 400;
inline constexpr std::uint8_t kMavResultAccepted = 0;
inline constexpr std::uint8_t kMavResultInProgress = 5;
// ArduSub custom modes.
inline constexpr std::uint32_t kModeStabilize = 0, kModeAltHold = 2, kModeSurface = 9, kModeManual = 19;
const char* ardusub_mode_name(std::uint32_t mode);

struct CommandRequest {
  std::string name;  // for the log, e.g. "set_mode MANUAL"
  std::uint16_t command = 0;
  std::array<float, 7> params{};
};

CommandRequest set_mode_request(std::uint32_t custom_mode);
CommandRequest arm_request(bool arm);
CommandRequest message_interval_request(std::uint32_t message_id, double rate_hz, const std::string& what);

enum class CommandOutcome { kQueued, kInFlight, kAccepted, kRejected, kTimedOut, kCancelled };
const char* to_string(CommandOutcome outcome);

struct CommandRecord {
  CommandRequest request;
  CommandOutcome outcome = CommandOutcome::kQueued;
  int attempts = 0;
  std::uint8_t result = 0;  // the ACK's MAV_RESULT when there was one
  Time first_sent = -1, finished = -1;
};

struct CommandStats {
  std::uint64_t sent = 0, resent = 0, accepted = 0, rejected = 0, timed_out = 0, acks_ignored = 0;
};

class CommandSequencer {
 public:
  CommandSequencer(const CommandTimings& timings, std::uint8_t target_sysid, std::uint8_t target_compid,
                   std::uint8_t own_sysid);

  // Returns the command's handle (index into records()).
  std::size_t enqueue(const CommandRequest& request);
  // The COMMAND_LONG to send now (a first attempt or a retry), if any. Times out the one in flight.
  std::optional<mavlink::CommandLong> tick(Time now, EventLog& log);
  void on_ack(const mavlink::CommandAck& ack, Time now, EventLog& log);
  // Drops every queued command (not the one in flight), each logged as cancelled.
  void cancel_queued(Time now, EventLog& log);

  bool idle() const { return !in_flight_ && queue_.empty(); }
  const CommandRecord& record(std::size_t handle) const { return records_.at(handle); }
  const std::vector<CommandRecord>& records() const { return records_; }
  const CommandStats& stats() const { return stats_; }

 private:
  mavlink::CommandLong message(const CommandRecord& r) const;
  void finish(CommandOutcome outcome, Time now, EventLog& log, const std::string& detail);

  CommandTimings timings_;
  std::uint8_t target_sysid_, target_compid_, own_sysid_;
  std::vector<CommandRecord> records_;
  std::deque<std::size_t> queue_;
  std::optional<std::size_t> in_flight_;
  Time deadline_ = 0;
  CommandStats stats_;
};

}  // namespace netpen::vehicle
