// onboard::Navigator / NavigationStack: the glue that used to live inline in the SIL runner, tested
// against hand derivations on synthetic messages (no simulator is linked: the test links `onboard`).
#include <cmath>

#include <gtest/gtest.h>

#include "netpen/control/controller.hpp"
#include "netpen/core/angles.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/onboard/profile.hpp"

namespace netpen::onboard {
namespace {

OnboardProfile tank_profile() { return load_onboard_profile(std::string(NETPEN_CONFIG_DIR) + "/onboard/tank.yaml"); }

// A controller that demands a fixed wrench, so allocation and saturation are predictable.
class FixedWrench final : public control::Controller {
 public:
  FixedWrench(control::WrenchLimiter limiter, Wrench4 tau) : Controller(std::move(limiter)), tau_(tau) {}
  control::ControlOutput compute(const NavState&, const Reference&, double) override {
    ++calls;
    control::ControlOutput o;
    o.tau_B = tau_;
    return o;
  }
  void reset() override { ++resets; }
  void reset_axes(const std::array<bool, 4>& axes) override {
    ++axis_resets;
    last_axes = axes;
  }
  std::string name() const override { return "fixed"; }
  int calls = 0, resets = 0, axis_resets = 0;
  std::array<bool, 4> last_axes{};

 private:
  Wrench4 tau_;
};

std::unique_ptr<FixedWrench> fixed(const OnboardProfile& p, const Wrench4& tau) {
  const model::ThrustAllocator a(p.vehicle.geometry, p.vehicle.t200, p.vehicle.allocation);
  return std::make_unique<FixedWrench>(control::WrenchLimiter::from_allocator(a), tau);
}

ImuSample imu_at(Time t, const Eigen::Vector3d& f) {
  ImuSample m;
  m.stamp = t;
  m.accel_m_s2 = f;
  return m;
}

TEST(Navigator, GravityHintIsAFirstOrderLowPassOfTheSpecificForce) {
  OnboardProfile p = tank_profile();
  p.stack.gravity_hint_time_constant_s = 0.5;
  Navigator nav(p, fixed(p, Wrench4::Zero()));
  // Before any IMU sample: level, (0, 0, -g).
  EXPECT_EQ(nav.gravity_hint_rig_m_s2(), Eigen::Vector3d(0, 0, -p.ekf.gravity_m_s2));
  const Eigen::Vector3d level(0, 0, -9.81), tilted(1.0, 0, -9.81);
  nav.add_imu(imu_at(0, level));
  EXPECT_EQ(nav.gravity_hint_rig_m_s2(), level);  // the first sample initialises the filter
  // A step to `tilted` held for one time constant at 200 Hz: the response is 1 - e^-1 of the step
  // (the discrete filter with a = 1 - exp(-dt/tau) is exact for a held input).
  const Time dt = from_seconds(0.005);
  Time t = 0;
  for (int k = 0; k < 100; ++k) nav.add_imu(imu_at(t += dt, tilted));
  EXPECT_NEAR(nav.gravity_hint_rig_m_s2().x(), 1.0 - std::exp(-1.0), 1e-12);
  EXPECT_DOUBLE_EQ(nav.gravity_hint_rig_m_s2().z(), -9.81);
  // A non-finite sample is ignored.
  nav.add_imu(imu_at(t += dt, Eigen::Vector3d(NAN, 0, 0)));
  EXPECT_TRUE(nav.gravity_hint_rig_m_s2().allFinite());
}

TEST(Navigator, GravityHintWithoutFilteringIsTheLatestSample) {
  OnboardProfile p = tank_profile();
  p.stack.gravity_hint_time_constant_s = 0.0;
  Navigator nav(p, fixed(p, Wrench4::Zero()));
  nav.add_imu(imu_at(0, Eigen::Vector3d(0, 0, -9.81)));
  nav.add_imu(imu_at(from_seconds(0.005), Eigen::Vector3d(0.3, -0.2, -9.7)));
  EXPECT_EQ(nav.gravity_hint_rig_m_s2(), Eigen::Vector3d(0.3, -0.2, -9.7));
}

TEST(Navigator, ControlRunsOnAGridAlignedToZeroAtTheConfiguredRate) {
  OnboardProfile p = tank_profile();
  p.stack.control_hz = 50.0;
  Navigator nav(p, fixed(p, Wrench4::Zero()));
  int steps = 0;
  Time last = -1;
  for (Time t = 0; t < from_seconds(1.0); t += from_seconds(0.001)) {
    if (const ControlStep* s = nav.tick(t)) {
      if (last >= 0) {
        EXPECT_EQ(s->stamp - last, from_seconds(0.02));
      }
      last = s->stamp;
      ++steps;
    }
  }
  EXPECT_EQ(steps, 50);
  // A caller that jumps ahead gets one step, and the grid stays aligned.
  EXPECT_NE(nav.tick(from_seconds(1.5)), nullptr);
  EXPECT_EQ(nav.tick(from_seconds(1.51)), nullptr);
  EXPECT_NE(nav.tick(from_seconds(1.52)), nullptr);
}

TEST(Navigator, WithoutLocalizationTheControllerIsResetAndTheWrenchIsZero) {
  OnboardProfile p = tank_profile();
  auto c = fixed(p, Wrench4(20, 0, 0, 0));
  FixedWrench* raw = c.get();
  Navigator nav(p, std::move(c));
  for (int k = 0; k < 10; ++k) {
    const ControlStep* s = nav.tick(from_seconds(0.1 * k));
    ASSERT_NE(s, nullptr);
    EXPECT_FALSE(s->mission.reference_valid);
    EXPECT_EQ(s->tau_B, Wrench4::Zero());
    for (double cmd : s->commands) EXPECT_EQ(cmd, 0.0);
  }
  EXPECT_EQ(raw->calls, 0);
  EXPECT_EQ(raw->resets, 10);
  EXPECT_EQ(nav.stats().controller_resets, 10);
}

// The mission's blind hold (docs/mission-fsm.md): poses stop, the FSM holds, the dead-reckoned
// covariance grows past blind_hold_position_cov_trace_m2 and the stack commands no horizontal
// force while depth and heading keep the controller's output; when poses return the horizontal axes'
// controller state is cleared once and the full wrench comes back.
TEST(Navigator, BlindHoldZeroesTheHorizontalWrenchAndResetsThoseAxesOnReturn) {
  OnboardProfile p = tank_profile();
  const Wrench4 demand(20, 10, 5, 1);
  auto c = fixed(p, demand);
  FixedWrench* raw = c.get();
  Navigator nav(p, std::move(c));
  const Pose3 X_WB = make_pose(Eigen::Matrix3d(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ())),
                               Eigen::Vector3d(1.30, 0.85, 0.10));
  const Pose3 X_WG = X_WB * p.ekf.rig_pose.X_BG;
  auto pose_at = [&](Time t) {
    RigPoseMeasurement m;
    m.capture_stamp = m.delivery_stamp = t;
    m.covariance = Matrix6d::Identity() * 1e-6;
    m.X_WG = X_WG;
    return m;
  };
  int full = 0, blind = 0, blind_before_hold = 0;
  bool saw_hold = false;
  for (Time t = 0; t <= from_seconds(30.0); t += from_seconds(0.05)) {
    const double ts = to_seconds(t);
    const bool poses = ts < 8.0 || ts >= 22.0;  // 14 s without a pose in between
    if (poses && (t % from_seconds(0.1)) == 0) nav.add_pose(pose_at(t));
    const ControlStep* s = nav.tick(t);
    if (!s || !s->mission.reference_valid) continue;
    saw_hold = saw_hold || s->mission.state == planning::MissionState::kHold;
    if (s->mission.horizontal_control) {
      ++full;
      EXPECT_EQ(s->tau_B, demand) << ts;
    } else {
      ++blind;
      if (!saw_hold) ++blind_before_hold;
      EXPECT_EQ(s->tau_B, Wrench4(0, 0, demand[2], demand[3])) << ts;
    }
  }
  EXPECT_TRUE(saw_hold);
  EXPECT_GT(blind, 20);
  EXPECT_GT(full, 20);
  EXPECT_EQ(blind_before_hold, 0);
  // One spell while the poses are gone; without an IMU the first interval between returning poses
  // may grow the trace past the threshold once more (one more short spell), never more.
  EXPECT_GE(nav.stats().blind_holds, 1);
  EXPECT_LE(nav.stats().blind_holds, 2);
  EXPECT_EQ(nav.stats().blind_hold_steps, blind);
  EXPECT_EQ(raw->axis_resets, nav.stats().blind_holds);
  EXPECT_EQ(raw->last_axes, (std::array<bool, 4>{true, true, false, false}));
  int notes = 0;
  for (const auto& e : nav.health_events()) notes += e.what.rfind("blind hold", 0) == 0;
  EXPECT_EQ(notes, 2 * nav.stats().blind_holds);
  // Turned off: the same run never goes blind.
  OnboardProfile q = p;
  q.mission.localization.blind_hold_position_cov_trace_m2 = 0.0;
  Navigator off(q, fixed(q, demand));
  for (Time t = 0; t <= from_seconds(30.0); t += from_seconds(0.05)) {
    const double ts = to_seconds(t);
    if ((ts < 8.0 || ts >= 22.0) && (t % from_seconds(0.1)) == 0) off.add_pose(pose_at(t));
    if (const ControlStep* s = off.tick(t)) {
      EXPECT_TRUE(s->mission.horizontal_control);
    }
  }
  EXPECT_EQ(off.stats().blind_holds, 0);
}

TEST(Navigator, PosesWaitForTheirDeliveryStampAndSetThePoseAge) {
  OnboardProfile p = tank_profile();
  Navigator nav(p, fixed(p, Wrench4::Zero()));
  RigPoseMeasurement pose;
  pose.capture_stamp = from_seconds(1.0);
  pose.delivery_stamp = from_seconds(1.1);
  pose.covariance = Matrix6d::Identity() * 1e-4;
  pose.X_WG = make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.0, 0.5, 0.3));
  nav.add_pose(pose);
  nav.tick(from_seconds(1.099));
  EXPECT_EQ(nav.stats().poses_delivered, 0);
  EXPECT_EQ(nav.last_pose_stamp(), -1);
  EXPECT_EQ(nav.ekf().stats().of(estimation::Sensor::kRigPose).received, 0);
  nav.tick(from_seconds(1.1));
  EXPECT_EQ(nav.stats().poses_delivered, 1);
  EXPECT_EQ(nav.last_pose_stamp(), pose.capture_stamp);
  EXPECT_EQ(nav.ekf().stats().of(estimation::Sensor::kRigPose).received, 1);
}

