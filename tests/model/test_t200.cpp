#include <cmath>

#include <gtest/gtest.h>

#include "netpen/model/t200.hpp"

namespace netpen::model {
namespace {

constexpr double kKgf = 9.80665;

TEST(T200, ReproducesThe16VTableAtItsPoints) {
  const T200 t(T200Params::blue_robotics_16v());
  // Blue Robotics 16 V data (NOTES.md), PWM -> command = (pwm - 1500) / 400.
  const double pwm[] = {1100, 1200, 1300, 1400, 1600, 1700, 1800, 1900};
  const double kgf[] = {-4.07, -2.71, -1.44, -0.48, 0.60, 1.82, 3.42, 5.25};
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(t.thrust_from_command_N((pwm[i] - 1500) / 400.0), kgf[i] * kKgf, 1e-9) << pwm[i];
  }
  // Linear between points: halfway between 1800 and 1900 us.
  EXPECT_NEAR(t.thrust_from_command_N(0.875), 0.5 * (3.42 + 5.25) * kKgf, 1e-9);
}

TEST(T200, DeadbandAsymmetryAndSaturation) {
  const T200 t(T200Params::blue_robotics_16v());
  EXPECT_NEAR(t.deadband_low_command(), -0.07, 1e-12);  // 1472 us
  EXPECT_NEAR(t.deadband_high_command(), 0.07, 1e-12);  // 1528 us
  for (double c : {-0.069, -0.03, 0.0, 0.05, 0.069}) EXPECT_EQ(t.thrust_from_command_N(c), 0.0) << c;
  EXPECT_GT(t.thrust_from_command_N(0.08), 0.0);
  EXPECT_LT(t.thrust_from_command_N(-0.08), 0.0);
  EXPECT_NEAR(t.max_forward_thrust_N(), 51.48, 0.01);   // ~ +51 N
  EXPECT_NEAR(t.max_reverse_thrust_N(), -39.91, 0.01);  // ~ -40 N
  EXPECT_EQ(t.thrust_from_command_N(1.7), t.max_forward_thrust_N());
  EXPECT_EQ(t.thrust_from_command_N(-3.0), t.max_reverse_thrust_N());
  EXPECT_EQ(t.thrust_from_command_N(std::nan("")), 0.0);
}

TEST(T200, InverseRoundTripsOutsideTheDeadband) {
  const T200 t(T200Params::blue_robotics_16v());
  for (double f = -39.0; f <= 51.0; f += 0.37) {
    const double c = t.command_from_thrust(f);
    EXPECT_NEAR(t.thrust_from_command_N(c), f, 1e-9) << f;
    if (f != 0.0) {
      EXPECT_GE(std::abs(c), 0.07 - 1e-12);  // never inside the deadband for non-zero thrust
    }
  }
  EXPECT_EQ(t.command_from_thrust(0.0), 0.0);
  EXPECT_EQ(t.command_from_thrust(1000.0), 1.0);
  EXPECT_EQ(t.command_from_thrust(-1000.0), -1.0);
}

TEST(T200, PwmMapping) {
  const T200 t(T200Params::blue_robotics_16v());
  EXPECT_DOUBLE_EQ(t.pwm_from_command_us(-1.0), 1100.0);
  EXPECT_DOUBLE_EQ(t.pwm_from_command_us(0.0), 1500.0);
  EXPECT_DOUBLE_EQ(t.pwm_from_command_us(1.0), 1900.0);
  EXPECT_DOUBLE_EQ(t.pwm_from_command_us(2.0), 1900.0);
  EXPECT_DOUBLE_EQ(t.command_from_pwm(1700.0), 0.5);
  EXPECT_DOUBLE_EQ(t.command_from_pwm(t.pwm_from_command_us(-0.3)), -0.3);
}

TEST(T200, LagRateIsFirstOrder) {
  T200Params p = T200Params::blue_robotics_16v();
  p.time_constant_s = 0.2;
  const T200 t(p);
  EXPECT_DOUBLE_EQ(t.thrust_rate_N_s(10.0, 30.0), (30.0 - 10.0) / 0.2);
  EXPECT_DOUBLE_EQ(t.thrust_rate_N_s(5.0, 5.0), 0.0);
}

TEST(T200, PowerModel) {
  const T200 t(T200Params::blue_robotics_16v());
  EXPECT_NEAR(t.current_A(t.max_forward_thrust_N()), 24.0, 1e-12);  // ~24 A at full thrust
  EXPECT_NEAR(t.current_A(t.max_reverse_thrust_N()), 24.0, 1e-12);
  EXPECT_NEAR(t.electrical_power_W(t.max_forward_thrust_N()), 16.0 * 24.0, 1e-9);
  EXPECT_EQ(t.current_A(0.0), 0.0);
  // Momentum theory: halving thrust divides power by 2^1.5.
  const double f = 0.5 * t.max_forward_thrust_N();
  EXPECT_NEAR(t.current_A(f), 24.0 / std::pow(2.0, 1.5), 1e-12);
}

TEST(T200, RejectsInconsistentTables) {
  T200Params p = T200Params::blue_robotics_16v();
  p.thrust_N[3] = p.thrust_N[2] - 1.0;  // not monotone
  EXPECT_THROW(T200{p}, std::invalid_argument);
  p = T200Params::blue_robotics_16v();
  p.pwm_us.pop_back();
  EXPECT_THROW(T200{p}, std::invalid_argument);
  p = T200Params::blue_robotics_16v();
  p.time_constant_s = 0.0;
  EXPECT_THROW(T200{p}, std::invalid_argument);
}

}  // namespace
}  // namespace netpen::model
