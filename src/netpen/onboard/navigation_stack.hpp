#pragma once
// onboard::NavigationStack: the navigation pipeline the simulator, a replayed log and a vehicle all
// run. It is configured only from an onboard::OnboardProfile and a tag map (belief), and it sees
// only sensor messages; it never links the simulator (the build enforces it: the `onboard` target
// cannot include sim/ headers).
//
// Two parts, each usable on its own thread:
//   VisionFrontEnd   image -> detections (vision::TagDetector, ROI tracking)
//                    detections + gravity hint -> rig pose (mapping::Localizer)
//   Navigator        IMU, depth, DVL, rig poses -> EKF -> mission FSM -> controller -> allocation
// NavigationStack wires the two on one thread, deterministically:
//   add_imu / add_depth / add_dvl   fused by the EKF at once (each sensor in stamp order)
//   detect(image)                   the front end's detector (a stream: ROI tracking)
//   add_detections(frame)           localized at once with the navigator's gravity hint; the pose
//                                   waits until frame.delivery_stamp (capture + latency + processing)
//   tick(now)                       fuses every waiting pose with delivery_stamp <= now (at its
//                                   capture stamp: the EKF rolls back), then, on the first tick at
//                                   or after each 1/control_hz instant, runs the mission FSM, the
//                                   controller and the thrust allocation, and returns that step.
// The same calls in the same order give the same outputs, bit for bit: a replay of a run's sensor
// log (onboard/replay.hpp) reproduces the run.
//
// The glue between the components lives here once (onboard::StackParams):
//   - the localizer's gravity hint: the accelerometer's specific force low-passed (time constant
//     gravity_hint_time_constant_s) in the navigator;
//   - the pose delivery queue (bounded: max_pending_frames, the oldest dropped and counted) and the
//     pose age the FSM reads (capture stamp of the newest delivered pose);
//   - the controller is reset while the mission gives no valid reference (or the state is invalid),
//     and the wrench is zero then;
//   - the FSM's saturation guard: the fraction of control steps with a thruster command at or beyond
//     saturation_level, an exponential moving average with memory saturation_time_constant_s.
// No I/O, no clocks, no threads of its own: time is in the messages and in tick(now). An optional
// StageObserver is told when each stage starts and ends (the SIL runner's timing).
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "netpen/control/controller.hpp"
#include "netpen/core/msgs.hpp"
#include "netpen/estimation/ekf.hpp"
#include "netpen/mapping/localizer.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/model/thruster_allocation.hpp"
#include "netpen/onboard/profile.hpp"
#include "netpen/onboard/sensor_health.hpp"
#include "netpen/planning/mission.hpp"
#include "netpen/vision/tag_detector.hpp"

namespace netpen::onboard {

// The stages a StageObserver sees.
enum class Stage { kEkf, kDetect, kLocalize, kMission, kControl, kInspect };

// Told when a stage starts and ends (e.g. to time it). Must not call back into the stack.
class StageObserver {
 public:
  virtual ~StageObserver() = default;
  virtual void enter(Stage stage) = 0;
  virtual void leave(Stage stage) = 0;
};

// ---- the vision front end -------------------------------------------------------------------

class VisionFrontEnd {
 public:
  // Throws std::invalid_argument for an unusable map or parameters (mapping::Localizer).
  VisionFrontEnd(const OnboardProfile& profile, const mapping::TagMap& map);

  // Detects the tags in one image of the stream (ROI tracking when the detector enables it).
  // The frame's stamps and camera index are copied; an image of the wrong size gives no tags.
  DetectionFrame detect(const ImageFrame& image);
  // The rig pose from one frame's detections; `gravity_hint_rig_m_s2` is the low-passed specific
  // force in the rig frame (Navigator::gravity_hint_rig_m_s2()).
  std::optional<RigPoseMeasurement> localize(const DetectionFrame& frame, const Eigen::Vector3d& gravity_hint_rig_m_s2);

  const vision::TagDetector& detector() const { return detector_; }
  const mapping::Localizer& localizer() const { return localizer_; }
  // Images identical to the previous one (health.reject_frozen_frames): given no tags, not detected.
  std::int64_t frames_frozen() const { return frames_frozen_; }
  const vision::CameraModel& camera(int index) const { return cameras_.at(static_cast<std::size_t>(index)); }

