#pragma once
// Everything a user tunes about an inspection mission: the scenario's `mission:` section.
// Every key, its default and its range are documented in docs/planning.md.
#include <cmath>
#include <limits>
#include <vector>

#include "netpen/io/yaml_node.hpp"
#include "netpen/planning/net_boundary.hpp"
#include "netpen/planning/offset_path.hpp"

namespace netpen::planning {

enum class MissionMode {
  kLoop,  // laps of the whole offset loop, at each depth layer
  kLine,  // one net-facing pass along the offset of one net edge per depth layer (the paper's tank run)
};
enum class CornerMode {
  kStopRotate,  // the paper: stop at a corner, rotate in place through the corner angle, continue
  kBlend,       // sweep a fillet arc of blend_radius_m through the corner, still facing the net
};
// Direction of travel along body y: right = +y (starboard), which traverses the positive-area
// polygon in its stored order (see net_boundary.hpp); left traverses it in reverse.
enum class SwayDirection { kRight, kLeft };

struct LocalizationGuardParams {
  double max_pose_age_s = 1.0;                  // no pose for longer -> localization lost
  double max_position_cov_trace_m2 = 0.05;      // trace of the 3x3 position covariance above -> lost
  double resume_position_cov_trace_m2 = 0.02;   // must fall to this (<= max) to count as back
  double resume_after_s = 1.0;                  // and stay good this long before resuming
  double abort_after_lost_s = 30.0;             // lost for longer than this -> Abort
  // Blind hold: in Hold or Abort, a position covariance trace above this (or the navigation
  // sensors silent, MissionInput::sensors_ok false) means the estimate's
  // horizontal position no longer deserves station-keeping (holding a drifting dead-reckoned
  // estimate drives the vehicle along the drift): the stack holds depth and heading only and
  // commands no horizontal force, until the trace falls below half of this. 0 = never (keep
  // holding position on the estimate).
  double blind_hold_position_cov_trace_m2 = 0.003;
  double wait_timeout_s = 120.0;                // never localized at start within this -> Abort
};

struct SaturationGuardParams {
  double threshold_fraction = 0.5;  // thruster_saturation_fraction above this counts as saturated
  double abort_after_s = 10.0;      // saturated continuously for longer -> Abort
};

struct GeofenceParams {
  double min_net_distance_m = 0.3;   // horizontal distance to the net polygon, vehicle inside
  double min_wall_distance_m = 0.3;  // horizontal distance to the tank's side walls (if a tank)
  // Deepest allowed depth; NaN = the net's bottom depth.
  double max_depth_m = std::numeric_limits<double>::quiet_NaN();
};

struct MissionParams {
  MissionMode mode = MissionMode::kLoop;
  double standoff_m = 0.5;
  double speed_m_s = 0.1;                  // along-track speed while following the net
  SwayDirection sway = SwayDirection::kRight;
  std::vector<double> depths_m;            // depth layers, visited in order (required)
  int laps_per_layer = 1;                  // loop mode
  int start_edge = 0;                      // net edge (the scenario's numbering) to start on
  double start_fraction = 0.0;             // where on that edge's offset line, along travel
  double end_fraction = 1.0;               // line mode: where the pass ends
  CornerMode corner_mode = CornerMode::kStopRotate;
  double blend_radius_m = 0.2;
  ReflexJoin reflex_join = ReflexJoin::kRound;
  double max_accel_m_s2 = 0.05;            // translational, each primitive
  double max_yaw_rate_rad_s = 0.2;
  double max_yaw_accel_rad_s2 = 0.2;
  double transit_speed_m_s = 0.2;          // horizontal speed of approach and return
  double vertical_speed_m_s = 0.1;         // descend, change layer, surface
  double surface_depth_m = 0.0;
  bool return_to_launch = true;
  double arrival_position_tolerance_m = 0.15;  // Descend/Approach/ChangeLayer/Return wait for this
  double arrival_yaw_tolerance_rad = 0.15;
  double arrival_timeout_s = 120.0;        // waiting longer for arrival -> Abort
  double hold_ramp_s = 2.0;                // time to brake into / ramp out of Hold
  bool auto_start = true;                  // leave Idle on the first step (else on start_requested)
  LocalizationGuardParams localization;
  SaturationGuardParams saturation;
  GeofenceParams geofence;
};

// Throws io::ConfigError (file:line: key: message) for missing/unknown keys, NaN/inf, values out of
// range, and inconsistent combinations that need no net (e.g. resume threshold above the loss
// threshold, standoff below the geofence's min_net_distance_m).
MissionParams parse_mission_params(const io::YamlNode& node);
// As above, and also checks the parameters against the net: every depth layer inside the net's
// depth range (and above geofence.max_depth_m), the stand-off below the inradius, an offset that
// neither collapses nor splits, the start edge present in the offset.
MissionParams parse_mission_params(const io::YamlNode& node, const NetBoundary& net);

// The same net checks on already-built params; throws PlanningError.
void validate_mission_params(const MissionParams& params, const NetBoundary& net);

}  // namespace netpen::planning
