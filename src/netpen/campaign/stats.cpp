#include "netpen/campaign/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace netpen::campaign {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_finite(const std::vector<double>& values) {
  for (double v : values) {
    if (!std::isfinite(v)) throw std::invalid_argument("percentile: non-finite value " + std::to_string(v));
  }
}

// Type 7 on an already sorted, non-empty sample.
double sorted_percentile(const std::vector<double>& x, double p) {
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("percentile: p must be in [0, 1], got " + std::to_string(p));
  if (x.empty()) return kNaN;
  const double h = static_cast<double>(x.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= x.size()) return x.back();
  return x[lo] + (h - static_cast<double>(lo)) * (x[lo + 1] - x[lo]);
}

}  // namespace

double percentile(std::vector<double> values, double p) {
  check_finite(values);
  std::sort(values.begin(), values.end());
  return sorted_percentile(values, p);
}

Quantiles quantiles(std::vector<double> values) {
  check_finite(values);
  std::sort(values.begin(), values.end());
  Quantiles q;
  q.n = values.size();
  q.min = sorted_percentile(values, 0.0);
  q.p5 = sorted_percentile(values, 0.05);
  q.p50 = sorted_percentile(values, 0.5);
  q.p95 = sorted_percentile(values, 0.95);
  q.p99 = sorted_percentile(values, 0.99);
  q.max = sorted_percentile(values, 1.0);
  return q;
}

std::vector<std::pair<double, std::size_t>> histogram(const std::vector<double>& values, double lo, double hi,
                                                      int bins) {
  if (bins < 1) throw std::invalid_argument("histogram: bins must be >= 1");
  if (!(hi > lo)) throw std::invalid_argument("histogram: the range must have hi > lo");
  const double width = (hi - lo) / bins;
  std::vector<std::pair<double, std::size_t>> out;
  out.reserve(static_cast<std::size_t>(bins));
  for (int i = 0; i < bins; ++i) out.emplace_back(lo + (i + 0.5) * width, 0);
  for (double v : values) {
    if (!(v >= lo && v <= hi)) continue;
    const int i = std::min(bins - 1, static_cast<int>((v - lo) / width));
    ++out[static_cast<std::size_t>(i)].second;
  }
  return out;
}

std::vector<std::pair<double, double>> ecdf(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  std::vector<std::pair<double, double>> out;
  out.reserve(values.size());
  const double n = static_cast<double>(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) out.emplace_back(values[i], static_cast<double>(i + 1) / n);
  return out;
}

}  // namespace netpen::campaign
