#include "netpen/mission/metrics.hpp"

#include <cmath>

#include "netpen/core/angles.hpp"

namespace netpen::mission {

mapping::TagMap true_tag_map(const sim::WorldSpec& world) {
  mapping::TagMap map;
  map.bodies.push_back({"map", true, {}});
  for (const auto& t : world.tags) {
    mapping::MapTag m;
    m.id = t.id;
    m.size_m = t.size_m;
    m.X_WT = t.X_WT;
    map.bodies.front().tags.push_back(m);
  }
  return map;
}

void ErrorStats::add(double e) {
  ++n_;
  sum_abs_ += std::abs(e);
  sum_sq_ += e * e;
  max_abs_ = std::max(max_abs_, std::abs(e));
}

double ErrorStats::rmse() const { return n_ ? std::sqrt(sum_sq_ / static_cast<double>(n_)) : 0.0; }

PathFrameError path_frame_error(const Vector4d& eta, const Vector4d& eta_d) {
  const double dn = eta(0) - eta_d(0);
  const double de = eta(1) - eta_d(1);
  const double c = std::cos(eta_d(3)), s = std::sin(eta_d(3));
  PathFrameError e;
  e.x_m = c * dn + s * de;
  e.y_m = -s * dn + c * de;
  e.z_m = eta(2) - eta_d(2);
  e.yaw_rad = angle_diff(eta(3), eta_d(3));
  return e;
}

void EffortMeter::add(const ThrusterCommands& commands, const std::array<double, kThrusterCount>& thrust_N,
                      double power_W, double dt_s) {
  bool saturated = false;
  double delta = 0.0;
  for (int i = 0; i < kThrusterCount; ++i) {
    sum_sq_thrust_ += thrust_N[i] * thrust_N[i];
    if (std::abs(commands[i]) >= kThrusterSaturationLevel) saturated = true;
    if (has_last_) delta += std::abs(commands[i] - last_[i]);
  }
  chatter_sum_ += delta / kThrusterCount;
  samples_ += kThrusterCount;
  energy_J_ += power_W * dt_s;
  time_s_ += dt_s;
  ++steps_;
  if (saturated) ++saturated_steps_;
  last_ = commands;
  has_last_ = true;
}

double EffortMeter::rms_thrust_N() const {
  return samples_ ? std::sqrt(sum_sq_thrust_ / static_cast<double>(samples_)) : 0.0;
}

}  // namespace netpen::mission