 private:
  std::vector<vision::CameraModel> cameras_;
  vision::TagDetector detector_;
  mapping::Localizer localizer_;
  bool reject_frozen_;
  FrameFreezeDetector freeze_;
  std::int64_t frames_frozen_ = 0;
};

// ---- the navigator --------------------------------------------------------------------------

// What one control step used and produced.
struct ControlStep {
  Time stamp = 0;
  NavState nav;                        // the state the mission and controller used
  planning::MissionOutput mission;
  control::ControlOutput control;      // zero (default) when no valid reference/state
  Wrench4 tau_B = Wrench4::Zero();     // the wrench allocated
  ThrusterCommands commands{};         // normalised thruster commands M1..M6 (allocator path; zero on ardusub_rc)
  // ardusub_rc path: the RC overrides sent, channels 1..8 in us (1500 = neutral; StackParams).
  std::array<double, 8> rc_us{1500, 1500, 1500, 1500, 1500, 1500, 1500, 1500};
  bool saturated = false;              // any command at or beyond StackParams::saturation_level
  double saturation_fraction = 0.0;    // the FSM guard's input after this step
  Time last_pose_stamp = -1;           // the pose age the FSM saw
};

struct NavigatorStats {
  std::int64_t poses_queued = 0;
  std::int64_t poses_delivered = 0;
  std::int64_t poses_dropped_queue_full = 0;
  std::int64_t poses_out_of_order = 0;  // delivery stamp older than the previous one: delivered at once
  std::int64_t control_steps = 0;
  std::int64_t controller_resets = 0;
  // The stack's fault detection (sensor_health.hpp).
  std::int64_t depth_rejected_stuck = 0;  // depth samples not fused: the sensor repeats itself
  std::int64_t imu_timeouts = 0;          // times the IMU went silent longer than health.imu_timeout_s
  std::int64_t esc_samples = 0;
  std::int64_t thrusters_failed = 0;      // marked failed (monitor or operator)
  // Blind hold (docs/mission-fsm.md): spells and control steps with no horizontal force commanded.
  std::int64_t blind_holds = 0;
  std::int64_t blind_hold_steps = 0;
};

// A finding of the stack's fault detection, for the run's event log.
struct HealthEvent {
  Time stamp = 0;
  std::string what;
};

class Navigator {
 public:
  // Takes the controller (control::load_controller on the profile's controller file; see
  // make_controller). Throws planning::PlanningError / std::invalid_argument for unusable geometry.
  Navigator(const OnboardProfile& profile, std::unique_ptr<control::Controller> controller);

  void add_imu(const ImuSample& m);
  void add_depth(const DepthSample& m);
  void add_dvl(const DvlSample& m);
  // ESC telemetry: the thruster health monitor; a thruster it marks failed is removed from the
  // allocation (health.thrusters.reallocate).
  void add_esc(const EscTelemetry& m);
  // Queued until its delivery stamp (tick). Poses should arrive in delivery order.
  void add_pose(const RigPoseMeasurement& pose);
  // The operator's declaration (netpen run/vehicle --thruster-failed N, index 0-based): the
  // thruster is out of service from now on and the allocator works without it. Throws
  // std::out_of_range for a bad index, std::invalid_argument if the rest cannot make X, Y, Z, N.
  void mark_thruster_failed(int index, Time stamp, const std::string& why);

  // Fuses due poses; runs a control step when one is due and returns it (else nullptr; the
  // pointer is valid until the next tick). Evaluation only: `state_override` replaces the EKF's
  // state for the mission and the controller (netpen run --truth-state), and the pose age is then
  // taken as `now`.
  const ControlStep* tick(Time now, const NavState* state_override = nullptr);
  // True when tick(now) would run a control step.
  bool control_due(Time now) const { return now >= next_control_; }

  // The low-passed specific force in the rig frame for the localizer; (0, 0, -g) before any IMU.
  const Eigen::Vector3d& gravity_hint_rig_m_s2() const { return gravity_hint_; }
  // Poses queued for delivery (at most stack.max_pending_frames).
  std::size_t pending_poses() const { return pending_.size(); }
  NavState state() const { return ekf_.initialized() ? ekf_.state() : NavState{}; }
  const std::optional<ControlStep>& last_step() const { return last_; }
  Time last_pose_stamp() const { return last_pose_stamp_; }

  const estimation::Ekf& ekf() const { return ekf_; }
  const planning::Mission& mission() const { return mission_; }
  const control::Controller& controller() const { return *controller_; }
  const model::ThrustAllocator& allocator() const { return allocator_; }
  const NavigatorStats& stats() const { return stats_; }
  const StackParams& params() const { return params_; }
  const ThrusterHealthMonitor& thruster_health() const { return thruster_health_; }
  // Every finding so far (at most kMaxHealthEvents, the oldest kept).
  const std::vector<HealthEvent>& health_events() const { return health_events_; }
  static constexpr std::size_t kMaxHealthEvents = 256;
  void set_stage_observer(StageObserver* observer) { observer_ = observer; }

