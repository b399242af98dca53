// Acceptance checks of the truth plant (issue 2): steady speeds against the force balance, buoyancy
// rise speed, energy conservation, thruster lag, current.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "netpen/model/vehicle_params.hpp"
#include "netpen/sim/plant.hpp"

namespace netpen::sim {
namespace {

constexpr double kKgf = 9.80665;

model::VehicleParams wu2018() { return model::load_vehicle_params(std::string(NETPEN_CONFIG_DIR) + "/vehicles/bluerov2.yaml"); }

// Positive root of dq x^2 + dl x = F.
double balance_speed(double dl, double dq, double F) {
  return dq > 0 ? (-dl + std::sqrt(dl * dl + 4 * dq * F)) / (2 * dq) : F / dl;
}

TruthState run(const model::VehicleParams& v, const ThrusterCommands& c, double seconds,
               const Eigen::Vector3d& current = Eigen::Vector3d::Zero(), PlantParams pp = {}) {
  Plant plant(v, pp, TruthState{});
  const int n = static_cast<int>(std::lround(seconds * pp.rate_hz));
  for (int i = 0; i < n; ++i) plant.step(c, current);
  return plant.state();
}

// The thrusters' force from the YAML table, derived by hand: full forward 5.25 kgf, full reverse
// 4.07 kgf; horizontals at 45 deg.
const double kFwd = 5.25 * kKgf, kRev = 4.07 * kKgf, kCos45 = std::sqrt(0.5);

class SteadySpeed : public ::testing::Test {
 protected:
  // The vehicle exactly as configured (it also climbs slowly on its 2 N of net buoyancy meanwhile).
  void SetUp() override { v_ = wu2018(); }
  model::VehicleParams v_;
};

TEST_F(SteadySpeed, Surge) {
  const double X_max = 2 * (kFwd + kRev) * kCos45;
  const auto& b = v_.body;
  const double u_expected = balance_speed(b.linear_damping[0], b.quadratic_damping[0], X_max);
  const TruthState s = run(v_, {-1, -1, 1, 1, 0, 0}, 20.0);
  std::printf("[acceptance] surge: simulated %.4f m/s, force balance %.4f m/s (X_max %.2f N)\n", s.v_B_m_s.x(),
              u_expected, X_max);
  EXPECT_NEAR(s.v_B_m_s.x(), u_expected, 0.02 * u_expected);
  EXPECT_NEAR(s.v_B_m_s.y(), 0.0, 1e-6);
  EXPECT_NEAR(s.w_B_rad_s.z(), 0.0, 1e-6);
}

TEST_F(SteadySpeed, Sway) {
  const double Y_max = 2 * (kFwd + kRev) * kCos45;
  const auto& b = v_.body;
  const double v_expected = balance_speed(b.linear_damping[1], b.quadratic_damping[1], Y_max);
  const TruthState s = run(v_, {1, -1, 1, -1, 0, 0}, 20.0);
  std::printf("[acceptance] sway: simulated %.4f m/s, force balance %.4f m/s (Y_max %.2f N)\n", s.v_B_m_s.y(),
              v_expected, Y_max);
  EXPECT_NEAR(s.v_B_m_s.y(), v_expected, 0.02 * v_expected);
  EXPECT_NEAR(s.v_B_m_s.x(), 0.0, 1e-6);
}

TEST_F(SteadySpeed, HeaveWithTheConfiguredBuoyancy) {
  // Both verticals full forward push down (+z); net buoyancy B - W opposes.
  const auto& b = v_.body;
  const double Z = 2 * kFwd - (b.buoyancy_N - b.weight_N);
  const double w_expected = balance_speed(b.linear_damping[2], b.quadratic_damping[2], Z);
  const TruthState s = run(v_, {0, 0, 0, 0, 1, 1}, 20.0);
  std::printf("[acceptance] heave: simulated %.4f m/s, force balance %.4f m/s (Z %.2f N)\n", s.v_B_m_s.z(), w_expected, Z);
  EXPECT_NEAR(s.v_B_m_s.z(), w_expected, 0.02 * w_expected);
}

TEST_F(SteadySpeed, YawRate) {
  // Yaw mixing {+1, -1, -1, +1}: two forward, two reverse, each with lever arm (0.14 + 0.092) cos 45.
  const double N_max = 2 * (kFwd + kRev) * (0.14 + 0.092) * kCos45;
  const auto& b = v_.body;
  const double r_expected = balance_speed(b.linear_damping[5], b.quadratic_damping[5], N_max);
  const TruthState s = run(v_, {1, -1, -1, 1, 0, 0}, 10.0);
  std::printf("[acceptance] yaw: simulated %.4f rad/s, force balance %.4f rad/s (N_max %.3f N m)\n", s.w_B_rad_s.z(),
              r_expected, N_max);
  EXPECT_NEAR(s.w_B_rad_s.z(), r_expected, 0.02 * r_expected);
}

TEST(Plant, BuoyancyRiseSpeed) {
  const model::VehicleParams v = wu2018();
  const auto& b = v.body;
  const double w_expected = -balance_speed(b.linear_damping[2], b.quadratic_damping[2], b.buoyancy_N - b.weight_N);
  EXPECT_NEAR(w_expected, -0.1728, 1e-3);  // hand value for Wu 2018: 5.18 w + 36.99 w^2 = 2
  const TruthState s = run(v, {0, 0, 0, 0, 0, 0}, 20.0);
  std::printf("[acceptance] buoyancy rise: simulated %.4f m/s, heave balance %.4f m/s\n", s.v_B_m_s.z(), w_expected);
  EXPECT_NEAR(s.v_B_m_s.z(), w_expected, 0.02 * std::abs(w_expected));
  EXPECT_LT(s.p_WB_m.z(), 0.0);  // it went up
}

TEST(Plant, EnergyIsConservedWithoutDampingThrustOrCurrent) {
  model::VehicleParams v = wu2018();
  v.body.munk_moment = true;  // the full, skew-symmetric C_A: this checks the C matrices and RK4
  PlantParams pp;
  pp.damping = false;
  TruthState x0;
  x0.q_WB = quaternion_from_rpy(0.3, -0.2, 1.0);
  x0.v_B_m_s = {0.5, -0.3, 0.2};
  x0.w_B_rad_s = {0.4, -0.5, 0.6};
  Plant plant(v, pp, x0);
  const double E0 = plant.mechanical_energy_J();
  double worst = 0.0;
  for (int i = 0; i < 10000; ++i) {  // 10 s at 1 kHz
    plant.step({0, 0, 0, 0, 0, 0});
    worst = std::max(worst, std::abs(plant.mechanical_energy_J() - E0));
  }
  std::printf("[acceptance] energy: E0 %.6f J, worst |E - E0| over 10 s %.3e J (relative %.3e)\n", E0, worst,
              worst / std::abs(E0));
  EXPECT_GT(std::abs(E0), 1.0);
  EXPECT_LT(worst / std::abs(E0), 1e-6) << "E0 = " << E0 << " J, worst drift = " << worst << " J";
  // The motion was not trivial: the body rotated and translated.
  EXPECT_GT(plant.state().p_WB_m.norm(), 1.0);
}

TEST(Plant, ThrusterLagIsFirstOrder) {
  const model::VehicleParams v = wu2018();
  Plant plant(v, PlantParams{}, TruthState{});
  const double tau = v.t200.time_constant_s;
  const int n = static_cast<int>(std::lround(tau / plant.dt_s()));
  for (int i = 0; i < n; ++i) plant.step({0, 0, 0, 0, 1, 0});
  EXPECT_NEAR(plant.thrust_N()[4], kFwd * (1 - std::exp(-1.0)), 1e-6 * kFwd);
  EXPECT_EQ(plant.thrust_N()[5], 0.0);
  // Without dynamics the thrust is the static map at once.
  PlantParams pp;
  pp.thruster_dynamics = false;
  Plant fast(v, pp, TruthState{});
  fast.step({0, 0, 0, 0, 1, 0});
  EXPECT_DOUBLE_EQ(fast.thrust_N()[4], kFwd);
  // Power model: one thruster at full thrust draws ~24 A at 16 V.
  EXPECT_NEAR(fast.electrical_power_W(), 16.0 * 24.0, 1e-9);
}

TEST(Plant, DriftsWithTheCurrent) {
  model::VehicleParams v = wu2018();
  v.body.buoyancy_N = v.body.weight_N;
  const Eigen::Vector3d current(0.15, -0.1, 0.0);
  const TruthState s = run(v, {0, 0, 0, 0, 0, 0}, 60.0, current);
  const Eigen::Vector3d v_W = s.q_WB.toRotationMatrix() * s.v_B_m_s;
  EXPECT_TRUE(v_W.isApprox(current, 1e-3)) << v_W.transpose();
}

TEST(Plant, WorldAccelerationIsTheDerivativeOfWorldVelocity) {
  const model::VehicleParams v = wu2018();
  TruthState x0;
  x0.q_WB = quaternion_from_rpy(0.1, 0.05, 0.7);
  x0.v_B_m_s = {0.3, 0.1, -0.05};
  x0.w_B_rad_s = {0.05, -0.02, 0.3};
  Plant plant(v, PlantParams{}, x0);
  const ThrusterCommands c{0.5, -0.4, 0.3, 0.6, 0.2, -0.3};
  for (int i = 0; i < 100; ++i) plant.step(c);
  const TruthState a = plant.state();
  plant.step(c);
  const TruthState b = plant.state();
  const Eigen::Vector3d vw_a = a.q_WB * a.v_B_m_s, vw_b = b.q_WB * b.v_B_m_s;
  const Eigen::Vector3d fd = (vw_b - vw_a) / plant.dt_s();
  EXPECT_TRUE(fd.isApprox(0.5 * (a.a_W_m_s2 + b.a_W_m_s2), 1e-3)) << fd.transpose() << " vs " << a.a_W_m_s2.transpose();
  EXPECT_EQ(b.stamp, 101 * from_seconds(plant.dt_s()));
}

TEST(Plant, NonFiniteCommandsAreCountedAndIgnored) {
  const model::VehicleParams v = wu2018();
  Plant plant(v, PlantParams{}, TruthState{});
  plant.step({std::nan(""), 0, 0, 0, 0, INFINITY});
  EXPECT_EQ(plant.rejected_commands(), 2);
  EXPECT_TRUE(plant.state().v_B_m_s.allFinite());
  EXPECT_EQ(plant.thrust_N()[0], 0.0);
}

// Red-team finding (issue 19): linear_damping[3] = 1e6 made `netpen plant` write an all-NaN
// state.csv. RK4's real-axis stability bound |lambda dt| <= 2.785, with lambda = d / m for one
// decoupled DoF, is checked at construction; a state that still goes non-finite stops the step.
TEST(Plant, RejectsDampingTooStiffForRk4AtItsRate) {
  model::VehicleParams v = wu2018();
  PlantParams pp;  // 1 kHz
  // Heave: m_w = mass + added mass; the bound is d <= 2.785 m_w rate_hz (off-diagonal M terms
  // are small for this vehicle, hence the 5 % margins).
  const double m_w = v.body.mass_kg + v.body.added_mass[2];
  v.body.linear_damping[2] = 0.95 * 2.785 * m_w * pp.rate_hz;
  EXPECT_NO_THROW(Plant(v, pp, TruthState{}));
  v.body.linear_damping[2] = 1.05 * 2.785 * m_w * pp.rate_hz;
  EXPECT_THROW(Plant(v, pp, TruthState{}), std::invalid_argument);
  pp.rate_hz *= 1.1;  // a shorter step makes it stable again
  EXPECT_NO_THROW(Plant(v, pp, TruthState{}));
  pp.damping = false;  // analysis mode: no damping, nothing to check
  pp.rate_hz = 1000.0;
  EXPECT_NO_THROW(Plant(v, pp, TruthState{}));
}

TEST(Plant, StopsInsteadOfIntegratingToNan) {
  const model::VehicleParams v = wu2018();
  Plant plant(v, PlantParams{}, TruthState{});
  const TruthState before = plant.state();
  // A wrench no vehicle meets: the state overflows to inf within the step.
  Vector6d huge = Vector6d::Zero();
  huge[0] = 1e308;
  EXPECT_THROW(plant.step({0, 0, 0, 0, 0, 0}, Eigen::Vector3d::Zero(), huge, 1e-3), std::runtime_error);
  EXPECT_EQ(plant.state().stamp, before.stamp);
  EXPECT_TRUE(plant.state().v_B_m_s.allFinite());
}

}  // namespace
}  // namespace netpen::sim
