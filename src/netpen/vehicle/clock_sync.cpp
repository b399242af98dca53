#include "netpen/vehicle/clock_sync.hpp"

#include <algorithm>
#include <stdexcept>

namespace netpen::vehicle {

ClockSync::ClockSync(double window_s, double max_rtt_s) : window_(from_seconds(window_s)), max_rtt_(from_seconds(max_rtt_s)) {
  if (!(window_s > 0) || !(max_rtt_s > 0)) throw std::invalid_argument("ClockSync: window_s and max_rtt_s must be > 0");
}

std::int64_t ClockSync::make_request(Time now) {
  // ts1 must be unique per request: a request in the same nanosecond as the previous one is moved on.
  std::int64_t ts1 = now;
  if (!pending_.empty() && ts1 <= pending_.back()) ts1 = pending_.back() + 1;
  pending_.push_back(ts1);
  if (pending_.size() > kMaxPending) pending_.pop_front();
  ++stats_.requests;
  return ts1;
}

bool ClockSync::on_answer(std::int64_t tc1, std::int64_t ts1, Time now) {
  const auto it = std::find(pending_.begin(), pending_.end(), ts1);
  if (it == pending_.end()) {
    ++stats_.rejected_unknown;
    return false;
  }
  pending_.erase(it);
  if (tc1 <= 0) {
    ++stats_.rejected_invalid;
    return false;
  }
  const std::int64_t rtt = now - ts1;
  if (rtt < 0 || rtt > max_rtt_) {
    ++stats_.rejected_rtt;
    return false;
  }
  // offset = tc1 - (ts1 + now) / 2, in a form that cannot overflow for any int64 times in range.
  const std::int64_t offset = tc1 - ts1 - rtt / 2;
  window_samples_.push_back(Sample{now, offset, rtt});
  ++stats_.answers;
  refresh(now);
  return true;
}

void ClockSync::refresh(Time now) {
  while (!window_samples_.empty() && window_samples_.front().received < now - window_) window_samples_.pop_front();
  if (window_samples_.empty()) return;  // keep the last estimate until a new answer comes
  best_ = *std::min_element(window_samples_.begin(), window_samples_.end(),
                            [](const Sample& a, const Sample& b) { return a.rtt < b.rtt; });
}

}  // namespace netpen::vehicle
