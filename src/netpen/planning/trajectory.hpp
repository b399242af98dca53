#pragma once
// Trajectory: the time-parameterised 4-DoF reference (eta_d, eta_dot_d, eta_ddot_d) in W (NED)
// that the controller tracks, built from the offset path.
//
// Net-facing convention (settled here, used by the whole stack): the vehicle FACES the net. Body
// +x points from the path toward the net, along the horizontal net normal n (SegmentInfo::
// net_normal_W), so psi_d = atan2(n_y, n_x). Body +y = n rotated by +90 deg in x-y; travelling
// the positive-area loop in stored order therefore moves the vehicle along body +y (sway right).
//
// Every primitive (descend, approach, straight, arc, corner turn, change of layer, return,
// surface) is rest-to-rest on a SmoothProfile (profile.hpp), so eta_d, eta_dot_d and eta_ddot_d
// are continuous everywhere, including across segment boundaries, and the along-track speed is
// exactly speed_m_s while a straight segment cruises.
// psi_d is reported wrapped to [-pi, pi): take yaw errors with angle_diff (core/angles.hpp).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/msgs.hpp"
#include "netpen/core/time.hpp"
#include "netpen/planning/mission_params.hpp"
#include "netpen/planning/offset_path.hpp"
#include "netpen/planning/profile.hpp"

namespace netpen::planning {

enum class SegmentKind { kDescend, kApproach, kStraight, kArc, kTurn, kChangeLayer, kReturn, kSurface, kHold };
const char* to_string(SegmentKind kind);

// What the reference is doing at a given time (for the FSM, logs and path-frame metrics).
struct SegmentInfo {
  SegmentKind kind = SegmentKind::kHold;
  int index = -1;          // segment index in the trajectory
  int layer = -1;          // depth layer (index into depths_m), -1 outside layers
  int lap = -1;            // lap within the layer (loop mode), -1 otherwise
  int net_edge = -1;       // the scenario's index of the net edge being followed, -1 if none
  double along_segment_m = 0.0;  // distance (or, for turns, angle in rad) covered in this segment
  double along_track_m = 0.0;    // horizontal net-following distance since the first lap began
  Eigen::Vector2d net_normal_W = Eigen::Vector2d::Zero();  // unit, path -> net; zero in transit
  bool cruising = false;   // at constant speed (not ramping)
};

// One rest-to-rest piece.
struct Segment {
  enum class Shape { kMove, kLine, kArc, kRotate };
  SegmentKind kind = SegmentKind::kHold;
  Shape shape = Shape::kMove;
  double t0_s = 0.0;
  SmoothProfile profile;
  Vector4d eta0 = Vector4d::Zero();   // start (x, y, z, psi); psi unwrapped
  Vector4d delta = Vector4d::Zero();  // kMove: eta1 - eta0 (psi by shortest angle)
  // kLine: direction in x-y; kArc: centre, radius, start angle, sign, facing (+1 outward, -1 in)
  Eigen::Vector2d dir = Eigen::Vector2d::Zero();
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0, angle0 = 0.0, sign = 1.0, facing = 1.0;
  double yaw_offset = 0.0;  // kArc: sub-1e-4 rad rounding carried over from the previous segment
  // kRotate: yaw sign
  int layer = -1, lap = -1, net_edge = -1;
  double along_track0_m = 0.0;
  bool requires_arrival = false;  // the FSM waits at its end until the vehicle is there

  double t1_s() const { return t0_s + profile.duration_s(); }
  // Reference at local time t_s in [t0_s, t1_s] (clamped); stamp left 0.
  Reference sample(double t_s) const;
  SegmentInfo info(double t_s, int index) const;
  Vector4d end_eta() const;
};

class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(Time start_time) : start_time_(start_time) {}

  Time start_time() const { return start_time_; }
  Time end_time() const { return start_time_ + from_seconds(duration_s()); }
  double duration_s() const { return segments_.empty() ? 0.0 : segments_.back().t1_s(); }
  bool empty() const { return segments_.empty(); }
  const std::vector<Segment>& segments() const { return segments_; }

  // Absolute time; before the start / after the end the first / last pose is held at rest.
  Reference sample(Time t) const;
  SegmentInfo info(Time t) const;
  // Local time (seconds since start_time), used by the Mission's warped clock.
  Reference sample_at(double t_s) const;
  SegmentInfo info_at(double t_s) const;
  int segment_index_at(double t_s) const;

  Vector4d end_eta() const;
  // Appends a segment that starts where the trajectory ends (t0 set here); zero-length ones dropped.
  void append(Segment s);

 private:
  Time start_time_ = 0;
  std::vector<Segment> segments_;
};

struct MotionLimits {
  double speed_m_s = 0.1;
  double accel_m_s2 = 0.05;
  double yaw_rate_rad_s = 0.2;
  double yaw_accel_rad_s2 = 0.2;
  double transit_speed_m_s = 0.2;
  double vertical_speed_m_s = 0.1;
  static MotionLimits from(const MissionParams& p);
};

// A straight 4-DoF move from eta0 to eta1 on one shared profile, scaled so that no axis exceeds
// its limit (horizontal: transit speed, vertical: vertical speed, yaw: yaw rate).
Segment make_move(SegmentKind kind, const Vector4d& eta0, const Vector4d& eta1, const MotionLimits& limits);

// The whole inspection: descend at the launch point to the first layer, approach the start point,
// laps (loop mode) or passes (line mode) at each layer with a change of layer between them,
// return above the launch point (if enabled) and surface. Throws PlanningError on unusable input.
Trajectory plan_inspection(const NetBoundary& net, const OffsetPath& path, const MissionParams& params,
                           const Vector4d& eta_launch, Time start_time);

}  // namespace netpen::planning