TEST(Navigator, TheDeliveryQueueIsBoundedAndDropsTheOldest) {
  OnboardProfile p = tank_profile();
  p.stack.max_pending_frames = 2;
  Navigator nav(p, fixed(p, Wrench4::Zero()));
  for (int k = 0; k < 3; ++k) {
    RigPoseMeasurement pose;
    pose.capture_stamp = from_seconds(0.05 * k);
    pose.delivery_stamp = pose.capture_stamp + from_seconds(10.0);
    nav.add_pose(pose);
  }
  EXPECT_EQ(nav.stats().poses_queued, 3);
  EXPECT_EQ(nav.stats().poses_dropped_queue_full, 1);
  nav.tick(from_seconds(20.0));
  EXPECT_EQ(nav.stats().poses_delivered, 2);
  EXPECT_EQ(nav.last_pose_stamp(), from_seconds(0.1));  // the two newest were kept
}

TEST(Navigator, SaturationFractionIsAnEulerMovingAverageOfSaturatedSteps) {
  OnboardProfile p = tank_profile();
  p.stack.control_hz = 50.0;
  p.stack.saturation_time_constant_s = 1.0;
  // Truth-state override: a valid state, so the mission gives a reference once started; the
  // controller then demands far more surge than the thrusters have.
  Navigator nav(p, fixed(p, Wrench4(1000, 0, 0, 0)));
  NavState s;
  s.valid = true;
  s.p_WB_m = Eigen::Vector3d(1.3, 0.85, 0.1);
  s.q_WB = quaternion_from_rpy(0, 0, -kPi / 2);
  s.covariance = Eigen::Matrix<double, 12, 12>::Identity() * 1e-6;
  double expected = 0.0;
  int saturated_steps = 0;
  for (int k = 0; k < 200; ++k) {
    s.stamp = from_seconds(0.02 * k);
    const ControlStep* st = nav.tick(s.stamp, &s);
    ASSERT_NE(st, nullptr);
    const double a = 0.02 / 1.0;
    expected += a * ((st->saturated ? 1.0 : 0.0) - expected);
    saturated_steps += st->saturated;
    EXPECT_DOUBLE_EQ(st->saturation_fraction, expected);
    if (st->saturated) {
      double m = 0;
      for (double c : st->commands) m = std::max(m, std::abs(c));
      EXPECT_GE(m, p.stack.saturation_level);
    }
  }
  EXPECT_GT(saturated_steps, 50) << "the mission never handed the controller a reference";
}

