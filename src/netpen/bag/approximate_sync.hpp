#pragma once
// Approximate time synchronisation of N message streams: the policy of ROS message_filters'
// ApproximateTime synchronizer (http://wiki.ros.org/message_filters/ApproximateTime), which TagSLAM's
// `use_approximate_sync` runs over its bag through flex_sync::ApproximateSync, the same algorithm.
//
// Messages are fed in arrival order (a bag's log-time order), each with its header stamp. Whenever a
// set (one message per stream) is proven to be the best available around its pivot, it is returned;
// messages between sets that no set took are dropped. Contract, as ROS documents it:
//   - every message is in at most one set; sets do not cross (each stream's messages in set k precede
//     its messages in set k+1) and come out in stamp order;
//   - a set is the best (smallest spread, latest - earliest stamp, with the age penalty weighing the
//     later end) of the candidate sets containing its pivot, the latest queue head when its search
//     began; a set is returned once no message still to come could make a better one;
//   - a stream whose queue (pending + candidate-scan messages) exceeds queue_size drops its oldest.
// The last set is returned only once later messages prove it optimal: like ROS, nothing is flushed at
// the end of the input.
//
// A plain class: no I/O, no clock.
#include <cstddef>
#include <deque>
#include <limits>
#include <vector>

#include "netpen/core/time.hpp"

namespace netpen::bag {

struct ApproximateSyncParams {
  std::size_t queue_size = 100;  // per stream (TagSLAM's sync_queue_size; ROS has no default)
  double age_penalty = 0.1;      // ROS' and flex_sync's default
  Time max_interval = std::numeric_limits<Time>::max();  // a candidate set spanning more is skipped
};

class ApproximateSync {
 public:
  // One synchronised set: the caller's id of the chosen message of each stream, and its stamp.
  struct Set {
    std::vector<std::size_t> ids;
    std::vector<Time> stamps;
  };

  // streams >= 2 (throws std::invalid_argument otherwise, or for queue_size 0 or a negative penalty).
  ApproximateSync(int streams, ApproximateSyncParams params = {});

  // Message `id` of stream `s` (0..streams-1) with header stamp `stamp`, in arrival order. Returns the
  // sets this message completes, oldest first (usually none or one). Throws std::out_of_range for a bad s.
  std::vector<Set> add(int s, Time stamp, std::size_t id);

  std::size_t dropped_by_queue() const { return dropped_by_queue_; }  // oldest messages of full queues
  int streams() const { return static_cast<int>(q_.size()); }

 private:
  struct Msg {
    Time stamp;
    std::size_t id;
  };
  void process(std::vector<Set>& out);
  void publish(std::vector<Set>& out);
  void recover_all();
  void move_front_to_past(int s);
  void delete_front(int s);
  void bounds(bool virtual_times, int* start, Time* t_start, int* end, Time* t_end) const;
  bool better(Time start, Time end) const;  // would a set [start, end] beat the candidate?

  ApproximateSyncParams p_;
  std::vector<std::deque<Msg>> q_;     // pending, oldest first
  std::vector<std::vector<Msg>> past_; // scanned past the candidate, oldest first
  std::vector<bool> dropped_;          // the stream dropped a message since it last was not the end
  int non_empty_ = 0;
  std::vector<Msg> candidate_;
  int pivot_ = -1;
  Time pivot_time_ = 0, cand_start_ = 0, cand_end_ = 0;
  std::size_t dropped_by_queue_ = 0;
};

}  // namespace netpen::bag
