// The chi-square bounds used for NEES, against independent references: the exact normal CDF
// (std::erfc), the exact chi-square CDF for even dof (a finite Poisson sum), and published table
// quantiles.
#include <gtest/gtest.h>

#include <cmath>

#include "netpen/estimation/consistency.hpp"

namespace netpen::estimation {
namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// P(X <= x) for X ~ chi-square with 2m dof: 1 - exp(-x/2) sum_{j<m} (x/2)^j / j!.
double chi_square_cdf_even(double x, int dof) {
  const double h = 0.5 * x;
  double term = 1.0, sum = 0.0;
  for (int j = 0; j < dof / 2; ++j) {
    sum += term;
    term *= h / (j + 1);
  }
  return 1.0 - std::exp(-h) * sum;
}

TEST(Consistency, NormalQuantileInvertsTheExactCdf) {
  for (double p : {1e-6, 0.001, 0.01, 0.02425, 0.025, 0.1, 0.3, 0.5, 0.7, 0.9, 0.975, 0.99, 0.999, 1 - 1e-6}) {
    EXPECT_NEAR(normal_cdf(normal_quantile(p)), p, 1e-12 * std::max(1.0, p / (1 - p))) << p;
  }
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-12);
  EXPECT_DOUBLE_EQ(normal_quantile(0.5), 0.0);
  EXPECT_TRUE(std::isnan(normal_quantile(0.0)));
  EXPECT_TRUE(std::isnan(normal_quantile(1.0)));
  EXPECT_TRUE(std::isnan(normal_quantile(std::nan(""))));
}

TEST(Consistency, WilsonHilfertyMatchesTheExactChiSquareCdf) {
  // From 20 dof up the approximation's CDF error is well below 1e-3; at 60 dof (the NEES test's
  // 3 x 20 seeds) the two-sided 95 % bounds are those of the tables (40.48, 83.30).
  for (int dof : {20, 60, 120, 300}) {
    for (double p : {0.005, 0.025, 0.5, 0.975, 0.995}) {
      EXPECT_NEAR(chi_square_cdf_even(chi_square_quantile(p, dof), dof), p, 1e-3) << dof << " " << p;
    }
  }
  EXPECT_NEAR(chi_square_quantile(0.025, 60), 40.482, 0.02);
  EXPECT_NEAR(chi_square_quantile(0.975, 60), 83.298, 0.02);
  // Small dof: the upper tail stays within ~1 % (table: 9.348 for 3 dof), the lower one does not
  // (0.181 against 0.2158): per-instant bounds of a single run must not use it.
  EXPECT_NEAR(chi_square_quantile(0.975, 3), 9.348, 0.01 * 9.348);
  EXPECT_LT(chi_square_quantile(0.025, 3), 0.2158);
  EXPECT_TRUE(std::isnan(chi_square_quantile(0.5, 0)));
  EXPECT_TRUE(std::isnan(chi_square_quantile(1.5, 3)));
}

TEST(Consistency, AverageNeesBoundsScaleWithRuns) {
  const NeesBounds b = average_nees_bounds(3, 20, 0.95);
  EXPECT_DOUBLE_EQ(b.dof, 60.0);
  EXPECT_NEAR(b.lower, 40.482 / 20, 1e-3);
  EXPECT_NEAR(b.upper, 83.298 / 20, 1e-3);
  // More runs: tighter around the dimension.
  const NeesBounds c = average_nees_bounds(3, 200, 0.95);
  EXPECT_GT(c.lower, b.lower);
  EXPECT_LT(c.upper, b.upper);
  EXPECT_LT(c.lower, 3.0);
  EXPECT_GT(c.upper, 3.0);
}

}  // namespace
}  // namespace netpen::estimation
