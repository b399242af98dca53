#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "netpen/model/thruster_allocation.hpp"

namespace netpen::model {
namespace {

ThrustAllocator make(SaturationPolicy policy) {
  AllocatorParams p;
  p.policy = policy;
  return ThrustAllocator(ThrusterGeometry::bluerov2_standard(), T200Params::blue_robotics_16v(), p);
}

TEST(ThrusterGeometry, MatrixSignsMatchArduSubVectoredMixing) {
  // ArduSub's vectored frame factors (NOTES.md): forward, lateral, yaw, throttle per motor.
  // throttle is "up", i.e. -Z in FRD, hence the minus sign on the Z row.
  const double forward[] = {-1, -1, 1, 1, 0, 0};
  const double lateral[] = {1, -1, 1, -1, 0, 0};
  const double yaw[] = {1, -1, -1, 1, 0, 0};
  const double throttle[] = {0, 0, 0, 0, -1, -1};
  const double roll[] = {0, 0, 0, 0, 1, -1};
  const AllocationMatrix6 B = ThrusterGeometry::bluerov2_standard().matrix6();
  auto sign = [](double x) { return std::abs(x) < 1e-12 ? 0.0 : (x > 0 ? 1.0 : -1.0); };
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(sign(B(0, i)), forward[i]) << "M" << i + 1;
    EXPECT_EQ(sign(B(1, i)), lateral[i]) << "M" << i + 1;
    EXPECT_EQ(sign(B(5, i)), yaw[i]) << "M" << i + 1;
    EXPECT_EQ(sign(-B(2, i)), throttle[i]) << "M" << i + 1;
    EXPECT_EQ(sign(B(3, i)), roll[i]) << "M" << i + 1;
  }
  // The net yaw lever arm of a horizontal thruster: (0.14 + 0.092) sin 45 = 0.164 m.
  EXPECT_NEAR(std::abs(B(5, 0)), (0.14 + 0.092) * std::sqrt(0.5), 1e-12);
}

TEST(ThrustAllocator, FullForwardCommandIsPureSurge) {
  const ThrustAllocator a = make(SaturationPolicy::kPrioritiseDepthYaw);
  const Wrench4 tau = a.wrench_from_commands({-1, -1, 1, 1, 0, 0});
  // Two thrusters at full reverse, two at full forward, each at 45 deg to x.
  const double expected = 2.0 * (39.91 + 51.48) * std::sqrt(0.5);
  EXPECT_NEAR(tau[0], expected, 0.05);
  EXPECT_NEAR(tau[1], 0.0, 1e-9);
  EXPECT_NEAR(tau[2], 0.0, 1e-9);
  EXPECT_NEAR(tau[3], 0.0, 1e-9);
}

TEST(ThrustAllocator, RoundTripsInsideTheEnvelope) {
  for (auto policy : {SaturationPolicy::kPreserveDirection, SaturationPolicy::kPrioritiseDepthYaw}) {
    const ThrustAllocator a = make(policy);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Wrench4 lim = a.max_wrench().cwiseMin(-a.min_wrench());
    for (int i = 0; i < 500; ++i) {
      // Inside the envelope: each axis at most a quarter of its own limit, so any mix fits.
      const Wrench4 tau(0.25 * u(rng) * lim[0], 0.25 * u(rng) * lim[1], 0.25 * u(rng) * lim[2], 0.25 * u(rng) * lim[3]);
      ASSERT_TRUE(a.achievable(tau));
      const Allocation r = a.allocate_detailed(tau);
      EXPECT_FALSE(r.saturated);
      for (double c : r.commands) {
        EXPECT_LE(std::abs(c), 1.0);
      }
      // Through the independent T200 forward map, the commands give the requested wrench back.
      EXPECT_TRUE(a.wrench_from_commands(r.commands).isApprox(tau, 1e-9)) << tau.transpose();
    }
  }
}

TEST(ThrustAllocator, PreserveDirectionScalesOutsideTheEnvelope) {
  const ThrustAllocator a = make(SaturationPolicy::kPreserveDirection);
  const Wrench4 tau(400.0, -150.0, 300.0, 40.0);
  ASSERT_FALSE(a.achievable(tau));
  const Allocation r = a.allocate_detailed(tau);
  EXPECT_TRUE(r.saturated);
  const Wrench4 got = a.wrench_from_commands(r.commands);
  const double s = got.norm() / tau.norm();
  EXPECT_GT(s, 0.0);
  EXPECT_LT(s, 1.0);
  EXPECT_TRUE(got.isApprox(s * tau, 1e-9));  // same direction, shorter
  // And it is the largest such scale: at least one thruster sits on its limit.
  double worst = 0.0;
  for (double c : r.commands) worst = std::max(worst, std::abs(c));
  EXPECT_NEAR(worst, 1.0, 1e-9);
}

TEST(ThrustAllocator, PrioritiseDepthYawKeepsHeaveAndYawWhenSurgeSaturates) {
  const ThrustAllocator a = make(SaturationPolicy::kPrioritiseDepthYaw);
  const Wrench4 tau(500.0, 100.0, 30.0, 5.0);  // surge far beyond the envelope
  const Allocation r = a.allocate_detailed(tau);
  EXPECT_TRUE(r.saturated);
  const Wrench4 got = a.wrench_from_commands(r.commands);
  EXPECT_NEAR(got[2], 30.0, 1e-9);  // heave exact
  EXPECT_NEAR(got[3], 5.0, 1e-9);   // yaw exact
  // surge/sway scaled together (direction preserved in the X-Y plane)
  EXPECT_LT(got[0], 500.0);
  EXPECT_NEAR(got[1] / got[0], 100.0 / 500.0, 1e-9);
  // Yaw beyond its own limit is itself clipped to the envelope, heave untouched.
  const Wrench4 tau2(0.0, 0.0, -20.0, 1000.0);
  const Wrench4 got2 = a.wrench_from_commands(a.allocate(tau2));
  EXPECT_NEAR(got2[2], -20.0, 1e-9);
  EXPECT_NEAR(got2[3], a.max_wrench()[3], 1e-6);
}

TEST(ThrustAllocator, EnvelopeQueries) {
  const ThrustAllocator a = make(SaturationPolicy::kPrioritiseDepthYaw);
  // The pseudo-inverse spreads surge equally over the four horizontals; the reverse limit binds:
  // X_max = 4 * 39.91 * cos 45.
  EXPECT_NEAR(a.max_wrench()[0], 4 * 39.91 * std::sqrt(0.5), 0.05);
  EXPECT_NEAR(a.min_wrench()[0], -4 * 39.91 * std::sqrt(0.5), 0.05);
  // Heave uses only the two verticals: +Z (down) is their forward thrust.
  EXPECT_NEAR(a.max_wrench()[2], 2 * 51.48, 0.05);
  EXPECT_NEAR(a.min_wrench()[2], -2 * 39.91, 0.05);
  EXPECT_TRUE(a.achievable(Wrench4(0, 0, 100.0, 0)));
  EXPECT_FALSE(a.achievable(Wrench4(0, 0, -100.0, 0)));
}

TEST(ThrustAllocator, NonFiniteWrenchGivesZeroCommands) {
  const ThrustAllocator a = make(SaturationPolicy::kPrioritiseDepthYaw);
  const Allocation r = a.allocate_detailed(Wrench4(std::nan(""), 0, 0, 0));
  for (double c : r.commands) EXPECT_EQ(c, 0.0);
  EXPECT_TRUE(r.saturated);
}

TEST(ThrustAllocator, WeightsShiftEffort) {
  AllocatorParams p;
  p.weights = {1, 1, 4, 4, 1, 1};  // rear thrusters expensive
  const ThrustAllocator a(ThrusterGeometry::bluerov2_standard(), T200Params::blue_robotics_16v(), p);
  const Allocation r = a.allocate_detailed(Wrench4(20.0, 0, 0, 0));
  EXPECT_GT(std::abs(r.thrust_N[0]), std::abs(r.thrust_N[2]));
  EXPECT_TRUE(r.achieved.isApprox(Wrench4(20.0, 0, 0, 0), 1e-9));
}

}  // namespace
}  // namespace netpen::model
