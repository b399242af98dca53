// bag::ApproximateSync against sets worked by hand from ROS' ApproximateTime rules, and the policy's
// invariants on random streams. tests/tagslam checks it against TagSLAM's own output (test_22): the
// sets' stamps are exactly the poses of TagSLAM's reference trajectory.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "netpen/bag/approximate_sync.hpp"

namespace netpen::bag {
namespace {

struct Msg {
  int stream;
  Time stamp;
};

// Feeds the messages in stamp order (ties by stream); ids are indices into `msgs`.
std::vector<ApproximateSync::Set> run(std::vector<Msg> msgs, int streams, ApproximateSyncParams p = {}) {
  std::stable_sort(msgs.begin(), msgs.end(), [](const Msg& a, const Msg& b) {
    return a.stamp != b.stamp ? a.stamp < b.stamp : a.stream < b.stream;
  });
  ApproximateSync sync(streams, p);
  std::vector<ApproximateSync::Set> out;
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    for (auto& s : sync.add(msgs[i].stream, msgs[i].stamp, i)) out.push_back(std::move(s));
  }
  return out;
}

std::vector<std::vector<Time>> stamps(const std::vector<ApproximateSync::Set>& sets) {
  std::vector<std::vector<Time>> v;
  for (const auto& s : sets) v.push_back(s.stamps);
  return v;
}

TEST(ApproximateSync, EqualRatesPairNeighboursAndHoldTheLastSet) {
  std::vector<Msg> m;
  for (Time t = 0; t <= 40; t += 10) {
    m.push_back({0, t});
    m.push_back({1, t + 2});
  }
  // (40, 42) is not yet proven: a later message of stream 0 could still pair better with 42.
  EXPECT_EQ(stamps(run(m, 2)), (std::vector<std::vector<Time>>{{0, 2}, {10, 12}, {20, 22}, {30, 32}}));
}

TEST(ApproximateSync, TheSlowStreamSetsTheRateAndTakesTheNearestOfTheFastOne) {
  std::vector<Msg> m;
  for (Time t = 0; t <= 30; t += 5) m.push_back({0, t});
  for (Time t : {9, 21, 31}) m.push_back({1, t});
  // B9 takes A10 (1 apart) over A5 (4); B21 takes A20; A0, A5, A15 are dropped; (A30, B31) is pending.
  EXPECT_EQ(stamps(run(m, 2)), (std::vector<std::vector<Time>>{{10, 9}, {20, 21}}));
}

TEST(ApproximateSync, AFullQueueDropsItsOldestMessage) {
  std::vector<Msg> m;
  for (Time t = 0; t < 10; ++t) m.push_back({0, t});
  m.push_back({1, 100});
  m.push_back({0, 200});
  ApproximateSyncParams p;
  p.queue_size = 2;
  std::sort(m.begin(), m.end(), [](const Msg& a, const Msg& b) { return a.stamp < b.stamp; });
  ApproximateSync sync(2, p);
  std::vector<ApproximateSync::Set> out;
  for (std::size_t i = 0; i < m.size(); ++i) {
    for (auto& s : sync.add(m[i].stream, m[i].stamp, i)) out.push_back(std::move(s));
  }
  EXPECT_EQ(sync.dropped_by_queue(), 8u);  // stream 0 held at most 2 of its first 10
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].stamps, (std::vector<Time>{9, 100}));  // the newest kept, nearest B100
}

TEST(ApproximateSync, MaxIntervalSkipsWideSets) {
  ApproximateSyncParams p;
  p.max_interval = 5;
  const auto out = run({{0, 0}, {1, 50}, {0, 52}, {1, 60}, {0, 61}, {1, 70}}, 2, p);
  for (const auto& s : out) EXPECT_LE(std::abs(s.stamps[0] - s.stamps[1]), 5);
  EXPECT_EQ(stamps(out).front(), (std::vector<Time>{52, 50}));
}

TEST(ApproximateSync, RandomStreamsKeepThePolicysInvariants) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 3;
    std::vector<Msg> m;
    for (int s = 0; s < n; ++s) {
      const double period = std::uniform_real_distribution<double>(5, 40)(rng);
      std::uniform_real_distribution<double> jitter(-0.3 * period, 0.3 * period);
      for (double t = std::uniform_real_distribution<double>(0, period)(rng); t < 2000; t += period) {
        if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.1) continue;  // a lost message
        m.push_back({s, static_cast<Time>(t + jitter(rng))});
      }
    }
    ApproximateSyncParams p;
    p.age_penalty = trial % 2 ? 0.1 : 0.0;
    std::stable_sort(m.begin(), m.end(), [](const Msg& a, const Msg& b) {
      return a.stamp != b.stamp ? a.stamp < b.stamp : a.stream < b.stream;
    });
    const auto sets = run(m, n, p);  // ids: positions in m, which is in arrival order already
    ASSERT_FALSE(sets.empty());
    // Sets come out in time order: each set's earliest stamp after the previous set's.
    for (std::size_t i = 1; i < sets.size(); ++i) {
      EXPECT_GE(*std::min_element(sets[i].stamps.begin(), sets[i].stamps.end()),
                *std::min_element(sets[i - 1].stamps.begin(), sets[i - 1].stamps.end()));
    }
    std::set<std::size_t> used;
    std::vector<long> last(static_cast<std::size_t>(n), -1);  // the last id taken of each stream
    for (const auto& s : sets) {
      ASSERT_EQ(s.ids.size(), static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        const std::size_t id = s.ids[static_cast<std::size_t>(k)];
        ASSERT_LT(id, m.size());
        EXPECT_EQ(m[id].stream, k);                       // one message per stream, in its slot
        EXPECT_EQ(m[id].stamp, s.stamps[static_cast<std::size_t>(k)]);
        EXPECT_TRUE(used.insert(id).second);              // each message in at most one set
        EXPECT_GT(static_cast<long>(id), last[static_cast<std::size_t>(k)]);  // sets do not cross
        last[static_cast<std::size_t>(k)] = static_cast<long>(id);
      }
    }
  }
}

TEST(ApproximateSync, RejectsBadArguments) {
  EXPECT_THROW(ApproximateSync(1), std::invalid_argument);
  ApproximateSyncParams p;
  p.queue_size = 0;
  EXPECT_THROW(ApproximateSync(2, p), std::invalid_argument);
  ApproximateSync s(2);
  EXPECT_THROW(s.add(2, 0, 0), std::out_of_range);
  EXPECT_THROW(s.add(-1, 0, 0), std::out_of_range);
}

}  // namespace
}  // namespace netpen::bag
