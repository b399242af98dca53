#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "netpen/vehicle/sensor_adapter.hpp"

using namespace netpen;
using namespace netpen::vehicle;

namespace {
// A clock synced with vehicle = companion + 5 s, exactly (zero round trip).
ClockSync synced_clock() {
  ClockSync c(10.0, 1.0);
  const std::int64_t ts1 = c.make_request(from_seconds(1.0));
  c.on_answer(from_seconds(6.0), ts1, from_seconds(1.0));
  return c;
}
}  // namespace

TEST(SensorAdapter, ConvertsImuUnitsAndStampsThroughTheClock) {
  SensorAdapter a(DepthParams{}, SensorLimits{});
  const ClockSync clock = synced_clock();
  mavlink::ScaledImu2 m;
  m.time_boot_ms = 7000;  // vehicle 7 s = companion 2 s
  m.xacc = 100;
  m.yacc = -50;
  m.zacc = -1000;  // 1 g up: at rest in FRD
  m.xgyro = 20;
  m.zgyro = -300;
  const auto s = a.imu(m, clock, from_seconds(2.01));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->stamp, from_seconds(2.0));
  EXPECT_NEAR(s->accel_m_s2.z(), -9.80665, 1e-12);
  EXPECT_NEAR(s->accel_m_s2.x(), 0.980665, 1e-12);
  EXPECT_NEAR(s->accel_m_s2.y(), -0.4903325, 1e-12);
  EXPECT_NEAR(s->gyro_rad_s.x(), 0.02, 1e-15);
  EXPECT_NEAR(s->gyro_rad_s.z(), -0.3, 1e-15);
  mavlink::RawImu r;
  r.time_usec = 7'010'000;
  r.zacc = -1000;
  const auto s2 = a.imu(r, clock, from_seconds(2.02));
  ASSERT_TRUE(s2);
  EXPECT_EQ(s2->stamp, from_seconds(2.01));
}

TEST(SensorAdapter, DepthIsThePressureAboveTheSurfaceOverRhoG) {
  DepthParams d;
  d.water_density_kg_m3 = 1025.0;
  d.surface_pressure_hpa = 1000.0;
  SensorAdapter a(d, SensorLimits{});
  const ClockSync clock = synced_clock();
  mavlink::ScaledPressure2 p;
  p.time_boot_ms = 7000;
  p.press_abs = 1000.0f + 1025.0f * 9.80665f * 2.0f / 100.0f;  // 2 m of sea water
  const auto s = a.depth(p, clock, from_seconds(3.0));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->depth_m, 2.0, 1e-5);
}

TEST(SensorAdapter, CalibratesTheSurfaceFromTheFirstSamples) {
  DepthParams d;
  d.calibrate_surface = true;
  d.calibration_samples = 4;
  SensorAdapter a(d, SensorLimits{});
  const ClockSync clock = synced_clock();
  mavlink::ScaledPressure2 p;
  const float readings[] = {1010.f, 1012.f, 1011.f, 1013.f};
  for (int i = 0; i < 4; ++i) {
    p.time_boot_ms = 7000 + 50 * i;
    p.press_abs = readings[i];
    EXPECT_FALSE(a.depth(p, clock, from_seconds(3.0)));
  }
  EXPECT_TRUE(a.surface_calibrated());
  EXPECT_NEAR(a.surface_pressure_hpa(), 1011.5, 1e-9);
  EXPECT_EQ(a.depth_counters().calibrating, 4u);
  p.time_boot_ms = 7300;
  p.press_abs = 1011.5f;
  const auto s = a.depth(p, clock, from_seconds(3.0));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->depth_m, 0.0, 1e-9);
}

TEST(SensorAdapter, RejectsAndCountsEachCause) {
  SensorAdapter a(DepthParams{}, SensorLimits{});
  ClockSync unsynced(10.0, 1.0);
  mavlink::ScaledPressure2 p;
  p.time_boot_ms = 7000;
  p.press_abs = 1100.0f;
  EXPECT_FALSE(a.depth(p, unsynced, 0));
  EXPECT_EQ(a.depth_counters().pre_sync, 1u);
  const ClockSync clock = synced_clock();
  p.press_abs = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(a.depth(p, clock, from_seconds(3.0)));
  EXPECT_EQ(a.depth_counters().non_finite, 1u);
  p.press_abs = 100.0f;  // below the range
  EXPECT_FALSE(a.depth(p, clock, from_seconds(3.0)));
  EXPECT_EQ(a.depth_counters().out_of_range, 1u);
  p.press_abs = 1100.0f;
  EXPECT_TRUE(a.depth(p, clock, from_seconds(3.0)));
  EXPECT_FALSE(a.depth(p, clock, from_seconds(3.0)));  // the same boot time again
  p.time_boot_ms = 6990;
  EXPECT_FALSE(a.depth(p, clock, from_seconds(3.0)));  // older
  EXPECT_EQ(a.depth_counters().out_of_order, 2u);
  p.time_boot_ms = 9000;  // companion 4 s, but now is 3 s
  EXPECT_FALSE(a.depth(p, clock, from_seconds(3.0)));
  EXPECT_EQ(a.depth_counters().future, 1u);
  EXPECT_EQ(a.depth_counters().accepted, 1u);
  EXPECT_EQ(a.depth_counters().rejected(), 6u);

  mavlink::ScaledImu2 m;
  m.time_boot_ms = 7000;
  m.xgyro = 32000;  // 32 rad/s is within the 35 rad/s default; make it out of range with a tighter limit
  SensorLimits tight;
  tight.max_gyro_rad_s = 10.0;
  SensorAdapter b(DepthParams{}, tight);
  EXPECT_FALSE(b.imu(m, clock, from_seconds(3.0)));
  EXPECT_EQ(b.imu_counters().out_of_range, 1u);
  mavlink::Attitude att;
  att.time_boot_ms = 7000;
  att.roll = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(b.attitude(att, clock, from_seconds(3.0)));
  EXPECT_EQ(b.attitude_counters().non_finite, 1u);
}