TEST(Navigator, RejectsUnusableStackParameters) {
  OnboardProfile p = tank_profile();
  p.stack.max_pending_frames = 0;
  EXPECT_THROW(Navigator(p, fixed(p, Wrench4::Zero())), std::invalid_argument);
  p = tank_profile();
  p.stack.saturation_time_constant_s = 0.0;
  EXPECT_THROW(Navigator(p, fixed(p, Wrench4::Zero())), std::invalid_argument);
  p = tank_profile();
  EXPECT_THROW(Navigator(p, nullptr), std::invalid_argument);
}

TEST(VisionFrontEnd, AnImageOfTheWrongSizeOrCameraGivesNoTagsButKeepsTheStamps) {
  OnboardProfile p = tank_profile();
  mapping::TagMap map;
  map.bodies.push_back({});
  map.bodies[0].tags.push_back(mapping::MapTag{0, 0.08, Pose3::Identity()});
  VisionFrontEnd fe(p, map);
  ImageFrame img;
  img.capture_stamp = 5;
  img.delivery_stamp = 7;
  img.image.width = 10;
  img.image.height = 10;
  img.image.pixels.assign(100, 128);
  DetectionFrame f = fe.detect(img);
  EXPECT_TRUE(f.tags.empty());
  EXPECT_EQ(f.capture_stamp, 5);
  EXPECT_EQ(f.delivery_stamp, 7);
  img.camera_index = 3;  // no such camera
  f = fe.detect(img);
  EXPECT_TRUE(f.tags.empty());
  EXPECT_EQ(f.camera_index, 3);
  // A frame without tags localizes to nothing.
  EXPECT_FALSE(fe.localize(f, Eigen::Vector3d(0, 0, -9.81)).has_value());
}

}  // namespace
}  // namespace netpen::onboard
