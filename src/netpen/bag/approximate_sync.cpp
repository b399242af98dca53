#include "netpen/bag/approximate_sync.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace netpen::bag {

ApproximateSync::ApproximateSync(int streams, ApproximateSyncParams params) : p_(params) {
  if (streams < 2) throw std::invalid_argument("ApproximateSync: needs at least 2 streams, got " + std::to_string(streams));
  if (p_.queue_size == 0) throw std::invalid_argument("ApproximateSync: queue_size must be at least 1");
  if (!(p_.age_penalty >= 0)) throw std::invalid_argument("ApproximateSync: age_penalty must be >= 0");
  if (p_.max_interval < 0) throw std::invalid_argument("ApproximateSync: max_interval must be >= 0");
  q_.resize(static_cast<std::size_t>(streams));
  past_.resize(q_.size());
  dropped_.assign(q_.size(), false);
  candidate_.resize(q_.size());
}

std::vector<ApproximateSync::Set> ApproximateSync::add(int s, Time stamp, std::size_t id) {
  if (s < 0 || s >= streams()) throw std::out_of_range("ApproximateSync::add: no stream " + std::to_string(s));
  std::vector<Set> out;
  const auto k = static_cast<std::size_t>(s);
  q_[k].push_back({stamp, id});
  if (q_[k].size() == 1) {
    ++non_empty_;
    if (non_empty_ == streams()) process(out);
  }
  if (q_[k].size() + past_[k].size() > p_.queue_size) {
    // The stream is over its queue: abandon any candidate scan, drop the stream's oldest message.
    recover_all();
    q_[k].pop_front();  // non-empty: it held more than queue_size >= 1 messages
    if (q_[k].empty()) --non_empty_;
    dropped_[k] = true;
    ++dropped_by_queue_;
    if (pivot_ >= 0) {
      pivot_ = -1;
      process(out);
    }
  }
  return out;
}

void ApproximateSync::recover_all() {
  non_empty_ = 0;
  for (std::size_t i = 0; i < q_.size(); ++i) {
    for (auto it = past_[i].rbegin(); it != past_[i].rend(); ++it) q_[i].push_front(*it);
    past_[i].clear();
    if (!q_[i].empty()) ++non_empty_;
  }
}

void ApproximateSync::move_front_to_past(int s) {
  auto& q = q_[static_cast<std::size_t>(s)];
  past_[static_cast<std::size_t>(s)].push_back(q.front());
  q.pop_front();
  if (q.empty()) --non_empty_;
}

void ApproximateSync::delete_front(int s) {
  auto& q = q_[static_cast<std::size_t>(s)];
  q.pop_front();
  if (q.empty()) --non_empty_;
}

// The earliest and the latest head of the queues (ties: the lowest stream, as flex_sync; ROS'
// message_filters takes the highest for the latest). With virtual_times, an empty queue stands for the
// earliest message it could still receive: not before the pivot (nor before its last scanned message).
void ApproximateSync::bounds(bool virtual_times, int* start, Time* t_start, int* end, Time* t_end) const {
  *start = *end = -1;
  for (std::size_t i = 0; i < q_.size(); ++i) {
    Time t;
    if (!q_[i].empty()) {
      t = q_[i].front().stamp;
    } else {
      t = virtual_times && !past_[i].empty() ? std::max(past_[i].back().stamp, pivot_time_) : pivot_time_;
    }
    if (*start < 0 || t < *t_start) {
      *start = static_cast<int>(i);
      *t_start = t;
    }
    if (*end < 0 || t > *t_end) {
      *end = static_cast<int>(i);
      *t_end = t;
    }
  }
}

bool ApproximateSync::better(Time start, Time end) const {
  return static_cast<double>(end - cand_end_) * (1.0 + p_.age_penalty) < static_cast<double>(start - cand_start_);
}

void ApproximateSync::publish(std::vector<Set>& out) {
  Set set;
  for (const Msg& m : candidate_) {
    set.ids.push_back(m.id);
    set.stamps.push_back(m.stamp);
  }
  out.push_back(std::move(set));
  pivot_ = -1;
  // The candidate's messages are the oldest of each stream once the scanned ones are back: drop them.
  recover_all();
  non_empty_ = 0;
  for (auto& q : q_) {
    q.pop_front();
    if (!q.empty()) ++non_empty_;
  }
}

void ApproximateSync::process(std::vector<Set>& out) {
  const int n = streams();
  // Any future set must contain [pivot_time, t_end]: nothing later can beat the candidate.
  auto proven = [&](Time t_end) {
    return static_cast<double>(t_end - cand_end_) * (1.0 + p_.age_penalty) >=
           static_cast<double>(pivot_time_ - cand_start_);
  };
  while (non_empty_ == n) {
    int start = -1, end = -1;
    Time t_start = 0, t_end = 0;
    bounds(false, &start, &t_start, &end, &t_end);
    for (int i = 0; i < n; ++i) {
      if (i != end) dropped_[static_cast<std::size_t>(i)] = false;
    }
    if (pivot_ < 0) {
      if (t_end - t_start > p_.max_interval || dropped_[static_cast<std::size_t>(end)]) {
        delete_front(start);
        continue;
      }
      for (std::size_t i = 0; i < q_.size(); ++i) {
        candidate_[i] = q_[i].front();
        past_[i].clear();
      }
      cand_start_ = t_start;
      cand_end_ = t_end;
      pivot_ = end;
      pivot_time_ = t_end;
      move_front_to_past(start);
    } else {
      if (better(t_start, t_end)) {
        for (std::size_t i = 0; i < q_.size(); ++i) {
          candidate_[i] = q_[i].front();
          past_[i].clear();
        }
        cand_start_ = t_start;
        cand_end_ = t_end;
      }
      move_front_to_past(start);
    }
    if (start == pivot_ || proven(t_end)) {
      publish(out);
    } else if (non_empty_ < n) {
      // Some queue ran dry: try to prove optimality with the earliest messages the empty queues could
      // still deliver; undo the scan if an optimistic set would beat the candidate.
      std::vector<int> moves(static_cast<std::size_t>(n), 0);
      for (;;) {
        int vs = -1, ve = -1;
        Time tvs = 0, tve = 0;
        bounds(true, &vs, &tvs, &ve, &tve);
        if (proven(tve)) {
          publish(out);
          break;
        }
        if (better(tvs, tve)) {
          for (std::size_t i = 0; i < q_.size(); ++i) {
            for (int m = 0; m < moves[i]; ++m) {
              q_[i].push_front(past_[i].back());
              past_[i].pop_back();
            }
          }
          non_empty_ = 0;
          for (const auto& q : q_) non_empty_ += q.empty() ? 0 : 1;
          break;
        }
        // vs has a message before the pivot (an empty queue's virtual time is not): scan past it.
        move_front_to_past(vs);
        ++moves[static_cast<std::size_t>(vs)];
      }
    }
  }
}

}  // namespace netpen::bag
