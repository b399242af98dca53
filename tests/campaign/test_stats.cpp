// Percentiles (Hyndman & Fan type 7) against values computed by hand from the definition, and the
// histogram and ECDF against counts made by hand.
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "netpen/campaign/stats.hpp"

namespace netpen::campaign {
namespace {

TEST(Percentile, Type7OnFourValues) {
  // x = 1 2 3 4 (given unsorted). h = 3 p.
  const std::vector<double> x{4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(percentile(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(x, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(percentile(x, 0.5), 2.5);    // h = 1.5: 2 + 0.5 (3 - 2)
  EXPECT_DOUBLE_EQ(percentile(x, 0.95), 3.85);  // h = 2.85: 3 + 0.85 (4 - 3)
  EXPECT_DOUBLE_EQ(percentile(x, 0.25), 1.75);  // h = 0.75: 1 + 0.75 (2 - 1)
}

TEST(Percentile, Type7OnUnevenGaps) {
  // x = 15 20 35 40 50; h = 4 p.
  const std::vector<double> x{50, 15, 40, 20, 35};
  EXPECT_DOUBLE_EQ(percentile(x, 0.4), 29.0);    // h = 1.6: 20 + 0.6 (35 - 20)
  EXPECT_DOUBLE_EQ(percentile(x, 0.5), 35.0);    // h = 2: the middle value exactly
  EXPECT_DOUBLE_EQ(percentile(x, 0.05), 16.0);   // h = 0.2: 15 + 0.2 (20 - 15)
  EXPECT_DOUBLE_EQ(percentile(x, 0.99), 49.6);   // h = 3.96: 40 + 0.96 (50 - 40)
}

TEST(Percentile, OneValueEmptyAndBadInput) {
  EXPECT_DOUBLE_EQ(percentile({7.5}, 0.3), 7.5);
  EXPECT_TRUE(std::isnan(percentile({}, 0.5)));
  EXPECT_THROW(percentile({1, 2}, 1.5), std::invalid_argument);
  EXPECT_THROW(percentile({1, 2}, -0.1), std::invalid_argument);
  EXPECT_THROW(percentile({1, NAN}, 0.5), std::invalid_argument);
}

TEST(Quantiles, AgreeWithPercentileOnEveryField) {
  std::vector<double> x;
  for (int i = 0; i < 37; ++i) x.push_back(std::sin(1.7 * i) * 10.0 + 0.1 * i);
  const Quantiles q = quantiles(x);
  EXPECT_EQ(q.n, 37u);
  EXPECT_DOUBLE_EQ(q.min, percentile(x, 0.0));
  EXPECT_DOUBLE_EQ(q.p5, percentile(x, 0.05));
  EXPECT_DOUBLE_EQ(q.p50, percentile(x, 0.5));
  EXPECT_DOUBLE_EQ(q.p95, percentile(x, 0.95));
  EXPECT_DOUBLE_EQ(q.p99, percentile(x, 0.99));
  EXPECT_DOUBLE_EQ(q.max, percentile(x, 1.0));
  EXPECT_LE(q.min, q.p5);
  EXPECT_LE(q.p95, q.p99);
  const Quantiles e = quantiles({});
  EXPECT_EQ(e.n, 0u);
  EXPECT_TRUE(std::isnan(e.p50));
}

TEST(Histogram, CountsEachValueOnceWithTheTopEdgeInTheLastBin) {
  // Bins of width 0.25 over [0, 1]: [0, .25) [.25, .5) [.5, .75) [.75, 1].
  const auto h = histogram({0.0, 0.1, 0.25, 0.6, 0.99, 1.0, 1.2, -0.1}, 0.0, 1.0, 4);
  ASSERT_EQ(h.size(), 4u);
  EXPECT_DOUBLE_EQ(h[0].first, 0.125);
  EXPECT_DOUBLE_EQ(h[3].first, 0.875);
  EXPECT_EQ(h[0].second, 2u);  // 0.0, 0.1
  EXPECT_EQ(h[1].second, 1u);  // 0.25
  EXPECT_EQ(h[2].second, 1u);  // 0.6
  EXPECT_EQ(h[3].second, 2u);  // 0.99, 1.0; 1.2 and -0.1 are outside
  EXPECT_THROW(histogram({1.0}, 1.0, 1.0, 4), std::invalid_argument);
  EXPECT_THROW(histogram({1.0}, 0.0, 1.0, 0), std::invalid_argument);
}

TEST(Ecdf, StepsOfOneOverN) {
  const auto e = ecdf({3.0, 1.0, 2.0, 2.0});
  ASSERT_EQ(e.size(), 4u);
  EXPECT_DOUBLE_EQ(e[0].first, 1.0);
  EXPECT_DOUBLE_EQ(e[0].second, 0.25);
  EXPECT_DOUBLE_EQ(e[2].first, 2.0);
  EXPECT_DOUBLE_EQ(e[2].second, 0.75);
  EXPECT_DOUBLE_EQ(e[3].first, 3.0);
  EXPECT_DOUBLE_EQ(e[3].second, 1.0);
}

}  // namespace
}  // namespace netpen::campaign
