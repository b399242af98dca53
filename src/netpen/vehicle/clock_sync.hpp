#pragma once
// vehicle::ClockSync: the offset of the vehicle's boot clock to the companion's, from MAVLink TIMESYNC.
//
// netpen asks with tc1 = 0, ts1 = companion time t0 (ns); the autopilot answers tc1 = its boot time
// t_v (ns), ts1 = t0 echoed; the answer arrives at companion time t1. Assuming the two legs take
// equally long, t_v was read at (t0 + t1) / 2, so
//     offset = t_v - (t0 + t1) / 2        (vehicle = companion + offset)
// with an error of at most RTT / 2 = (t1 - t0) / 2 whatever the asymmetry. The estimate is the answer
// with the smallest round trip among those received in the last `window_s` (queueing only ever adds
// delay, so the fastest answer is the least distorted), and its uncertainty is half that RTT. A
// sliding window follows a drifting clock: the offset is at most window_s old.
// Answers are rejected (and counted) when ts1 matches no request sent (an answer to another GCS),
// the RTT is negative or above max_rtt_s, or tc1 is not positive.
// Pure: the caller passes every time; no clock of its own.
#include <cstdint>
#include <deque>
#include <optional>

#include "netpen/core/time.hpp"

namespace netpen::vehicle {

struct ClockSyncStats {
  std::uint64_t requests = 0;
  std::uint64_t answers = 0;            // accepted
  std::uint64_t rejected_unknown = 0;   // ts1 not one of ours
  std::uint64_t rejected_rtt = 0;       // negative or above max_rtt_s
  std::uint64_t rejected_invalid = 0;   // tc1 <= 0
};

class ClockSync {
 public:
  ClockSync(double window_s, double max_rtt_s);

  // A request sent at companion time `now`: returns ts1 to put in the TIMESYNC (tc1 = 0).
  std::int64_t make_request(Time now);
  // An answer (tc1 = vehicle ns, ts1 = echoed) received at companion time `now`. True if used.
  bool on_answer(std::int64_t tc1, std::int64_t ts1, Time now);

  bool synced() const { return best_.has_value(); }
  // vehicle time = companion time + offset (ns). 0 before any answer.
  std::int64_t offset_ns() const { return best_ ? best_->offset : 0; }
  // Half the round trip of the answer in use (ns); -1 before any answer.
  std::int64_t uncertainty_ns() const { return best_ ? best_->rtt / 2 : -1; }
  // Vehicle boot time (ns) -> companion time. Only meaningful when synced().
  Time to_companion(std::int64_t vehicle_ns) const { return vehicle_ns - offset_ns(); }
  Time from_boot_ms(std::uint32_t time_boot_ms) const { return to_companion(static_cast<std::int64_t>(time_boot_ms) * 1'000'000); }
  Time from_boot_us(std::uint64_t time_usec) const { return to_companion(static_cast<std::int64_t>(time_usec) * 1'000); }

  const ClockSyncStats& stats() const { return stats_; }
  std::size_t samples() const { return window_samples_.size(); }

 private:
  struct Sample {
    Time received = 0;
    std::int64_t offset = 0;
    std::int64_t rtt = 0;
  };
  void refresh(Time now);

  Time window_;
  Time max_rtt_;
  std::deque<std::int64_t> pending_;  // ts1 of requests not yet answered (bounded)
  std::deque<Sample> window_samples_;
  std::optional<Sample> best_;
  ClockSyncStats stats_;
  static constexpr std::size_t kMaxPending = 64;
};

}  // namespace netpen::vehicle
