#pragma once
#include <cmath>
#include <numbers>

namespace netpen {

inline constexpr double kPi = std::numbers::pi;

inline constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
inline constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

// Wraps an angle to [-pi, pi).
inline double wrap_pi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

// Smallest signed difference a - b, in [-pi, pi).
inline double angle_diff(double a, double b) { return wrap_pi(a - b); }

}  // namespace netpen
