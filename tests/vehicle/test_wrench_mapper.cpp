#include <gtest/gtest.h>

#include <random>

#include "netpen/vehicle/wrench_mapper.hpp"

using namespace netpen;
using namespace netpen::vehicle;

namespace {
model::ThrustAllocator allocator() {
  return model::ThrustAllocator(model::ThrusterGeometry::bluerov2_standard(), model::T200Params::blue_robotics_16v());
}
}  // namespace

// The invariant: the mapper's output pushed back through the believed forward chain (joystick ->
// mixer -> PWM -> T200 -> geometry) gives back tau_B, wherever the chain is linear.
TEST(WrenchMapper, ItsOutputThroughTheForwardChainGivesBackTheWrenchInsideTheLinearRange) {
  const model::ThrustAllocator alloc = allocator();
  for (const double gain : {0.5, 1.0}) {
    FirmwareBelief fw = FirmwareBelief::ardusub_vectored();
    fw.joystick_gain = gain;
    WrenchMapper mapper(fw, alloc);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int linear = 0;
    for (int k = 0; k < 400; ++k) {
      const Wrench4 tau(40 * u(rng), 40 * u(rng), 30 * u(rng), 6 * u(rng));
      const mavlink::ManualControl m = mapper.map(tau, 1);
      const StickSolution& sol = mapper.last();
      if (sol.saturated) continue;
      ++linear;
      ASSERT_TRUE(sol.converged);
      EXPECT_LT((sol.achieved - tau).norm(), 1e-3) << k;  // the solver's own tolerance
      // Through the integer MANUAL_CONTROL: its 1/1000 steps are the only difference.
      const Wrench4 back = mapper.chain().wrench(mapper.inputs_of(m));
      EXPECT_NEAR(back(0), tau(0), 0.3) << k;
      EXPECT_NEAR(back(1), tau(1), 0.3) << k;
      EXPECT_NEAR(back(2), tau(2), 0.3) << k;
      EXPECT_NEAR(back(3), tau(3), 0.05) << k;
    }
    EXPECT_GT(linear, 100) << "gain " << gain;
  }
}

TEST(WrenchMapper, ASaturatedRequestKeepsItsDirection) {
  const model::ThrustAllocator alloc = allocator();
  WrenchMapper mapper(FirmwareBelief::ardusub_vectored(), alloc);
  for (const Wrench4& tau : {Wrench4(400, 120, -80, 20), Wrench4(-300, 0, 0, 0), Wrench4(0, 0, 500, 0), Wrench4(10, -10, 5, 60)}) {
    mapper.map(tau, 1);
    const StickSolution& sol = mapper.last();
    ASSERT_TRUE(sol.saturated);
    EXPECT_GT(sol.scale, 0.0);
    EXPECT_LT(sol.scale, 1.0);
    EXPECT_LT((sol.achieved - sol.scale * tau).norm(), 1e-3 + 1e-6 * tau.norm());
    // At the scale found, some limit is reached: slightly more does not fit.
    StickSolver solver(mapper.chain(), 0.5, 0.5);
    const StickSolution more = solver.solve(std::min(1.0, sol.scale * 1.01) * tau);
    EXPECT_TRUE(more.saturated);
  }
}

