#include "netpen/sim/ocean_current.hpp"

#include <cmath>
#include <stdexcept>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::sim {

OceanCurrentParams parse_ocean_current_params(const io::YamlNode& node) {
  OceanCurrentParams p;
  p.mean_speed_m_s = node.get_double("mean_speed_m_s", io::Range::closed(0.0, 5.0));
  p.mean_direction_deg = node.get_double("mean_direction_deg", 0.0, io::Range::closed(-360.0, 360.0));
  p.speed_stddev_m_s = node.get_double("speed_stddev_m_s", 0.0, io::Range::closed(0.0, 2.0));
  p.speed_time_constant_s = node.get_double("speed_time_constant_s", p.speed_time_constant_s, io::Range{0.0, 1e6, true, false});
  p.direction_stddev_deg = node.get_double("direction_stddev_deg", 0.0, io::Range::closed(0.0, 180.0));
  p.direction_time_constant_s =
      node.get_double("direction_time_constant_s", p.direction_time_constant_s, io::Range{0.0, 1e6, true, false});
  p.vertical_m_s = node.get_double("vertical_m_s", 0.0, io::Range::closed(-1.0, 1.0));
  node.expect_done();
  return p;
}

OceanCurrent::OceanCurrent(const OceanCurrentParams& params, std::uint64_t seed)
    : params_(params), rng_(seed), speed_(params.mean_speed_m_s), direction_rad_(deg_to_rad(params.mean_direction_deg)) {
  if (!(params.speed_stddev_m_s >= 0.0) || !(params.direction_stddev_deg >= 0.0) ||
      !(params.speed_time_constant_s > 0.0) || !(params.direction_time_constant_s > 0.0) ||
      !std::isfinite(params.mean_speed_m_s) || !std::isfinite(params.mean_direction_deg) ||
      !std::isfinite(params.vertical_m_s)) {
    throw std::invalid_argument("OceanCurrent: stddevs must be >= 0 and time constants > 0");
  }
}

namespace {
double gauss_markov_step(double x, double mean, double stddev, double tau_s, double dt_s, double n) {
  const double a = std::exp(-dt_s / tau_s);
  return mean + (x - mean) * a + stddev * std::sqrt(std::max(0.0, 1.0 - a * a)) * n;
}
}  // namespace

Eigen::Vector3d OceanCurrent::step(double dt_s) {
  if (!(dt_s >= 0.0) || !std::isfinite(dt_s)) throw std::invalid_argument("OceanCurrent::step: dt_s must be >= 0");
  // Both draws happen every step so the sequence does not depend on which parts are enabled.
  const double n_speed = normal_(rng_);
  const double n_dir = normal_(rng_);
  if (params_.speed_stddev_m_s > 0.0) {
    speed_ = gauss_markov_step(speed_, params_.mean_speed_m_s, params_.speed_stddev_m_s, params_.speed_time_constant_s,
                               dt_s, n_speed);
  }
  if (params_.direction_stddev_deg > 0.0) {
    direction_rad_ = gauss_markov_step(direction_rad_, deg_to_rad(params_.mean_direction_deg),
                                       deg_to_rad(params_.direction_stddev_deg), params_.direction_time_constant_s,
                                       dt_s, n_dir);
  }
  return velocity_W_m_s();
}

Eigen::Vector3d OceanCurrent::velocity_W_m_s() const {
  const double s = speed_m_s();
  return {s * std::cos(direction_rad_), s * std::sin(direction_rad_), params_.vertical_m_s};
}

}  // namespace netpen::sim
