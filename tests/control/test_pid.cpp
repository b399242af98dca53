// PID: per-axis law in the body frame, derivative on measurement with its filter, output limits and
// both anti-windup schemes.
#include <cmath>

#include <gtest/gtest.h>

#include "netpen/control/pid.hpp"
#include "netpen/core/angles.hpp"
#include "plant4.hpp"

namespace netpen::control {
namespace {

using testing::State4;

PidParams paper_pid() {
  PidParams p;
  p.axes[0] = {350, 0, 15, 20, 80};
  p.axes[1] = {400, 0, 50, 20, 80};
  p.axes[2] = {500, 0, 50, 20, 80};
  p.axes[3] = {150, 0, 15, 5, 15};
  return p;
}

TEST(Pid, ProportionalActionInBodyFrame) {
  Pid pid(paper_pid(), WrenchLimiter::unlimited());
  State4 s;
  s.eta << 0.02, 0.0, -0.01, kPi / 2;  // 2 cm north of the reference, heading east
  Reference ref;
  ref.eta_d << 0.0, 0.0, 0.0, kPi / 2 + 0.05;
  const ControlOutput out = pid.compute(testing::nav_from(s), ref, 0.02);
  // Body y points south at psi = 90 deg: the north error is e_y = -0.02, so Y = +400 * 0.02 = +8 N
  // (push south, toward the reference). Depth: too shallow by 1 cm -> push down, Z = +5 N.
  // Yaw: psi - psi_d = -0.05 -> N = +7.5 N m (turn clockwise, toward the reference).
  EXPECT_NEAR(out.tau_B[0], 0.0, 1e-12);
  EXPECT_NEAR(out.tau_B[1], 8.0, 1e-12);
  EXPECT_NEAR(out.tau_B[2], 5.0, 1e-12);
  EXPECT_NEAR(out.tau_B[3], 7.5, 1e-12);
  EXPECT_FALSE(out.saturated);
}

TEST(Pid, OutputLimitClampsAndFlagsSaturation) {
  Pid pid(paper_pid(), WrenchLimiter::unlimited());
  State4 s;
  s.eta << 1.0, 0.0, 0.0, 0.0;  // 350 N demanded in surge, limit 80
  const ControlOutput out = pid.compute(testing::nav_from(s), Reference{}, 0.02);
  EXPECT_NEAR(out.tau_B_unsaturated[0], -350.0, 1e-9);
  EXPECT_NEAR(out.tau_B[0], -80.0, 1e-12);
  EXPECT_TRUE(out.saturated);
}

TEST(Pid, DerivativeOnMeasurementHasNoKickAndIsFiltered) {
  PidParams p = paper_pid();
  p.axes[0].kp = 0.0;  // isolate the derivative path in surge
  p.derivative_filter_tau_s = 0.1;
  Pid pid(p, WrenchLimiter::unlimited());
  State4 s;
  Reference ref;
  pid.compute(testing::nav_from(s), ref, 0.02);
  ref.eta_d[0] = 0.5;  // a reference step: no derivative kick
  EXPECT_NEAR(pid.compute(testing::nav_from(s), ref, 0.02).tau_B[0], 0.0, 1e-12);
  // The measurement moves at a constant 0.1 m/s: the filtered rate rises as 1 - (tau/(tau+dt))^k.
  const double dt = 0.02, tau = 0.1, rate = 0.1;
  for (int k = 1; k <= 30; ++k) {
    s.eta[0] += rate * dt;
    const double d = rate * (1.0 - std::pow(tau / (tau + dt), k));
    EXPECT_NEAR(pid.compute(testing::nav_from(s), ref, dt).tau_B[0], -15.0 * d, 1e-9) << k;
  }
}

TEST(Pid, IntegralRemovesConstantDisturbanceOnPlant) {
  // Depth loop with Ki on the nominal plant and a constant 10 N downward disturbance force.
  PidParams p = paper_pid();
  p.axes[2].ki = 100.0;
  p.axes[2].integral_limit = 50.0;
  Pid pid(p, WrenchLimiter::unlimited());
  model::Rov4DofParams mp;  // paper nominal numbers as the plant
  const model::Rov4Dof plant(mp);
  State4 x;
  const double h = 0.02;
  Wrench4 tau = Wrench4::Zero();
  for (int k = 0; k < 2000; ++k) {
    tau = pid.compute(testing::nav_from(x), Reference{}, h).tau_B;
    for (int i = 0; i < 20; ++i) {
      x = testing::rk4_step(plant, x, 0, h / 20, [&](double, const State4&) { return tau; }, Vector4d(0, 0, -10.0, 0));
    }
  }
  // tau_d = -10 in M nu_dot + ... + tau_d = tau is a +10 N push down; steady state needs Z = -10 N
  // from the integrator alone (P and D vanish): Ki * I = 10.
  EXPECT_NEAR(x.eta[2], 0.0, 1e-4);
  EXPECT_NEAR(tau[2], -10.0, 1e-2);
  EXPECT_NEAR(p.axes[2].ki * pid.integral()[2], 10.0, 1e-2);
}

TEST(Pid, ClampingAntiWindupFreezesIntegratorInSaturation) {
  PidParams p = paper_pid();
  p.axes[0].ki = 10.0;
  p.axes[0].integral_limit = 1000.0;
  Pid pid(p, WrenchLimiter::unlimited());
  State4 s;
  s.eta << 1.0, 0, 0, 0;  // saturated (350 N > 80 N) with the error pushing further
  for (int k = 0; k < 100; ++k) pid.compute(testing::nav_from(s), Reference{}, 0.02);
  EXPECT_EQ(pid.integral()[0], 0.0);
  s.eta << 0.01, 0, 0, 0;  // unsaturated: integrates dt * e per step
  pid.compute(testing::nav_from(s), Reference{}, 0.02);
  EXPECT_NEAR(pid.integral()[0], 0.02 * 0.01, 1e-15);
}

TEST(Pid, BackCalculationBleedsIntegratorTowardLimit) {
  PidParams p = paper_pid();
  p.axes[0].kp = 0.0;
  p.axes[0].kd = 0.0;
  p.axes[0].ki = 100.0;
  p.axes[0].integral_limit = 1000.0;
  p.anti_windup = AntiWindup::kBackCalculation;
  p.tracking_time_s = 0.5;
  Pid pid(p, WrenchLimiter::unlimited());
  State4 s;
  s.eta << 1.0, 0, 0, 0;
  // I' = e + (v_sat - Ki I)/(Ki Tt): the fixed point is Ki I = v_sat + Ki Tt e = 80 + 100*0.5*1 = 130.
  for (int k = 0; k < 2000; ++k) pid.compute(testing::nav_from(s), Reference{}, 0.01);
  EXPECT_NEAR(p.axes[0].ki * pid.integral()[0], 130.0, 1e-6);
}

TEST(Pid, RejectsBadGainsAndResets) {
  PidParams p = paper_pid();
  p.axes[1].kd = -1.0;
  EXPECT_THROW(validate_pid(p), std::invalid_argument);
  p = paper_pid();
  p.axes[3].output_limit = 0.0;
  EXPECT_THROW(validate_pid(p), std::invalid_argument);
  p = paper_pid();
  p.axes[0].kp = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate_pid(p), std::invalid_argument);

  PidParams q = paper_pid();
  q.axes[0].ki = 1.0;
  Pid pid(q, WrenchLimiter::unlimited());
  State4 s;
  s.eta << 0.01, 0, 0, 0;
  pid.compute(testing::nav_from(s), Reference{}, 0.02);
  EXPECT_NE(pid.integral()[0], 0.0);
  pid.reset();
  EXPECT_EQ(pid.integral()[0], 0.0);
  EXPECT_EQ(pid.stats().steps, 0);
}

}  // namespace
}  // namespace netpen::control
