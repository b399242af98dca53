#include <cmath>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/mission/metrics.hpp"

namespace netpen::mission {
namespace {

TEST(ErrorStats, MatchesHandComputedValues) {
  ErrorStats s;
  for (double e : {1.0, -2.0, 3.0, -4.0}) s.add(e);
  EXPECT_DOUBLE_EQ(s.mae(), 2.5);
  EXPECT_DOUBLE_EQ(s.rmse(), std::sqrt(30.0 / 4.0));
  EXPECT_DOUBLE_EQ(s.max_abs(), 4.0);
}

TEST(PathFrameError, NetNormalIsAlongReferenceHeading) {
  // Reference facing east (psi = pi/2): body x points east, so an east offset is net-normal and a
  // north offset is along-track (body y = south for psi = pi/2... i.e. -north).
  const Vector4d eta_d(1.0, 2.0, 0.3, kPi / 2);
  const PathFrameError e = path_frame_error(Vector4d(1.0, 2.05, 0.31, kPi / 2 + 0.1), eta_d);
  EXPECT_NEAR(e.x_m, 0.05, 1e-12);
  EXPECT_NEAR(e.y_m, 0.0, 1e-12);
  EXPECT_NEAR(e.z_m, 0.01, 1e-12);
  EXPECT_NEAR(e.yaw_rad, 0.1, 1e-12);
  const PathFrameError f = path_frame_error(Vector4d(1.1, 2.0, 0.3, kPi / 2), eta_d);
  EXPECT_NEAR(f.x_m, 0.0, 1e-12);
  EXPECT_NEAR(f.y_m, -0.1, 1e-12);  // body y of an east-facing vehicle points south
}

TEST(PathFrameError, PreservesHorizontalDistance) {
  for (double psi : {-2.0, -0.3, 0.0, 1.1, 3.0}) {
    const PathFrameError e = path_frame_error(Vector4d(0.3, -0.4, 0, psi), Vector4d(0, 0, 0, psi));
    EXPECT_NEAR(std::hypot(e.x_m, e.y_m), 0.5, 1e-12);
  }
}

TEST(PathFrameError, YawWrapsAcrossPi) {
  const PathFrameError e = path_frame_error(Vector4d(0, 0, 0, kPi - 0.05), Vector4d(0, 0, 0, -kPi + 0.05));
  EXPECT_NEAR(e.yaw_rad, -0.1, 1e-12);
}

TEST(EffortMeter, ChatterEnergyAndRmsFromDefinitions) {
  EffortMeter m;
  const double dt = 0.02;
  ThrusterCommands c{};
  std::array<double, kThrusterCount> thrust{};
  // Alternate thruster 0 between +0.5 and -0.5 each step: |dc| = 1 per step for one of six.
  for (int k = 0; k < 100; ++k) {
    c[0] = (k % 2) ? 0.5 : -0.5;
    thrust.fill(2.0);
    m.add(c, thrust, 30.0, dt);
  }
  EXPECT_NEAR(m.time_s(), 2.0, 1e-12);
  EXPECT_NEAR(m.energy_Wh(), 30.0 * 2.0 / 3600.0, 1e-12);
  EXPECT_NEAR(m.rms_thrust_N(), 2.0, 1e-12);
  // 99 changes of magnitude 1 on one thruster, averaged over 6 thrusters, over 2 s.
  EXPECT_NEAR(m.chatter_per_s(), 99.0 / 6.0 / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.saturated_fraction(), 0.0);
  c[3] = -1.0;
  m.add(c, thrust, 30.0, dt);
  EXPECT_NEAR(m.saturated_fraction(), 1.0 / 101.0, 1e-12);
}

}  // namespace
}  // namespace netpen::mission
