#pragma once
// Mission: the inspection state machine. Each step turns the navigation ESTIMATE (never truth)
// and health signals into the controller's Reference. The full state table with every guard is in
// docs/mission-fsm.md; in short:
//   Idle -> WaitForLocalization -> Descend -> Approach -> FollowNet <-> TurnCorner
//        -> ChangeLayer -> FollowNet ... -> Return -> Surface -> Done
//   any active state -> Hold when localization is lost, back to where it was when it returns;
//   any active state (and Hold) -> Abort (brake, then ascend in place) on: localization lost
//   longer than abort_after_lost_s, a geofence breach of the estimate, thrusters saturated longer
//   than saturation.abort_after_s, an arrival timeout, or a plan that breaches the geofence.
//
// Progress along the planned Trajectory runs on a mission clock tau that advances at rate rho in
// [0, 1]. Hold and Abort ramp rho to 0 over hold_ramp_s on a smoothstep (resume ramps it back),
// so the reference brakes and restarts without a step in eta_d or eta_dot_d:
//   eta_d = p(tau), eta_dot_d = p'(tau) rho, eta_ddot_d = p''(tau) rho^2 + p'(tau) rho_dot.
// Segments that end at a waypoint (descend, approach, change layer, return) also hold tau at
// their end until the estimate is within the arrival tolerances.
// No I/O, no clocks: time is MissionInput::now.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "netpen/core/geometry.hpp"
#include "netpen/core/msgs.hpp"
#include "netpen/planning/geofence.hpp"
#include "netpen/planning/mission_params.hpp"
#include "netpen/planning/net_boundary.hpp"
#include "netpen/planning/offset_path.hpp"
#include "netpen/planning/trajectory.hpp"

namespace netpen::planning {

enum class MissionState {
  kIdle,
  kWaitForLocalization,
  kDescend,
  kApproach,
  kFollowNet,
  kTurnCorner,
  kChangeLayer,
  kHold,
  kReturn,
  kSurface,
  kDone,
  kAbort,
};
const char* to_string(MissionState state);

struct MissionInput {
  Time now = 0;
  NavState nav;                    // the estimator's output
  Time last_pose_stamp = -1;       // capture stamp of the newest localizer pose, -1 = none yet
  // Trace of the 3x3 position covariance; NaN = take it from nav.covariance.
  double position_cov_trace_m2 = std::numeric_limits<double>::quiet_NaN();
  double thruster_saturation_fraction = 0.0;  // recent fraction of saturated thruster commands, [0, 1]
  bool start_requested = false;    // leaves Idle when MissionParams::auto_start is false
  // The navigation sensors the estimate needs are reporting (the stack's watchdogs: IMU silent
  // longer than health.imu_timeout_s makes this false); false counts as localization lost.
  bool sensors_ok = true;
  std::string sensors_problem;     // why sensors_ok is false (for the transition's reason)
};

struct Transition {
  MissionState from = MissionState::kIdle;
  MissionState to = MissionState::kIdle;
  std::string reason;
  Time stamp = 0;
};

struct MissionOutput {
  Reference reference;
  bool reference_valid = false;  // false in Idle / WaitForLocalization (and an Abort before any plan)
  MissionState state = MissionState::kIdle;
  std::optional<Transition> transition;  // set on the step a transition happened
  SegmentInfo segment;                   // what the reference is doing (net normal for metrics)
  // false = blind hold (Hold or Abort with the position covariance trace above
  // localization.blind_hold_position_cov_trace_m2, or with the navigation sensors silent,
  // MissionInput::sensors_ok false): the stack must command no horizontal force
  // (X = Y = 0) and keep only depth and heading under control.
  bool horizontal_control = true;
  double position_cov_trace_m2 = 0.0;  // the covariance trace the guards used this step
};

class Mission {
 public:
  // Builds the offset path now (throws PlanningError for unusable geometry or parameters); the
  // trajectory is planned when localization first becomes good, from the estimated pose.
  Mission(NetBoundary net, MissionParams params, std::optional<TankSpec> tank = std::nullopt);

  MissionOutput step(const MissionInput& in);

  MissionState state() const { return state_; }
  bool finished() const;  // Done, or Abort once at the surface
  const std::vector<Transition>& transitions() const { return log_; }
  const OffsetPath& offset_path() const { return path_; }
  const Geofence& geofence() const { return fence_; }
  const std::optional<Trajectory>& trajectory() const { return traj_; }
  const MissionParams& params() const { return params_; }
  // Inputs with non-finite values (nav pose, covariance, saturation) that were rejected.
  int rejected_inputs() const { return rejected_inputs_; }
  double mission_clock_s() const { return tau_s_; }

 private:
  struct Health {
    bool nav_usable = false;  // finite and valid
    bool loc_bad = true;      // localization counts as lost now
    bool loc_good = false;    // good enough to resume (hysteresis)
  };
  double cov_ = 0.0;    // position covariance trace of the last step (infinity if unusable)
  bool blind_ = false;  // in blind hold (MissionOutput::horizontal_control = false)
  bool sensors_ok_ = true;
  Health assess(const MissionInput& in);
  void transition(MissionState to, const std::string& reason, Time now, std::optional<Transition>& out);
  void set_rate_target(double target, Time now);
  double rate_at(Time now, double* rate_dot) const;
  MissionState state_for(const SegmentInfo& info) const;
  MissionOutput output(Time now, const std::optional<Transition>& tr);
  void begin_abort(const std::string& reason, Time now, std::optional<Transition>& out);

  NetBoundary net_;
  MissionParams params_;
  OffsetPath path_;
  Geofence fence_;
  std::optional<Trajectory> traj_;
  std::optional<Trajectory> abort_traj_;

  MissionState state_ = MissionState::kIdle;
  MissionState resume_state_ = MissionState::kIdle;
  std::vector<Transition> log_;
  int rejected_inputs_ = 0;
  bool started_ = false;
  Time last_step_ = 0;
  Time state_since_ = 0;
  std::optional<Time> loc_lost_since_;
  std::optional<Time> loc_good_since_;
  std::optional<Time> saturated_since_;
  std::optional<Time> waiting_since_;  // arrival wait at a segment end
  // Mission clock and its rate ramp.
  double tau_s_ = 0.0;
  double rho_from_ = 1.0, rho_to_ = 1.0;
  Time rho_ramp_start_ = 0;
  // Abort ascent clock.
  double abort_tau_s_ = 0.0;
  Vector4d last_eta_d_ = Vector4d::Zero();
  std::string loss_reason_;
};

// Trace of the position block of a NavState covariance.
inline double position_covariance_trace(const NavState& nav) { return nav.covariance.block<3, 3>(0, 0).trace(); }

}  // namespace netpen::planning
