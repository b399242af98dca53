#pragma once
// Geofence: keeps the vehicle (its ESTIMATED position; the planner never sees truth) inside the net
// with a minimum horizontal distance to the net curtain, away from the tank's side walls, and above
// a maximum depth. The planner rejects a stand-off below min_net_distance_m; the FSM aborts on a
// breach; the runner can log the distances.
#include <optional>
#include <string>

#include <Eigen/Core>

#include "netpen/core/geometry.hpp"
#include "netpen/planning/mission_params.hpp"
#include "netpen/planning/net_boundary.hpp"

namespace netpen::planning {

struct GeofenceStatus {
  bool ok = true;
  double net_distance_m = 0.0;   // signed horizontal distance to the net polygon, + inside
  double wall_distance_m = 0.0;  // signed horizontal distance to the tank's side walls, + inside; +inf at sea
  double depth_m = 0.0;
  std::string violation;         // empty when ok
};

class Geofence {
 public:
  // The tank (if any) is the TankSpec box of core/geometry.hpp: x in [0, length], y in [0, width].
  Geofence(NetBoundary net, GeofenceParams params, std::optional<TankSpec> tank = std::nullopt);

  GeofenceStatus check(const Eigen::Vector3d& p_W_m) const;
  bool geofence_ok(const Eigen::Vector3d& p_W_m) const { return check(p_W_m).ok; }
  double net_distance_m(const Eigen::Vector2d& p_W_m) const { return net_.signed_distance_m(p_W_m); }
  double wall_distance_m(const Eigen::Vector2d& p_W_m) const;
  double max_depth_m() const { return max_depth_m_; }
  const GeofenceParams& params() const { return params_; }

 private:
  NetBoundary net_;
  GeofenceParams params_;
  std::optional<TankSpec> tank_;
  double max_depth_m_;
};

class Trajectory;
// Samples the trajectory every step_s and returns the first breach of `fence` (with its time), or
// nullopt if the whole reference stays inside.
std::optional<std::string> find_geofence_breach(const Trajectory& trajectory, const Geofence& fence,
                                                double step_s = 0.5);

}  // namespace netpen::planning
