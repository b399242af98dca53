#pragma once
// Filter-consistency statistics: the chi-square bounds that an average NEES must lie in
// (Bar-Shalom, Li, Kirubarajan, "Estimation with Applications to Tracking and Navigation",
// sec. 5.4.2). With M independent runs of a consistent filter, M times the average NEES of an
// n-dimensional error is chi-square with M*n degrees of freedom.
//
// No Boost.Math on the target, so the quantiles use the Wilson-Hilferty cube-root normal
// approximation: from ~20 dof up its CDF error is below 1e-3 (the bounds used here have 60 dof
// and more). At 3 dof the upper 97.5 % quantile is within 1 %, but the lower 2.5 % one is 16 %
// low (0.181 against 0.216), so do not use it for a single run.

namespace netpen::estimation {

// Standard normal quantile Phi^-1(p), 0 < p < 1 (Acklam's rational approximation refined by one
// Halley step on std::erfc: ~1e-15 relative). Returns NaN outside (0, 1).
double normal_quantile(double p);

// Chi-square quantile for `dof` > 0 degrees of freedom (Wilson-Hilferty). NaN for a bad argument.
double chi_square_quantile(double p, double dof);

struct NeesBounds {
  double lower = 0.0, upper = 0.0;  // on the average NEES (already divided by runs)
  double dof = 0.0;                 // of the chi-square of the sum: runs * state_dim
};

// Two-sided `confidence` (e.g. 0.95) bounds on the average NEES of a `state_dim`-dimensional
// error over `runs` independent runs.
NeesBounds average_nees_bounds(int state_dim, int runs, double confidence = 0.95);

}  // namespace netpen::estimation
