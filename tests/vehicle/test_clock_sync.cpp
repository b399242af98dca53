#include <gtest/gtest.h>

#include <random>

#include "netpen/vehicle/clock_sync.hpp"

using namespace netpen;
using namespace netpen::vehicle;

// A simulated clock pair: vehicle = (1 + drift) companion + offset0, legs with random queueing delay.
TEST(ClockSync, RecoversTheOffsetWithinHalfTheBestRoundTripUnderJitterAndDrift) {
  std::mt19937 rng(7);
  std::exponential_distribution<double> queue(1.0 / 4e-3);  // mean 4 ms of queueing per leg
  const double drift = 20e-6;                               // 20 ppm
  const std::int64_t offset0 = 123'456'789'000LL;           // the vehicle booted long before
  const auto vehicle_at = [&](double companion_s) {
    return static_cast<std::int64_t>(std::llround(companion_s * 1e9 * (1 + drift))) + offset0;
  };
  ClockSync sync(20.0, 0.5);
  int checked = 0;
  for (int k = 0; k < 600; ++k) {
    const double t0 = 1.0 + k * 0.5;
    const double up = 1e-3 + queue(rng), down = 1e-3 + queue(rng);
    const std::int64_t ts1 = sync.make_request(from_seconds(t0));
    const std::int64_t tc1 = vehicle_at(t0 + up);
    ASSERT_TRUE(sync.on_answer(tc1, ts1, from_seconds(t0 + up + down)));
    // The truth at the newest time: offset(t) = vehicle(t) - t.
    const double now_s = t0 + up + down;
    const double true_offset = static_cast<double>(vehicle_at(now_s)) - now_s * 1e9;
    const double err = std::abs(static_cast<double>(sync.offset_ns()) - true_offset);
    // Half the RTT bounds the error at the answer's time; the drift since (at most window_s) adds.
    const double bound = static_cast<double>(sync.uncertainty_ns()) + drift * 20.0 * 1e9 + 2;
    EXPECT_LE(err, bound) << k;
    if (k > 40) {
      // Half the best of ~40 round trips (2 ms of wire + two Exp(4 ms) queues): near the 1 ms floor.
      EXPECT_LT(sync.uncertainty_ns(), 3'000'000);
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
  // The mapping inverts: a vehicle stamp of "now" maps back to now within the uncertainty + drift.
  const Time now = from_seconds(301.0);
  EXPECT_NEAR(static_cast<double>(sync.to_companion(vehicle_at(301.0))), static_cast<double>(now),
              static_cast<double>(sync.uncertainty_ns()) + drift * 20e9 + 2);
}

TEST(ClockSync, RejectsUnknownSlowAndInvalidAnswers) {
  ClockSync sync(10.0, 0.1);
  EXPECT_FALSE(sync.synced());
  EXPECT_FALSE(sync.on_answer(5, 42, 100));  // never asked
  const std::int64_t a = sync.make_request(from_seconds(1.0));
  EXPECT_FALSE(sync.on_answer(5'000'000'000, a, from_seconds(1.2)));  // 200 ms > max_rtt
  const std::int64_t b = sync.make_request(from_seconds(2.0));
  EXPECT_FALSE(sync.on_answer(0, b, from_seconds(2.01)));
  const std::int64_t c = sync.make_request(from_seconds(3.0));
  EXPECT_FALSE(sync.on_answer(7, c, from_seconds(2.9)));  // negative round trip
  EXPECT_EQ(sync.stats().rejected_unknown, 1u);
  EXPECT_EQ(sync.stats().rejected_rtt, 2u);  // too slow, and negative
  EXPECT_EQ(sync.stats().rejected_invalid, 1u);
  EXPECT_FALSE(sync.synced());
  // Two requests in the same nanosecond get distinct ts1.
  const std::int64_t d = sync.make_request(from_seconds(4.0));
  const std::int64_t e = sync.make_request(from_seconds(4.0));
  EXPECT_NE(d, e);
  EXPECT_TRUE(sync.on_answer(10'000'000'000, e, from_seconds(4.002)));
  EXPECT_EQ(sync.offset_ns(), 10'000'000'000 - from_seconds(4.0) - 1 - (from_seconds(4.002) - from_seconds(4.0) - 1) / 2);
  EXPECT_EQ(sync.uncertainty_ns(), (from_seconds(4.002) - from_seconds(4.0) - 1) / 2);
}
