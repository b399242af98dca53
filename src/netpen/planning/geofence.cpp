#include "netpen/planning/geofence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "netpen/planning/trajectory.hpp"

namespace netpen::planning {

Geofence::Geofence(NetBoundary net, GeofenceParams params, std::optional<TankSpec> tank)
    : net_(std::move(net)), params_(params), tank_(tank) {
  max_depth_m_ = std::isnan(params_.max_depth_m) ? net_.bottom_depth_m() : params_.max_depth_m;
}

double Geofence::wall_distance_m(const Eigen::Vector2d& p) const {
  if (!tank_) return std::numeric_limits<double>::infinity();
  return std::min({p.x(), tank_->length_m - p.x(), p.y(), tank_->width_m - p.y()});
}

GeofenceStatus Geofence::check(const Eigen::Vector3d& p_W_m) const {
  GeofenceStatus s;
  if (!p_W_m.allFinite()) {
    s.ok = false;
    s.violation = "position is not finite";
    return s;
  }
  const Eigen::Vector2d xy = p_W_m.head<2>();
  s.net_distance_m = net_distance_m(xy);
  s.wall_distance_m = wall_distance_m(xy);
  s.depth_m = p_W_m.z();
  std::ostringstream os;
  if (s.net_distance_m < params_.min_net_distance_m) {
    os << (s.net_distance_m < 0 ? "outside the net" : "too close to the net") << ": distance " << s.net_distance_m
       << " m < min_net_distance_m " << params_.min_net_distance_m << " m";
  } else if (s.wall_distance_m < params_.min_wall_distance_m) {
    os << "too close to a tank wall: distance " << s.wall_distance_m << " m < min_wall_distance_m "
       << params_.min_wall_distance_m << " m";
  } else if (s.depth_m > max_depth_m_) {
    os << "too deep: depth " << s.depth_m << " m > max_depth_m " << max_depth_m_ << " m";
  }
  s.violation = os.str();
  s.ok = s.violation.empty();
  return s;
}

std::optional<std::string> find_geofence_breach(const Trajectory& trajectory, const Geofence& fence, double step_s) {
  const double T = trajectory.duration_s();
  for (double t = 0.0;; t = std::min(T, t + step_s)) {
    const Reference r = trajectory.sample_at(t);
    const GeofenceStatus s = fence.check(r.eta_d.head<3>());
    if (!s.ok) {
      std::ostringstream os;
      os << "planned reference at t = " << t << " s (" << to_string(trajectory.info_at(t).kind) << ", x "
         << r.eta_d[0] << ", y " << r.eta_d[1] << ", z " << r.eta_d[2] << ") breaches the geofence: " << s.violation;
      return os.str();
    }
    if (t >= T) break;
  }
  return std::nullopt;
}

}  // namespace netpen::planning
