// ArduSubEmulator: what a GCS sees (ACKs, heartbeats, telemetry, STATUSTEXTs) and what the motors get,
// step by step on a scripted boot clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "gcs_frames.hpp"

namespace netpen::simvehicle {
namespace {

using namespace testing;

constexpr Time kMs = 1'000'000;

SensorView sensors(Time t, double depth_m = 1.0) {
  SensorView s;
  s.imu = ImuSample{t, Eigen::Vector3d(0.01, -0.02, 0.5), Eigen::Vector3d(0.1, -0.2, -9.80665)};
  s.depth = DepthSample{t, depth_m};
  s.attitude_valid = true;
  return s;
}

// Steps the emulator every ms from t0 to t1 (exclusive), collecting what it sends.
std::vector<mavlink::Frame> run(ArduSubEmulator& e, Time t0, Time t1, double depth_m = 1.0) {
  std::vector<mavlink::Frame> out;
  for (Time t = t0; t < t1; t += kMs) {
    auto f = e.step(t, sensors(t, depth_m));
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

std::optional<mavlink::CommandAck> ack_of(const std::vector<mavlink::Frame>& frames, std::uint16_t cmd) {
  for (const auto& a : all_of<mavlink::CommandAck>(frames)) {
    if (a.command == cmd) return a;
  }
  return std::nullopt;
}

bool armed_in_last_heartbeat(const std::vector<mavlink::Frame>& frames) {
  const auto hbs = all_of<mavlink::Heartbeat>(frames);
  EXPECT_FALSE(hbs.empty());
  return !hbs.empty() && (hbs.back().base_mode & 128) != 0;
}

TEST(Emulator, HeartbeatIdentifiesAnArduSubAtOneHertz) {
  ArduSubEmulator e{ArduSubParams{}};
  const auto out = run(e, 0, 3000 * kMs);
  const auto hbs = all_of<mavlink::Heartbeat>(out);
  ASSERT_EQ(hbs.size(), 3u);
  EXPECT_EQ(hbs[0].type, 12);      // MAV_TYPE_SUBMARINE
  EXPECT_EQ(hbs[0].autopilot, 3);  // ARDUPILOTMEGA
  EXPECT_EQ(hbs[0].custom_mode, 19u);  // boots in MANUAL
  EXPECT_EQ(hbs[0].base_mode & 1, 1);  // custom mode enabled
  EXPECT_EQ(hbs[0].base_mode & 128, 0);
  EXPECT_EQ(hbs[0].system_status, 3);  // STANDBY
  for (const auto& f : out) {
    EXPECT_EQ(f.sysid, 1);
    EXPECT_EQ(f.compid, 1);
  }
}

TEST(Emulator, ArmAndDisarmAreAcknowledgedAndShowInTheHeartbeat) {
  ArduSubEmulator e{ArduSubParams{}};
  run(e, 0, 100 * kMs);
  e.on_frame(arm_command(true), 100 * kMs);
  auto out = run(e, 100 * kMs, 1200 * kMs);
  ASSERT_TRUE(ack_of(out, 400));
  EXPECT_EQ(ack_of(out, 400)->result, 0);  // ACCEPTED
  EXPECT_EQ(ack_of(out, 400)->target_system, kGcsSys);
  EXPECT_TRUE(e.armed());
  EXPECT_TRUE(armed_in_last_heartbeat(out));
  EXPECT_NE(std::find(texts(out).begin(), texts(out).end(), std::string("Arming motors")), texts(out).end());
  e.on_frame(arm_command(false), 1200 * kMs);
  out = run(e, 1200 * kMs, 2200 * kMs);
  EXPECT_EQ(ack_of(out, 400)->result, 0);
  EXPECT_FALSE(e.armed());
  EXPECT_FALSE(armed_in_last_heartbeat(out));
}

TEST(Emulator, ArmingIsRefusedBeforeTheAhrsHasAnImuSample) {
  ArduSubEmulator e{ArduSubParams{}};
  e.on_frame(arm_command(true), 0);
  SensorView none;
  auto out = e.step(kMs, none);
  EXPECT_EQ(ack_of(out, 400)->result, 4);  // FAILED
  EXPECT_FALSE(e.armed());
  ASSERT_FALSE(texts(out).empty());
  EXPECT_NE(texts(out)[0].find("PreArm"), std::string::npos);
  // Forced arming (param2 = 21196) skips the checks, as ArduSub's does.
  e.on_frame(command(400, 1.0f, 21196.0f), 2 * kMs);
  out = e.step(3 * kMs, none);
  EXPECT_EQ(ack_of(out, 400)->result, 0);
  EXPECT_TRUE(e.armed());
}

TEST(Emulator, GcsHeartbeatArmingCheckWhenConfigured) {
  ArduSubParams p;
  p.arming_requires_gcs_heartbeat = true;
  ArduSubEmulator e{p};
  run(e, 0, 10 * kMs);
  e.on_frame(arm_command(true), 10 * kMs);
  EXPECT_EQ(ack_of(run(e, 10 * kMs, 20 * kMs), 400)->result, 4);
  e.on_frame(gcs_heartbeat(), 20 * kMs);
  e.on_frame(arm_command(true), 21 * kMs);
  EXPECT_EQ(ack_of(run(e, 21 * kMs, 30 * kMs), 400)->result, 0);
}

TEST(Emulator, ModeChanges) {
  ArduSubEmulator e{ArduSubParams{}};
  run(e, 0, 10 * kMs);
  e.on_frame(mode_command(2), 10 * kMs);  // ALT_HOLD
  auto out = run(e, 10 * kMs, 1100 * kMs);
  EXPECT_EQ(ack_of(out, 176)->result, 0);
  EXPECT_EQ(e.mode(), 2u);
  EXPECT_EQ(all_of<mavlink::Heartbeat>(out).back().custom_mode, 2u);
  e.on_frame(mode_command(4), 1100 * kMs);  // GUIDED: an ArduSub mode the stand-in does not emulate
  out = run(e, 1100 * kMs, 1110 * kMs);
  EXPECT_EQ(ack_of(out, 176)->result, 4);  // FAILED, as ArduSub answers a mode it cannot enter
  EXPECT_EQ(e.mode(), 2u);
  e.on_frame(mode_command(55), 1110 * kMs);  // no such mode
  EXPECT_EQ(ack_of(run(e, 1110 * kMs, 1120 * kMs), 176)->result, 4);
  e.on_frame(command(176, 0.0f, 19.0f), 1120 * kMs);  // base mode without the custom flag
  EXPECT_EQ(ack_of(run(e, 1120 * kMs, 1130 * kMs), 176)->result, 2);  // DENIED
  e.on_frame(mode_command(9), 1130 * kMs);  // SURFACE
  run(e, 1130 * kMs, 1140 * kMs);
  EXPECT_EQ(e.mode(), 9u);
  e.on_frame(command(12345), 1140 * kMs);
  EXPECT_EQ(ack_of(run(e, 1140 * kMs, 1150 * kMs), 12345)->result, 3);  // UNSUPPORTED
}

TEST(Emulator, AltHoldNeedsADepthSample) {
  ArduSubEmulator e{ArduSubParams{}};
  SensorView no_depth = sensors(0);
  no_depth.depth.reset();
  e.step(0, no_depth);
  e.on_frame(mode_command(2), kMs);
  const auto out = e.step(2 * kMs, no_depth);
  EXPECT_EQ(ack_of(out, 176)->result, 4);
  EXPECT_EQ(texts(out).at(0), "Depth sensor is not connected.");
}

TEST(Emulator, MessageIntervalChangesWhatStepEmits) {
  ArduSubEmulator e{ArduSubParams{}};
  auto count = [&](Time t0, Time t1) { return all_of<mavlink::ScaledImu2>(run(e, t0, t1)).size(); };
  EXPECT_EQ(count(0, 1000 * kMs), 2u);  // SR0_RAW_SENS 2 Hz
  e.on_frame(interval_command(116, 20000.0f), 1000 * kMs);  // 50 Hz
  auto out = run(e, 1000 * kMs, 2000 * kMs);
  EXPECT_EQ(ack_of(out, 511)->result, 0);
  EXPECT_EQ(all_of<mavlink::ScaledImu2>(out).size(), 50u);
  EXPECT_EQ(e.interval_us(116), 20000);
  e.on_frame(interval_command(116, -1.0f), 2000 * kMs);  // off
  EXPECT_EQ(count(2000 * kMs, 3000 * kMs), 0u);
  e.on_frame(interval_command(116, 0.0f), 3000 * kMs);  // default
  EXPECT_EQ(count(3000 * kMs, 4000 * kMs), 2u);
  e.on_frame(interval_command(30, 1e6f), 4000 * kMs);  // ATTITUDE 1 Hz
  out = run(e, 4000 * kMs, 6000 * kMs);
  EXPECT_EQ(all_of<mavlink::Attitude>(out).size(), 2u);
  e.on_frame(interval_command(33, 1e5f), 6000 * kMs);  // GLOBAL_POSITION_INT: not sent here
  EXPECT_EQ(ack_of(run(e, 6000 * kMs, 6010 * kMs), 511)->result, 2);  // DENIED
  e.on_frame(interval_command(116, -5.0f), 6010 * kMs);
  EXPECT_EQ(ack_of(run(e, 6010 * kMs, 6020 * kMs), 511)->result, 2);
}

TEST(Emulator, ManualControlMovesTheMotorsOnlyFromTheGcs) {
  ArduSubEmulator e{ArduSubParams{}};
  run(e, 0, 10 * kMs);
  e.on_frame(arm_command(true), 10 * kMs);
  run(e, 10 * kMs, 20 * kMs);
  e.on_frame(manual_control(1000, 0, 500, 0, /*sysid=*/42), 20 * kMs);  // not the GCS
  run(e, 20 * kMs, 30 * kMs);
  for (double pwm : e.motor_pwm_us()) EXPECT_EQ(pwm, 1500.0);
  EXPECT_EQ(e.counters().manual_control_ignored, 1u);
  e.on_frame(manual_control(1000, 0, 500, 0, kGcsSys, /*target=*/7), 30 * kMs);  // aimed at another vehicle
  run(e, 30 * kMs, 40 * kMs);
  EXPECT_EQ(e.motor_pwm_us()[0], 1500.0);
  e.on_frame(manual_control(1000, 0, 500, 0), 40 * kMs);
  run(e, 40 * kMs, 50 * kMs);
  // full forward at gain 0.5: forward = 0.5 -> M1, M2 = -0.5 (1300 us), M3, M4 = +0.5 (1700 us)
  const std::array<double, 6> expected{1300, 1300, 1700, 1700, 1500, 1500};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(e.motor_pwm_us()[i], expected[i]) << i;
  const ThrusterCommands c = e.motor_commands();
  EXPECT_DOUBLE_EQ(c[0], -0.5);
  EXPECT_DOUBLE_EQ(c[3], 0.5);
  // SERVO_OUTPUT_RAW carries them.
  const auto servo = all_of<mavlink::ServoOutputRaw>(run(e, 50 * kMs, 1000 * kMs));
  ASSERT_FALSE(servo.empty());
  EXPECT_EQ(servo.back().servo1_raw, 1300);
  EXPECT_EQ(servo.back().servo4_raw, 1700);
}

TEST(Emulator, RcOverrideDrivesChannelsAndExpires) {
  ArduSubParams p;
  p.pilot_input_failsafe = PilotInputFailsafe::kDisabled;
  ArduSubEmulator e{p};
  run(e, 0, 10 * kMs);
  e.on_frame(arm_command(true), 10 * kMs);
  mavlink::RcChannelsOverride ov;
  ov.target_system = 1;
  ov.chan1_raw = ov.chan2_raw = ov.chan3_raw = ov.chan4_raw = 1500;
  ov.chan5_raw = 1500;
  ov.chan6_raw = 1700;  // lateral +0.5
  ov.chan7_raw = ov.chan8_raw = 65535;
  e.on_frame(from(ov), 20 * kMs);
  run(e, 20 * kMs, 30 * kMs);
  // lateral: M1 +, M2 -, M3 +, M4 -
  EXPECT_EQ(e.motor_pwm_us()[0], 1700.0);
  EXPECT_EQ(e.motor_pwm_us()[1], 1300.0);
  run(e, 30 * kMs, 3010 * kMs);
  EXPECT_EQ(e.motor_pwm_us()[0], 1700.0);
  run(e, 3010 * kMs, 3030 * kMs);  // RC_OVERRIDE_TIME 3 s: back to trim
  EXPECT_TRUE(e.armed());
  EXPECT_EQ(e.motor_pwm_us()[0], 1500.0);
}

TEST(Emulator, PilotInputFailsafeTimeline) {
  ArduSubEmulator e{ArduSubParams{}};  // FS_PILOT_INPUT disarm, FS_PILOT_TIMEOUT 3 s
  run(e, 0, 10 * kMs);
  e.on_frame(arm_command(true), 10 * kMs);
  run(e, 10 * kMs, 20 * kMs);
  std::vector<mavlink::Frame> out;
  Time t = 20 * kMs;
  for (; t < 2000 * kMs; t += kMs) {  // the pilot pushes forward at 20 Hz for 2 s
    if ((t / kMs) % 50 == 20) e.on_frame(manual_control(600, 0, 500, 0), t);
    e.step(t, sensors(t));
  }
  ASSERT_TRUE(e.armed());
  EXPECT_GT(e.motor_pwm_us()[3], 1500.0);
  const Time last_input = 1970 * kMs;
  // Then silence: the failsafe fires FS_PILOT_TIMEOUT after the last input, not before.
  for (; t < last_input + 2990 * kMs; t += kMs) {
    auto f = e.step(t, sensors(t));
    out.insert(out.end(), f.begin(), f.end());
  }
  EXPECT_TRUE(e.armed());
  EXPECT_TRUE(texts(out).empty());
  for (; t < last_input + 3020 * kMs; t += kMs) {
    auto f = e.step(t, sensors(t));
    out.insert(out.end(), f.begin(), f.end());
  }
  EXPECT_FALSE(e.armed());
  for (double pwm : e.motor_pwm_us()) EXPECT_EQ(pwm, 1500.0);
  const auto txt = texts(out);
  ASSERT_GE(txt.size(), 2u);
  EXPECT_EQ(txt[0], "Lost manual control");
  EXPECT_EQ(txt[1], "Disarming motors");
  EXPECT_TRUE(e.failsafe_active());
  const auto hb = all_of<mavlink::Heartbeat>(run(e, t, t + 1100 * kMs));
  EXPECT_EQ(hb.back().system_status, 5);  // CRITICAL while a failsafe is active
}

TEST(Emulator, PilotInputFailsafeNeutralOnlyWhenWarn) {
  ArduSubParams p;
  p.pilot_input_failsafe = PilotInputFailsafe::kWarnOnly;
  p.gcs_failsafe = GcsFailsafe::kDisabled;
  ArduSubEmulator e{p};
  run(e, 0, 10 * kMs);
  e.on_frame(arm_command(true), 10 * kMs);
  e.on_frame(manual_control(0, 0, 900, 0), 20 * kMs);
  run(e, 20 * kMs, 100 * kMs);
  EXPECT_LT(e.motor_pwm_us()[4], 1500.0);  // up
  run(e, 100 * kMs, 3100 * kMs);
  EXPECT_TRUE(e.armed());
  EXPECT_EQ(e.motor_pwm_us()[4], 1500.0);  // neutral controls
}

TEST(Emulator, GcsFailsafeOnlyAfterAGcsWasSeen) {
  ArduSubParams p;
  p.pilot_input_failsafe = PilotInputFailsafe::kDisabled;
  p.gcs_failsafe = GcsFailsafe::kSurface;
  ArduSubEmulator e{p};
  run(e, 0, 10 * kMs);
  e.on_frame(arm_command(true), 10 * kMs);
  run(e, 10 * kMs, 8000 * kMs);  // never a GCS heartbeat: no failsafe
  EXPECT_TRUE(e.armed());
  EXPECT_EQ(e.mode(), 19u);
  e.on_frame(gcs_heartbeat(), 8000 * kMs);
  auto out = run(e, 8000 * kMs, 12990 * kMs);
  EXPECT_EQ(e.mode(), 19u);
  EXPECT_TRUE(texts(out).empty());
  out = run(e, 12990 * kMs, 13010 * kMs);  // FS_GCS_TIMEOUT 5 s after the heartbeat
  EXPECT_EQ(e.mode(), 9u);  // SURFACE
  EXPECT_TRUE(e.armed());
  EXPECT_EQ(texts(out).at(0), "MYGCS: 255, heartbeat lost");
  e.on_frame(gcs_heartbeat(), 13100 * kMs);
  out = run(e, 13100 * kMs, 13110 * kMs);
  EXPECT_EQ(texts(out).at(0), "GCS Failsafe Cleared");
}

TEST(Emulator, GcsFailsafeDisarmsByDefault) {
  ArduSubParams p;
  p.pilot_input_failsafe = PilotInputFailsafe::kDisabled;
  ArduSubEmulator e{p};
  e.on_frame(gcs_heartbeat(), 0);
  run(e, 0, 10 * kMs);
  e.on_frame(arm_command(true), 10 * kMs);
  run(e, 10 * kMs, 4990 * kMs);
  EXPECT_TRUE(e.armed());
  run(e, 4990 * kMs, 5010 * kMs);
  EXPECT_FALSE(e.armed());
}

TEST(Emulator, TelemetryUnitsFromTheSensorSample) {
  ArduSubParams p;
  ArduSubEmulator e{p};
  SensorView s = sensors(0, 2.5);
  s.imu->accel_m_s2 = Eigen::Vector3d(0.5, 40.0 * 9.80665, -9.80665);  // y saturates int16 mG
  s.imu->gyro_rad_s = Eigen::Vector3d(0.0123, -0.5, 40.0);               // z saturates int16 mrad/s
  s.q_WB = quaternion_from_rpy(0.1, -0.05, 1.0);
  s.w_B_rad_s = Eigen::Vector3d(0.01, 0.02, 0.03);
  const auto out = e.step(0, s);
  const auto imu = all_of<mavlink::ScaledImu2>(out).at(0);
  EXPECT_EQ(imu.xacc, 51);  // 0.5 / 9.80665 * 1000 = 50.99
  EXPECT_EQ(imu.yacc, 32767);
  EXPECT_EQ(imu.zacc, -1000);
  EXPECT_EQ(imu.xgyro, 12);
  EXPECT_EQ(imu.ygyro, -500);
  EXPECT_EQ(imu.zgyro, 32767);
  const auto baro = all_of<mavlink::ScaledPressure2>(out).at(0);
  EXPECT_NEAR(baro.press_abs, 1013.25 + 997.0 * 9.80665 * 2.5 / 100.0, 1e-3);  // hPa
  EXPECT_EQ(baro.temperature, 2000);
  const auto att = all_of<mavlink::Attitude>(out).at(0);
  EXPECT_NEAR(att.roll, 0.1, 1e-6);  // the default error is zero (the shipped file sets one)
  EXPECT_NEAR(att.yaw, 1.0, 1e-6);
  EXPECT_NEAR(att.yawspeed, 0.03, 1e-7);
  p.ahrs_error_rpy_rad = Eigen::Vector3d(0.0, 0.0, 0.02);
  ArduSubEmulator e2{p};
  EXPECT_NEAR(all_of<mavlink::Attitude>(e2.step(0, s)).at(0).yaw, 1.02, 1e-6);
  const auto ss = all_of<mavlink::SysStatus>(out).at(0);
  EXPECT_EQ(ss.voltage_battery, 16000);
}

TEST(Emulator, TimesyncIsAnsweredWithTheVehicleClock) {
  ArduSubEmulator e{ArduSubParams{}};
  mavlink::Timesync ts;
  ts.tc1 = 0;
  ts.ts1 = 123456789;
  e.on_frame(from(ts), 5 * kMs + 17);
  const auto answers = all_of<mavlink::Timesync>(e.step(6 * kMs, sensors(6 * kMs)));
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_EQ(answers[0].tc1, 5 * kMs + 17);
  EXPECT_EQ(answers[0].ts1, 123456789);
  ts.tc1 = 55;  // an answer, not a request: ignored
  e.on_frame(from(ts), 7 * kMs);
  EXPECT_TRUE(all_of<mavlink::Timesync>(e.step(8 * kMs, sensors(8 * kMs))).empty());
}

TEST(Emulator, AltHoldHoldsDepthAndSurfaceAscends) {
  ArduSubParams p;
  p.pilot_input_failsafe = PilotInputFailsafe::kDisabled;
  ArduSubEmulator e{p};
  run(e, 0, 10 * kMs, 1.0);
  e.on_frame(mode_command(2), 10 * kMs);
  e.on_frame(arm_command(true), 11 * kMs);
  run(e, 11 * kMs, 50 * kMs, 1.0);
  // Deeper than the held 1.0 m: the verticals push up (throttle up = motor 5/6 below 1500).
  run(e, 50 * kMs, 100 * kMs, 1.2);
  EXPECT_LT(e.motor_pwm_us()[4], 1500.0);
  EXPECT_EQ(e.motor_pwm_us()[4], e.motor_pwm_us()[5]);
  run(e, 100 * kMs, 300 * kMs, 0.8);  // shallower: push down
  EXPECT_GT(e.motor_pwm_us()[4], 1500.0);
  run(e, 300 * kMs, 2000 * kMs, 0.8);  // the depth rate of the step above decays (0.2 s low-pass)
  e.on_frame(mode_command(9), 2000 * kMs);  // SURFACE: up, then ALT_HOLD at the surface
  run(e, 2000 * kMs, 2100 * kMs, 0.8);
  EXPECT_LT(e.motor_pwm_us()[4], 1500.0);
  EXPECT_EQ(e.mode(), 9u);
  run(e, 2100 * kMs, 2110 * kMs, 0.05);
  EXPECT_EQ(e.mode(), 2u);
}

}  // namespace
}  // namespace netpen::simvehicle
