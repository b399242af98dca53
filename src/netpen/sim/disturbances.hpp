#pragma once
// Slow disturbances besides the current:
//  - Tether drag: a horizontal force in W that is a mean plus a first-order Gauss-Markov deviation per
//    axis (stationary stddev, time constant; exact discretisation as in ocean_current.hpp), applied at
//    an attachment point on the body, so it also yields a moment. Returned as a body wrench.
//  - Tank slosh: a weak oscillating current v = amplitude sin(2 pi t / period + phase) along a
//    horizontal direction, added to the ocean current by the runner.
// Seeded; time advances only through step().
#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::sim {

struct TetherParams {
  bool enabled = false;
  Eigen::Vector2d mean_force_W_N = Eigen::Vector2d::Zero();  // horizontal NED x, y
  double stddev_N = 0.0;                                      // per horizontal axis, stationary
  double time_constant_s = 30.0;
  Eigen::Vector3d attach_B_m = Eigen::Vector3d(-0.2, 0.0, 0.0);  // tether penetrator at the rear
};

struct SloshParams {
  bool enabled = false;
  double amplitude_m_s = 0.0;
  double period_s = 10.0;
  double direction_deg = 0.0;  // flow axis, clockwise from north
  double phase_deg = 0.0;
};

struct DisturbanceParams {
  TetherParams tether;
  SloshParams slosh;
};

// `disturbances:` map with optional `tether: {enabled, mean_force_N: [x, y], stddev_N, time_constant_s,
// attach_m: [x, y, z]}` and `slosh: {enabled, amplitude_m_s, period_s, direction_deg, phase_deg}`.
DisturbanceParams parse_disturbance_params(const io::YamlNode& node);

class Disturbances {
 public:
  Disturbances(const DisturbanceParams& params, std::uint64_t seed);

  void step(double dt_s);
  Time time() const { return t_; }
  Eigen::Vector3d tether_force_W_N() const;
  // The tether force and its moment about the body origin, in B, for attitude R_WB.
  Vector6d tether_wrench_B(const Eigen::Matrix3d& R_WB) const;
  Eigen::Vector3d slosh_current_W_m_s() const;

 private:
  DisturbanceParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector2d tether_dev_N_ = Eigen::Vector2d::Zero();
  Time t_ = 0;
};

}  // namespace netpen::sim
