#pragma once
// Order statistics for campaign tables: percentiles by one stated definition, a fixed-width histogram
// and the empirical CDF. Plain functions of their inputs.
#include <cstddef>
#include <utility>
#include <vector>

namespace netpen::campaign {

// The p-quantile (0 <= p <= 1) of `values` by linear interpolation between order statistics:
// Hyndman & Fan (1996) type 7, the default of R's quantile() and numpy's "linear" method. With the
// values sorted, x_(1) <= ... <= x_(n), h = (n - 1) p, and
//   Q(p) = x_(floor h + 1) + (h - floor h) (x_(floor h + 2) - x_(floor h + 1)).
// So Q(0) = min, Q(1) = max, and Q(0.5) is the usual median. NaN for no values; throws
// std::invalid_argument for p outside [0, 1] or a non-finite value.
double percentile(std::vector<double> values, double p);

// Several quantiles of one sample, sorted once.
struct Quantiles {
  std::size_t n = 0;
  double min = 0, p5 = 0, p50 = 0, p95 = 0, p99 = 0, max = 0;  // NaN when n == 0
};
Quantiles quantiles(std::vector<double> values);

// Counts of `values` in `bins` equal-width bins spanning [lo, hi] (the last bin closed). Values outside
// are not counted. Returns (bin centre, count) pairs. Throws std::invalid_argument for bins < 1 or
// hi <= lo.
std::vector<std::pair<double, std::size_t>> histogram(const std::vector<double>& values, double lo, double hi,
                                                      int bins);

// The empirical CDF as (x_(i), i / n) points, i = 1..n, in ascending x.
std::vector<std::pair<double, double>> ecdf(std::vector<double> values);

}  // namespace netpen::campaign
