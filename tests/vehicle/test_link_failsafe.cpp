#include <gtest/gtest.h>

#include "netpen/vehicle/command_sequencer.hpp"
#include "netpen/vehicle/link_failsafe.hpp"

using namespace netpen;
using namespace netpen::vehicle;

namespace {
FailsafeTimings timings() {
  FailsafeTimings t;
  t.heartbeat_timeout_s = 3.0;
  t.hold_s = 5.0;
  t.surface_s = 10.0;
  t.camera_timeout_s = 2.0;
  return t;
}
}  // namespace

TEST(LinkFailsafe, HeartbeatLossGoesHoldSurfaceStoppedAtTheConfiguredTimes) {
  LinkFailsafe fs(timings());
  EventLog log;
  fs.start(0);
  for (Time t = 0; t <= from_seconds(30.0); t += from_seconds(0.01)) {
    if (t <= from_seconds(4.0) && t % kNanosecondsPerSecond == 0) fs.on_vehicle_heartbeat(t, true, kModeManual, log);
    fs.on_gcs_heartbeat(t, true);
    fs.on_camera_frame(t, log);
    fs.tick(t, log);
  }
  ASSERT_EQ(log.count("failsafe_hold"), 1u);
  const auto at = [&](const std::string& kind) {
    for (const Event& e : log.events()) {
      if (e.kind == kind) return to_seconds(e.stamp);
    }
    return -1.0;
  };
  EXPECT_NEAR(at("failsafe_hold"), 7.0, 0.011);      // last heartbeat 4 s + 3 s
  EXPECT_NEAR(at("failsafe_surface"), 12.0, 0.011);  // + hold_s
  EXPECT_NEAR(at("failsafe_stopped"), 22.0, 0.011);  // + surface_s
  EXPECT_EQ(fs.state(), FailsafeState::kStopped);
  EXPECT_NE(fs.cause().find("vehicle_heartbeat_lost"), std::string::npos);
}

TEST(LinkFailsafe, TheVehiclesOwnFailsafesAndUnsentHeartbeatsEnterHold) {
  {
    LinkFailsafe fs(timings());
    EventLog log;
    fs.on_vehicle_heartbeat(0, true, kModeManual, log);
    fs.start(0);
    fs.on_vehicle_heartbeat(from_seconds(1.0), false, kModeManual, log);  // uncommanded disarm
    EXPECT_EQ(fs.state(), FailsafeState::kHold);
    EXPECT_NE(fs.cause().find("vehicle_disarmed"), std::string::npos);
  }
  {
    LinkFailsafe fs(timings());
    EventLog log;
    fs.on_vehicle_heartbeat(0, true, kModeManual, log);
    fs.start(0);
    fs.expect_disarm();
    fs.on_vehicle_heartbeat(from_seconds(1.0), false, kModeManual, log);  // commanded: fine
    EXPECT_EQ(fs.state(), FailsafeState::kNominal);
    fs.expect_mode(kModeManual);
    fs.on_vehicle_heartbeat(from_seconds(2.0), false, kModeSurface, log);
    EXPECT_EQ(fs.state(), FailsafeState::kHold);
    EXPECT_NE(fs.cause().find("MANUAL -> SURFACE"), std::string::npos);
  }
  {
    LinkFailsafe fs(timings());
    EventLog log;
    fs.start(0);
    fs.on_statustext(from_seconds(1.0), 2, "GCS Failsafe Cleared", log);
    EXPECT_EQ(fs.state(), FailsafeState::kNominal);
    fs.on_statustext(from_seconds(1.0), 2, "Leak Detected", log);
    EXPECT_EQ(fs.state(), FailsafeState::kHold);
  }
  {
    LinkFailsafe fs(timings());
    EventLog log;
    fs.start(0);
    for (Time t = 0; t <= from_seconds(5.0); t += from_seconds(0.1)) {
      fs.on_vehicle_heartbeat(t, false, 0, log);
      fs.on_gcs_heartbeat(t, t < from_seconds(1.0));
      fs.on_camera_frame(t, log);
      fs.tick(t, log);
    }
    EXPECT_EQ(fs.state(), FailsafeState::kHold);
    EXPECT_NE(fs.cause().find("gcs_heartbeat_not_sent"), std::string::npos);
  }
}

TEST(LinkFailsafe, CameraLossIsCountedAndLoggedButChangesNoState) {
  LinkFailsafe fs(timings());
  EventLog log;
  fs.start(0);
  for (Time t = 0; t <= from_seconds(10.0); t += from_seconds(0.05)) {
    fs.on_vehicle_heartbeat(t, false, 0, log);
    fs.on_gcs_heartbeat(t, true);
    if (t < from_seconds(3.0) || t > from_seconds(8.0)) fs.on_camera_frame(t, log);
    fs.tick(t, log);
  }
  EXPECT_EQ(fs.state(), FailsafeState::kNominal);
  EXPECT_EQ(fs.stats().camera_losses, 1u);
  EXPECT_EQ(log.count("camera_lost"), 1u);
  EXPECT_EQ(log.count("camera_restored"), 1u);
}