 private:
  struct Pending {
    Time delivery = 0;
    RigPoseMeasurement pose;
  };
  void fuse_due_poses(Time now);
  void note(Time stamp, std::string what);
  // False when the remaining thrusters cannot make X, Y, Z, N (the previous allocator is kept).
  bool take_out_of_service(const std::vector<int>& thrusters, Time stamp, const std::string& why);

  StackParams params_;
  HealthParams health_;
  model::VehicleParams vehicle_;  // the nominal vehicle (to rebuild the allocator without a thruster)
  estimation::Ekf ekf_;
  planning::Mission mission_;
  model::ThrustAllocator allocator_;
  std::unique_ptr<control::Controller> controller_;
  bool blind_ = false;  // the last step was a blind hold (no horizontal force)
  Time control_period_;
  Time next_control_ = 0;
  double control_dt_s_;
  std::deque<Pending> pending_;
  Time last_pose_stamp_ = -1;
  double saturation_ema_ = 0.0;
  bool has_gravity_ = false;
  Time gravity_stamp_ = 0;
  Eigen::Vector3d gravity_hint_;
  std::optional<ControlStep> last_;
  NavigatorStats stats_;
  StageObserver* observer_ = nullptr;
  ThrusterHealthMonitor thruster_health_;
  DepthStuckDetector depth_stuck_;
  bool depth_was_stuck_ = false;
  Time last_imu_stamp_ = -1;
  bool imu_silent_ = false;
  std::vector<HealthEvent> health_events_;
};

// ---- the whole stack on one thread -----------------------------------------------------------

class NavigationStack {
 public:
  NavigationStack(const OnboardProfile& profile, const mapping::TagMap& map,
                  std::unique_ptr<control::Controller> controller);
  ~NavigationStack();

  void add_imu(const ImuSample& m) { navigator_.add_imu(m); }
  void add_depth(const DepthSample& m) { navigator_.add_depth(m); }
  void add_dvl(const DvlSample& m) { navigator_.add_dvl(m); }
  void add_esc(const EscTelemetry& m) { navigator_.add_esc(m); }
  DetectionFrame detect(const ImageFrame& image);
  // Localizes the frame now and queues its pose (if any) for delivery; returns the pose.
  std::optional<RigPoseMeasurement> add_detections(const DetectionFrame& frame);
  // The same with the gravity hint given (navigator().gravity_hint_rig_m_s2() as it was when the frame
  // was captured): a caller that detects on another thread localizes later with the same result, as
  // long as it adds the frame before the tick its pose is due at and in capture order.
  std::optional<RigPoseMeasurement> add_detections(const DetectionFrame& frame, const Eigen::Vector3d& gravity_hint_rig_m_s2);
  // The net inspection of one frame (profile `inspection.enabled`; otherwise nothing): the inspector
  // on the image, its detections placed with the EKF's current state (docs/inspection.md). It feeds
  // nothing back into the navigation.
  void inspect(const ImageFrame& image, const DetectionFrame& frame);
  // detect + add_detections + inspect.
  std::optional<RigPoseMeasurement> add_image(const ImageFrame& image);
  // The inspection stage, or nullptr when the profile leaves it off.
  const InspectionStage* inspection() const { return inspection_.get(); }
  const ControlStep* tick(Time now, const NavState* state_override = nullptr) {
    return navigator_.tick(now, state_override);
  }

  VisionFrontEnd& front_end() { return front_end_; }
  const VisionFrontEnd& front_end() const { return front_end_; }
  Navigator& navigator() { return navigator_; }
  const Navigator& navigator() const { return navigator_; }
  void set_stage_observer(StageObserver* observer) {
    observer_ = observer;
    navigator_.set_stage_observer(observer);
  }

 private:
  VisionFrontEnd front_end_;
  Navigator navigator_;
  std::unique_ptr<InspectionStage> inspection_;
  StageObserver* observer_ = nullptr;
};

// The profile's controller (or `override_path` when not empty), limited by the profile vehicle's
// allocator. Reads the controller file: throws io::ConfigError.
std::unique_ptr<control::Controller> make_controller(const OnboardProfile& profile,
                                                     const std::filesystem::path& override_path = {});

}  // namespace netpen::onboard
