// WrenchLimiter: box clamping, and the allocator rule (pass-through inside the envelope, exactly
// deliverable outside it).
#include <gtest/gtest.h>

#include "netpen/control/nfc.hpp"
#include "netpen/control/wrench_limiter.hpp"
#include "netpen/model/thruster_allocation.hpp"

namespace netpen::control {
namespace {

model::ThrustAllocator bluerov2() {
  return model::ThrustAllocator(model::ThrusterGeometry::bluerov2_standard(), model::T200Params::blue_robotics_16v());
}

TEST(WrenchLimiter, BoxClampsEachAxis) {
  const WrenchLimiter w = WrenchLimiter::box(Vector4d(10, 20, 30, 2));
  EXPECT_EQ(w.limit(Wrench4(15, -5, -40, 1)), Wrench4(10, -5, -30, 1));
  EXPECT_THROW(WrenchLimiter::box(Vector4d(0, 1, 1, 1)), std::invalid_argument);
}

TEST(WrenchLimiter, AllocatorPassesFeasibleDemandUnchanged) {
  const model::ThrustAllocator a = bluerov2();
  const WrenchLimiter w = WrenchLimiter::from_allocator(a);
  const Wrench4 tau(10, -8, 5, 0.5);
  ASSERT_TRUE(a.achievable(tau));
  EXPECT_EQ(w.limit(tau), tau);
}

TEST(WrenchLimiter, AllocatorLimitedWrenchIsDeliverable) {
  const model::ThrustAllocator a = bluerov2();
  const WrenchLimiter w = WrenchLimiter::from_allocator(a);
  const Wrench4 tau(500, -300, 400, 50);  // far outside the envelope on every axis
  ASSERT_FALSE(a.achievable(tau));
  const Wrench4 lim = w.limit(tau);
  // Deliverable: the allocator reproduces it (its own saturation does not act again) ...
  EXPECT_LT((a.allocate_detailed(lim).achieved - lim).norm(), 1e-6 * (1 + lim.norm()));
  // ... and no axis grew or flipped sign.
  for (int j = 0; j < 4; ++j) {
    EXPECT_LE(std::abs(lim[j]), std::abs(tau[j]) + 1e-9);
    EXPECT_GE(lim[j] * tau[j], 0.0);
  }
  // Depth is served within the vertical thrusters' capacity, independent of the horizontal demand.
  EXPECT_NEAR(lim[2], a.max_wrench()[2], 1e-6);
}

TEST(WrenchLimiter, ControllerReportsSaturationThroughAllocator) {
  Nfc nfc(NfcParams{}, WrenchLimiter::from_allocator(bluerov2()));
  NavState s;
  s.valid = true;
  s.p_WB_m = Eigen::Vector3d(0, 0, 0.01);  // 1 cm depth error: 378 N demanded
  const ControlOutput out = nfc.compute(s, Reference{}, 0.02);
  EXPECT_TRUE(out.saturated);
  EXPECT_LT(std::abs(out.tau_B[2]), std::abs(out.tau_B_unsaturated[2]));
  EXPECT_EQ(nfc.stats().saturated_steps, 1);
}

}  // namespace
}  // namespace netpen::control
