#include "netpen/onboard/navigation_stack.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "netpen/control/load.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/planning/net_boundary.hpp"

namespace netpen::onboard {
namespace {

// Brackets a stage for the observer (no-op without one).
class StageScope {
 public:
  StageScope(StageObserver* o, Stage s) : o_(o), s_(s) {
    if (o_) o_->enter(s_);
  }
  ~StageScope() {
    if (o_) o_->leave(s_);
  }
  StageScope(const StageScope&) = delete;
  StageScope& operator=(const StageScope&) = delete;

 private:
  StageObserver* o_;
  Stage s_;
};

void validate(const StackParams& p) {
  if (!(p.control_hz > 0.0) || !std::isfinite(p.control_hz)) throw std::invalid_argument("stack.control_hz must be > 0");
  if (!(p.gravity_hint_time_constant_s >= 0.0) || !std::isfinite(p.gravity_hint_time_constant_s)) {
    throw std::invalid_argument("stack.gravity_hint_time_constant_s must be >= 0");
  }
  if (!(p.saturation_time_constant_s > 0.0) || !std::isfinite(p.saturation_time_constant_s)) {
    throw std::invalid_argument("stack.saturation_time_constant_s must be > 0");
  }
  if (!(p.saturation_level > 0.0 && p.saturation_level <= 1.0)) {
    throw std::invalid_argument("stack.saturation_level must be in (0, 1]");
  }
  if (p.max_pending_frames < 1) throw std::invalid_argument("stack.max_pending_frames must be >= 1");
}

}  // namespace

// ---- VisionFrontEnd ----------------------------------------------------------------------------

VisionFrontEnd::VisionFrontEnd(const OnboardProfile& profile, const mapping::TagMap& map)
    : cameras_(profile.cameras),
      detector_(profile.detector),
      localizer_(map, profile.cameras, profile.localizer),
      reject_frozen_(profile.health.reject_frozen_frames) {
  if (cameras_.empty()) throw std::invalid_argument("onboard profile has no camera");
}

DetectionFrame VisionFrontEnd::detect(const ImageFrame& image) {
  DetectionFrame f;
  f.capture_stamp = image.capture_stamp;
  f.delivery_stamp = image.delivery_stamp;
  f.camera_index = image.camera_index;
  if (image.camera_index < 0 || static_cast<std::size_t>(image.camera_index) >= cameras_.size()) return f;
  const vision::CameraModel& cam = cameras_[static_cast<std::size_t>(image.camera_index)];
  if (image.image.width != cam.intrinsics().width_px || image.image.height != cam.intrinsics().height_px) return f;
  // A camera that re-sends its last image (a frozen pipeline) says nothing new: no tags, so no
  // pose, so the FSM's pose-age guard sees the camera as lost. Real images differ in their noise.
  if (reject_frozen_ && freeze_.frozen(image.image)) {
    ++frames_frozen_;
    return f;
  }
  f.tags = detector_.track(image.image, &cam);
  return f;
}

std::optional<RigPoseMeasurement> VisionFrontEnd::localize(const DetectionFrame& frame,
                                                           const Eigen::Vector3d& gravity_hint_rig_m_s2) {
  localizer_.set_gravity_hint(gravity_hint_rig_m_s2);
  return localizer_.localize(frame);
}

// ---- Navigator -----------------------------------------------------------------------------------

Navigator::Navigator(const OnboardProfile& profile, std::unique_ptr<control::Controller> controller)
    : params_(profile.stack),
      health_(profile.health),
      vehicle_(profile.vehicle),
      ekf_(profile.ekf),
      mission_(planning::NetBoundary::from_net_spec(profile.net), profile.mission, profile.tank),
      allocator_(profile.vehicle.geometry, profile.vehicle.t200, profile.vehicle.allocation),
      controller_(std::move(controller)),
      control_period_(0),
      control_dt_s_(0.0),
      gravity_hint_(0.0, 0.0, -profile.ekf.gravity_m_s2),
      thruster_health_(profile.health.thrusters, profile.vehicle.t200),
      depth_stuck_(profile.health.depth_stuck_samples, profile.health.depth_stuck_min_vertical_speed_m_s) {
  validate(params_);
  validate(health_);
  if (!controller_) throw std::invalid_argument("Navigator needs a controller");
  control_period_ = period_from_hz(params_.control_hz);
  control_dt_s_ = 1.0 / params_.control_hz;
}

void Navigator::add_imu(const ImuSample& m) {
  if (m.stamp > last_imu_stamp_) last_imu_stamp_ = m.stamp;
  {
    StageScope s(observer_, Stage::kEkf);
    ekf_.add_imu(m);
  }
  // Gravity hint: the specific force in the rig frame, low-passed. A non-finite sample is skipped
  // (the EKF counts it); the hint keeps its last good value.
  if (!m.accel_m_s2.allFinite()) return;
  const estimation::EkfParams& ep = ekf_.params();
  const Eigen::Vector3d f_rig =
      ep.rig_pose.X_BG.linear().transpose() * (ep.imu.X_BI.linear() * m.accel_m_s2);
  const double tau = params_.gravity_hint_time_constant_s;
  if (!has_gravity_ || tau == 0.0) {
    gravity_hint_ = f_rig;
  } else {
    const double dt = to_seconds(m.stamp - gravity_stamp_);
    if (dt > 0.0) gravity_hint_ += (1.0 - std::exp(-dt / tau)) * (f_rig - gravity_hint_);
  }
  has_gravity_ = true;
  gravity_stamp_ = m.stamp;
}

void Navigator::add_depth(const DepthSample& m) {
  // A pressure sensor that repeats its raw value bit for bit, sample after sample, has stopped
  // measuring (its noise alone would change the last digits): not fused until it changes.
  double vz = std::nan("");
  if (ekf_.initialized()) {
    const NavState x = ekf_.state();
    vz = (x.q_WB * x.v_B_m_s).z();
  }
  const bool stuck = depth_stuck_.stuck(m, vz);
  if (stuck != depth_was_stuck_) {
    note(m.stamp, stuck ? "depth sensor stuck: the same raw value for " + std::to_string(health_.depth_stuck_samples) +
                              " samples; depth not fused"
                        : "depth sensor changing again; depth fused");
    depth_was_stuck_ = stuck;
  }
  if (stuck) {
    ++stats_.depth_rejected_stuck;
    return;
  }
  StageScope s(observer_, Stage::kEkf);
  ekf_.add_depth(m);
}

void Navigator::add_esc(const EscTelemetry& m) {
  ++stats_.esc_samples;
  const std::vector<int> newly = thruster_health_.add_telemetry(m);
  if (!newly.empty()) take_out_of_service(newly, m.stamp, "ESC telemetry: shaft speed far below the command");
}

void Navigator::mark_thruster_failed(int index, Time stamp, const std::string& why) {
  if (index < 0 || index >= kThrusterCount) {
    throw std::out_of_range("no thruster " + std::to_string(index + 1) + " (1.." + std::to_string(kThrusterCount) + ")");
  }
  thruster_health_.mark_failed(index);
  if (!take_out_of_service({index}, stamp, why)) {
    std::string out;
    for (int i = 0; i < kThrusterCount; ++i) {
      if (thruster_health_.failed()[static_cast<std::size_t>(i)]) out += " M" + std::to_string(i + 1);
    }
    throw std::invalid_argument("the thrusters left without" + out + " cannot produce X, Y, Z and N");
  }
}

bool Navigator::take_out_of_service(const std::vector<int>& thrusters, Time stamp, const std::string& why) {
  for (int i : thrusters) {
    ++stats_.thrusters_failed;
    note(stamp, "thruster M" + std::to_string(i + 1) + " marked failed (" + why + ")");
  }
  if (!health_.thrusters.reallocate) {
    note(stamp, "reallocation off (health.thrusters.reallocate: false): the allocator keeps every thruster");
    return true;
  }
  model::AllocatorParams ap = vehicle_.allocation;
  ap.failed = thruster_health_.failed();
  try {
    allocator_ = model::ThrustAllocator(vehicle_.geometry, vehicle_.t200, ap);
  } catch (const std::invalid_argument& e) {
    // The rest cannot make X, Y, Z and N: keep the allocator that still can (a monitor's finding
    // must not stop the stack; the operator's declaration is refused by mark_thruster_failed).
    note(stamp, std::string("cannot reallocate: ") + e.what() + "; the allocator keeps its previous thrusters");
    return false;
  }
  std::string out;
  for (int i = 0; i < kThrusterCount; ++i) {
    if (ap.failed[static_cast<std::size_t>(i)]) out += (out.empty() ? "M" : ", M") + std::to_string(i + 1);
  }
  note(stamp, "allocator reallocated without " + out);
  return true;
}

void Navigator::note(Time stamp, std::string what) {
  if (health_events_.size() < kMaxHealthEvents) health_events_.push_back({stamp, std::move(what)});
}

void Navigator::add_dvl(const DvlSample& m) {
  StageScope s(observer_, Stage::kEkf);
  ekf_.add_dvl(m);
}

void Navigator::add_pose(const RigPoseMeasurement& pose) {
  ++stats_.poses_queued;
  if (!pending_.empty() && pose.delivery_stamp < pending_.back().delivery) ++stats_.poses_out_of_order;
  if (static_cast<int>(pending_.size()) >= params_.max_pending_frames) {
    pending_.pop_front();
    ++stats_.poses_dropped_queue_full;
  }
  pending_.push_back({pose.delivery_stamp, pose});
}

void Navigator::fuse_due_poses(Time now) {
  while (!pending_.empty() && pending_.front().delivery <= now) {
    const Pending p = std::move(pending_.front());
    pending_.pop_front();
    {
      StageScope s(observer_, Stage::kEkf);
      ekf_.add_rig_pose(p.pose);
    }
    ++stats_.poses_delivered;
    last_pose_stamp_ = p.pose.capture_stamp;
  }
}

const ControlStep* Navigator::tick(Time now, const NavState* state_override) {
  fuse_due_poses(now);
  if (now < next_control_) return nullptr;
  // Skip whole periods if the caller jumped ahead, keeping the grid aligned to 0.
  next_control_ += control_period_ * ((now - next_control_) / control_period_ + 1);

  ControlStep step;
  step.stamp = now;
  {
    StageScope s(observer_, Stage::kEkf);
    step.nav = state();
    // With no sample for longer than a control period (IMU and depth silent, no camera), the newest
    // fused state is stale: control on the estimate propagated to now, whose covariance has grown
    // with the time since, so that the FSM's covariance guards see it.
    if (step.nav.valid && now - step.nav.stamp > control_period_) {
      const NavState predicted = ekf_.predict_to(now);
      if (predicted.valid) step.nav = predicted;
    }
  }
  if (state_override) step.nav = *state_override;
  step.last_pose_stamp = state_override ? now : last_pose_stamp_;

  planning::MissionInput in;
  in.now = now;
  in.nav = step.nav;
  in.last_pose_stamp = step.last_pose_stamp;
  in.thruster_saturation_fraction = saturation_ema_;
  // IMU watchdog: without it the EKF coasts on a constant-velocity model, so the FSM holds.
  const bool silent = health_.imu_timeout_s > 0.0 && last_imu_stamp_ >= 0 && !state_override &&
                      to_seconds(now - last_imu_stamp_) > health_.imu_timeout_s;
  if (silent != imu_silent_) {
    if (silent) ++stats_.imu_timeouts;
    note(now, silent ? "IMU silent for more than " + std::to_string(health_.imu_timeout_s) + " s" : "IMU back");
    imu_silent_ = silent;
  }
  if (silent) {
    in.sensors_ok = false;
    in.sensors_problem = "IMU silent for " + std::to_string(to_seconds(now - last_imu_stamp_)) + " s (> imu_timeout_s " +
                         std::to_string(health_.imu_timeout_s) + ")";
  }
  {
    StageScope s(observer_, Stage::kMission);
    step.mission = mission_.step(in);
  }
  {
    StageScope s(observer_, Stage::kControl);
    if (step.mission.reference_valid && step.nav.valid) {
      const bool blind = !step.mission.horizontal_control;
      if (blind != blind_) {
        std::ostringstream what;
        if (blind) {
          ++stats_.blind_holds;
          const double level = mission_.params().localization.blind_hold_position_cov_trace_m2;
          what << "blind hold: ";
          if (!in.sensors_ok) {
            what << in.sensors_problem;
          } else {
            what << "position covariance trace " << step.mission.position_cov_trace_m2
                 << " m^2 > blind_hold_position_cov_trace_m2 " << level;
          }
          what << "; no horizontal force, depth and heading held";
        } else {
          // The horizontal axes' integrators and observers saw outputs that were not applied.
          controller_->reset_axes({true, true, false, false});
          what << "blind hold over: position covariance trace " << step.mission.position_cov_trace_m2
               << " m^2; horizontal control back";
        }
        note(now, what.str());
        blind_ = blind;
      }
      step.control = controller_->compute(step.nav, step.mission.reference, control_dt_s_);
      step.tau_B = step.control.tau_B;
      if (blind) {
        step.tau_B[0] = 0.0;
        step.tau_B[1] = 0.0;
        ++stats_.blind_hold_steps;
      }
    } else {
      controller_->reset();
      ++stats_.controller_resets;
    }
    if (params_.actuation == ActuationPath::kArduSubRc) {
      // The output read as stick offsets in us (StackParams::actuation): RC3 throttle is up, Z down.
      const double full = params_.rc_full_stick_us;
      const auto ch = [&](double offset_us) { return 1500.0 + std::clamp(offset_us, -full, full); };
      step.rc_us[2] = ch(-step.tau_B[2]);
      step.rc_us[3] = ch(step.tau_B[3]);
      step.rc_us[4] = ch(step.tau_B[0]);
      step.rc_us[5] = ch(step.tau_B[1]);
      for (int k : {2, 3, 4, 5}) {
        step.saturated = step.saturated || std::abs(step.rc_us[static_cast<std::size_t>(k)] - 1500.0) >= params_.saturation_level * full;
      }
    } else {
      step.commands = allocator_.allocate(step.tau_B);
    }
  }
  thruster_health_.set_commands(now, step.commands);
  for (double c : step.commands) step.saturated = step.saturated || std::abs(c) >= params_.saturation_level;
  // Euler step of the moving average (memory saturation_time_constant_s), as the FSM's guard reads it.
  const double alpha = std::min(1.0, control_dt_s_ / params_.saturation_time_constant_s);
  saturation_ema_ += alpha * ((step.saturated ? 1.0 : 0.0) - saturation_ema_);
  step.saturation_fraction = saturation_ema_;
  ++stats_.control_steps;
  last_ = std::move(step);
  return &*last_;
}

// ---- NavigationStack -----------------------------------------------------------------------------

NavigationStack::NavigationStack(const OnboardProfile& profile, const mapping::TagMap& map,
                                 std::unique_ptr<control::Controller> controller)
    : front_end_(profile, map), navigator_(profile, std::move(controller)) {
  if (profile.inspection.enabled) {
    const auto& depths = profile.mission.depths_m;
    std::vector<std::array<Eigen::Vector3d, 4>> tags_W;
    for (const mapping::MapTag& t : map.all_tags()) {
      std::array<Eigen::Vector3d, 4> c;
      for (int i = 0; i < 4; ++i) c[static_cast<std::size_t>(i)] = t.X_WT * tag_corner_in_tag(i, t.size_m);
      tags_W.push_back(c);
    }
    inspection_ = std::make_unique<InspectionStage>(
        profile.inspection, profile.cameras.at(static_cast<std::size_t>(profile.inspection.camera_index)), profile.net,
        *std::min_element(depths.begin(), depths.end()), *std::max_element(depths.begin(), depths.end()),
        std::move(tags_W));
  }
}

NavigationStack::~NavigationStack() = default;

void NavigationStack::inspect(const ImageFrame& image, const DetectionFrame& frame) {
  if (!inspection_) return;
  StageScope s(observer_, Stage::kInspect);
  inspection_->add_frame(image, frame, navigator_.state());
}

std::optional<RigPoseMeasurement> NavigationStack::add_image(const ImageFrame& image) {
  const DetectionFrame frame = detect(image);
  std::optional<RigPoseMeasurement> pose = add_detections(frame);
  inspect(image, frame);
  return pose;
}

DetectionFrame NavigationStack::detect(const ImageFrame& image) {
  StageScope s(observer_, Stage::kDetect);
  return front_end_.detect(image);
}

std::optional<RigPoseMeasurement> NavigationStack::add_detections(const DetectionFrame& frame) {
  return add_detections(frame, navigator_.gravity_hint_rig_m_s2());
}

std::optional<RigPoseMeasurement> NavigationStack::add_detections(const DetectionFrame& frame,
                                                                  const Eigen::Vector3d& gravity_hint_rig_m_s2) {
  std::optional<RigPoseMeasurement> pose;
  {
    StageScope s(observer_, Stage::kLocalize);
    pose = front_end_.localize(frame, gravity_hint_rig_m_s2);
  }
  if (pose) navigator_.add_pose(*pose);
  return pose;
}

std::unique_ptr<control::Controller> make_controller(const OnboardProfile& profile,
                                                     const std::filesystem::path& override_path) {
  const std::filesystem::path path = override_path.empty() ? profile.controller_path : override_path;
  const model::ThrustAllocator allocator(profile.vehicle.geometry, profile.vehicle.t200, profile.vehicle.allocation);
  return control::load_controller(path, control::WrenchLimiter::from_allocator(allocator));
}

}  // namespace netpen::onboard
