#include "netpen/planning/mission_params.hpp"

#include <optional>
#include <sstream>
#include <string>

namespace netpen::planning {
namespace {

using io::Range;

// One net check; returns the offending key and message, if any.
struct Problem {
  std::string key;
  std::string message;
};

std::optional<Problem> check_against_net(const MissionParams& p, const NetBoundary& net) {
  const double max_depth =
      std::isnan(p.geofence.max_depth_m) ? net.bottom_depth_m() : std::min(p.geofence.max_depth_m, net.bottom_depth_m());
  for (std::size_t i = 0; i < p.depths_m.size(); ++i) {
    const double z = p.depths_m[i];
    if (z < net.top_depth_m() || z > max_depth) {
      std::ostringstream os;
      os << "depth layer " << i << " (" << z << " m) is outside the net's depth range [" << net.top_depth_m() << ", "
         << max_depth << "] m";
      return Problem{"depths_m", os.str()};
    }
  }
  OffsetOptions o;
  o.reflex_join = p.reflex_join;
  OffsetPath path;
  try {
    path = offset_inward(net, p.standoff_m, o);
  } catch (const PlanningError& e) {
    return Problem{"standoff_m", e.what()};
  }
  const int e = net.edge_from_source(p.start_edge);
  bool found = false;
  for (const auto& prim : path.primitives) found = found || (e >= 0 && prim.net_edge == e);
  if (!found) {
    std::ostringstream os;
    os << "net edge " << p.start_edge << " has no straight segment in the offset path at stand-off " << p.standoff_m
       << " m (the net has " << net.size() << " edges; short edges vanish when shrunk)";
    return Problem{"start_edge", os.str()};
  }
  return std::nullopt;
}

}  // namespace

MissionParams parse_mission_params(const io::YamlNode& node) {
  MissionParams p;
  const MissionParams d;
  p.mode = node.get_enum("mode", {"loop", "line"}, "loop") == "line" ? MissionMode::kLine : MissionMode::kLoop;
  p.standoff_m = node.get_double("standoff_m", Range::positive());
  p.speed_m_s = node.get_double("speed_m_s", d.speed_m_s, Range{0.0, 2.0, true, false});
  p.sway = node.get_enum("sway", {"right", "left"}, "right") == "left" ? SwayDirection::kLeft : SwayDirection::kRight;
  p.depths_m = node.get_doubles("depths_m", 0, Range::non_negative());
  if (p.depths_m.empty()) node.fail("depths_m", "give at least one depth layer");
  p.laps_per_layer = node.get_int("laps_per_layer", d.laps_per_layer, Range::closed(1, 1000));
  p.start_edge = node.get_int("start_edge", d.start_edge, Range::non_negative());
  p.start_fraction = node.get_double("start_fraction", d.start_fraction, Range::closed(0.0, 1.0));
  p.end_fraction = node.get_double("end_fraction", d.end_fraction, Range::closed(0.0, 1.0));
  if (p.mode == MissionMode::kLine && !(p.end_fraction > p.start_fraction)) {
    node.fail("end_fraction", "must be greater than start_fraction in line mode");
  }
  p.corner_mode =
      node.get_enum("corner_mode", {"stop_rotate", "blend"}, "stop_rotate") == "blend" ? CornerMode::kBlend
                                                                                       : CornerMode::kStopRotate;
  p.blend_radius_m = node.get_double("blend_radius_m", d.blend_radius_m, Range::positive());
  p.reflex_join = node.get_enum("reflex_join", {"round", "miter"}, "round") == "miter" ? ReflexJoin::kMiter
                                                                                        : ReflexJoin::kRound;
  p.max_accel_m_s2 = node.get_double("max_accel_m_s2", d.max_accel_m_s2, Range{0.0, 10.0, true, false});
  p.max_yaw_rate_rad_s = node.get_double("max_yaw_rate_rad_s", d.max_yaw_rate_rad_s, Range{0.0, 5.0, true, false});
  p.max_yaw_accel_rad_s2 =
      node.get_double("max_yaw_accel_rad_s2", d.max_yaw_accel_rad_s2, Range{0.0, 10.0, true, false});
  p.transit_speed_m_s = node.get_double("transit_speed_m_s", d.transit_speed_m_s, Range{0.0, 2.0, true, false});
  p.vertical_speed_m_s = node.get_double("vertical_speed_m_s", d.vertical_speed_m_s, Range{0.0, 2.0, true, false});
  p.surface_depth_m = node.get_double("surface_depth_m", d.surface_depth_m, Range::non_negative());
  p.return_to_launch = node.get_bool("return_to_launch", d.return_to_launch);
  p.arrival_position_tolerance_m =
      node.get_double("arrival_position_tolerance_m", d.arrival_position_tolerance_m, Range::positive());
  p.arrival_yaw_tolerance_rad =
      node.get_double("arrival_yaw_tolerance_rad", d.arrival_yaw_tolerance_rad, Range{0.0, 3.14159, true, false});
  p.arrival_timeout_s = node.get_double("arrival_timeout_s", d.arrival_timeout_s, Range::positive());
  p.hold_ramp_s = node.get_double("hold_ramp_s", d.hold_ramp_s, Range{0.0, 60.0, true, false});
  p.auto_start = node.get_bool("auto_start", d.auto_start);

  if (auto loc = node.find("localization")) {
    auto& l = p.localization;
    l.max_pose_age_s = loc->get_double("max_pose_age_s", l.max_pose_age_s, Range::positive());
    l.max_position_cov_trace_m2 =
        loc->get_double("max_position_cov_trace_m2", l.max_position_cov_trace_m2, Range::positive());
    l.resume_position_cov_trace_m2 =
        loc->get_double("resume_position_cov_trace_m2", l.resume_position_cov_trace_m2, Range::positive());
    if (l.resume_position_cov_trace_m2 > l.max_position_cov_trace_m2) {
      loc->fail("resume_position_cov_trace_m2", "must not exceed max_position_cov_trace_m2 (it is the hysteresis level)");
    }
    l.resume_after_s = loc->get_double("resume_after_s", l.resume_after_s, Range::non_negative());
    l.abort_after_lost_s = loc->get_double("abort_after_lost_s", l.abort_after_lost_s, Range::positive());
    l.blind_hold_position_cov_trace_m2 = loc->get_double(
        "blind_hold_position_cov_trace_m2", l.blind_hold_position_cov_trace_m2, Range::non_negative());
    l.wait_timeout_s = loc->get_double("wait_timeout_s", l.wait_timeout_s, Range::positive());
    loc->expect_done();
  }
  if (auto sat = node.find("saturation")) {
    auto& s = p.saturation;
    s.threshold_fraction = sat->get_double("threshold_fraction", s.threshold_fraction, Range{0.0, 1.0, true, false});
    s.abort_after_s = sat->get_double("abort_after_s", s.abort_after_s, Range::positive());
    sat->expect_done();
  }
  if (auto geo = node.find("geofence")) {
    auto& g = p.geofence;
    g.min_net_distance_m = geo->get_double("min_net_distance_m", g.min_net_distance_m, Range::non_negative());
    g.min_wall_distance_m = geo->get_double("min_wall_distance_m", g.min_wall_distance_m, Range::non_negative());
    if (geo->has("max_depth_m")) g.max_depth_m = geo->get_double("max_depth_m", Range::positive());
    geo->expect_done();
  }
  if (p.standoff_m < p.geofence.min_net_distance_m) {
    std::ostringstream os;
    os << "stand-off " << p.standoff_m << " m is below the geofence's min_net_distance_m ("
       << p.geofence.min_net_distance_m << " m)";
    node.fail("standoff_m", os.str());
  }
  node.expect_done();
  return p;
}

MissionParams parse_mission_params(const io::YamlNode& node, const NetBoundary& net) {
  MissionParams p = parse_mission_params(node);
  if (auto problem = check_against_net(p, net)) node.fail(problem->key, problem->message);
  return p;
}

void validate_mission_params(const MissionParams& p, const NetBoundary& net) {
  if (!(p.standoff_m > 0.0) || p.standoff_m < p.geofence.min_net_distance_m) {
    std::ostringstream os;
    os << "stand-off " << p.standoff_m << " m must be positive and at least the geofence's min_net_distance_m ("
       << p.geofence.min_net_distance_m << " m)";
    throw PlanningError(os.str());
  }
  if (p.depths_m.empty()) throw PlanningError("mission needs at least one depth layer");
  if (auto problem = check_against_net(p, net)) throw PlanningError(problem->key + ": " + problem->message);
}

}  // namespace netpen::planning