// An independent derivation of the signs: ArduSub's vectored frame with the BlueROV2 geometry.
TEST(WrenchMapper, PureAxesGiveTheMatchingStickAlone) {
  const model::ThrustAllocator alloc = allocator();
  WrenchMapper mapper(FirmwareBelief::ardusub_vectored(), alloc);
  mavlink::ManualControl m = mapper.map(Wrench4(20, 0, 0, 0), 1);
  EXPECT_GT(m.x, 0);
  EXPECT_EQ(m.y, 0);
  EXPECT_EQ(m.r, 0);
  EXPECT_EQ(m.z, 500);
  EXPECT_EQ(m.target, 1);
  m = mapper.map(Wrench4(0, 20, 0, 0), 1);
  EXPECT_GT(m.y, 0);
  EXPECT_EQ(m.x, 0);
  m = mapper.map(Wrench4(0, 0, 20, 0), 1);  // down (FRD): throttle below neutral
  EXPECT_LT(m.z, 500);
  EXPECT_EQ(m.x, 0);
  m = mapper.map(Wrench4(0, 0, 0, 3), 1);  // yaw to starboard
  EXPECT_GT(m.r, 0);
  EXPECT_EQ(m.x, 0);
  EXPECT_EQ(m.y, 0);
  m = mapper.map(Wrench4::Zero(), 1);
  EXPECT_EQ(m.x, 0);
  EXPECT_EQ(m.z, 500);
  // Full forward stick at gain 0.5 is half command on every horizontal motor.
  mavlink::ManualControl full = WrenchMapper::neutral(1);
  full.x = 1000;
  const ThrusterCommands c = mapper.chain().commands(mapper.inputs_of(full));
  EXPECT_NEAR(c[0], -0.5, 1e-12);
  EXPECT_NEAR(c[2], 0.5, 1e-12);
  EXPECT_NEAR(c[4], 0.0, 1e-12);
}

TEST(WrenchMapper, ANonFiniteWrenchGivesNeutralSticks) {
  const model::ThrustAllocator alloc = allocator();
  WrenchMapper mapper(FirmwareBelief::ardusub_vectored(), alloc);
  const mavlink::ManualControl m = mapper.map(Wrench4(std::nan(""), 0, 0, 0), 1);
  EXPECT_EQ(m.x, 0);
  EXPECT_EQ(m.z, 500);
  EXPECT_EQ(mapper.stats().non_finite, 1u);
}

TEST(ArduSubChain, TheForwardVerticalDecouplingLimitsTheRearPair) {
  const model::ThrustAllocator alloc = allocator();
  ArduSubChain chain(FirmwareBelief::ardusub_vectored(), alloc);
  bool cut = false;
  const auto out = chain.raw_outputs(StickInputs{0.8, 0, 0.5, 0}, &cut);  // limit 1 - 0.5 = 0.5
  EXPECT_TRUE(cut);
  EXPECT_NEAR(out[0], -0.8, 1e-12);  // M1, M2: not limited when going forward
  EXPECT_NEAR(out[2], 0.5, 1e-12);   // M3, M4: limited
  EXPECT_NEAR(out[4], -0.5, 1e-12);  // verticals: throttle factor -1
}

TEST(RcOverrideMapper, UsesArduSubsChannelMapAndTheIgnoreAndReleaseValues) {
  const model::ThrustAllocator alloc = allocator();
  RcOverrideMapper mapper(FirmwareBelief::ardusub_vectored(), alloc);
  const Wrench4 tau(30, -10, -15, 2);
  const mavlink::RcChannelsOverride m = mapper.map(tau, 1, 1);
  ASSERT_FALSE(mapper.last().saturated);
  EXPECT_EQ(m.chan1_raw, 1500);  // pitch
  EXPECT_EQ(m.chan2_raw, 1500);  // roll
  EXPECT_GT(m.chan5_raw, 1500);  // forward
  EXPECT_LT(m.chan6_raw, 1500);  // lateral (port)
  EXPECT_GT(m.chan3_raw, 1500);  // throttle up (Z < 0 in FRD)
  EXPECT_GT(m.chan4_raw, 1500);  // yaw
  EXPECT_EQ(m.chan7_raw, 65535);
  EXPECT_EQ(m.chan8_raw, 65535);
  EXPECT_EQ(m.chan9_raw, 0);
  const Wrench4 back = mapper.chain().wrench(mapper.inputs_of(m));
  EXPECT_LT((back - tau).norm(), 0.6);  // 1 us steps
  const mavlink::RcChannelsOverride r = RcOverrideMapper::release(1, 1);
  EXPECT_EQ(r.chan1_raw, 0);
  EXPECT_EQ(r.chan6_raw, 0);
  EXPECT_EQ(r.chan7_raw, 65535);
}
