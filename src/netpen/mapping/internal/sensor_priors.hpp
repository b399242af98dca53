#pragma once
// What the depth sensor and the accelerometer say about one keyframe, for the map problem's priors
// and its initial poses.
//
// Contract: pure functions of the (time-sorted) sample streams; nullopt where the streams do not
// support an answer (no sample near t, a gap, a mean specific force too far from gravity).
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/msgs.hpp"
#include "netpen/core/time.hpp"
#include "netpen/mapping/map_builder.hpp"

namespace netpen::mapping::internal {

// Depth at t: linear interpolation between the samples around t when they are at most max_gap_s
// apart; the exact sample at t; outside the stream, the end sample within max_gap_s / 2.
std::optional<double> interpolate_depth(const std::vector<DepthSample>& d, Time t, double max_gap_s);

// Mean specific-force direction within +-window of t, and the standard error of that direction
// (rad) from the samples' own scatter: a vehicle that shakes (thruster chatter, waves) gives a mean
// that is far less certain than a still one, and a fixed sigma would then bend the map.
// Uses p.gravity_window_s, gravity_m_s2, gravity_max_deviation_m_s2 and gravity_sigma_deg.
struct GravityFix {
  Eigen::Vector3d up;
  double sigma_rad = 0;
};
std::optional<GravityFix> gravity_direction(const std::vector<ImuSample>& imu, Time t, const MapBuilderParams& p);

// Orientation with the given "up" specific-force direction in the rig and zero yaw (identity
// without one).
Eigen::Matrix3d level_from_up(const std::optional<Eigen::Vector3d>& up);

}  // namespace netpen::mapping::internal
