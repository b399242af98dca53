// The honest twin's actuation half (issue 15): the thruster, battery, hull and water draws and the
// plant physics they switch on, each against a derivation by hand or an invariant.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "netpen/core/angles.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/model/vehicle_params.hpp"
#include "netpen/sim/disturbances.hpp"
#include "netpen/sim/perturbation.hpp"
#include "netpen/sim/plant.hpp"
#include "netpen/sim/sim_world.hpp"

namespace netpen::sim {
namespace {

constexpr double kKgf = 9.80665;

model::VehicleParams wu2018() { return model::load_vehicle_params(std::string(NETPEN_CONFIG_DIR) + "/worlds/vehicles/bluerov2.yaml"); }

// The tank world with its perturbations enabled and the selection given.
SimWorld tank_twin(const std::string& selection = "all") {
  SimWorld w = load_sim_world("tank");
  w.perturbations.enabled = true;
  w.perturbations.selection = PerturbationSelection::parse(selection);
  return w;
}

double value(const PerturbationDraw& d, const std::string& name) {
  const std::optional<double> v = d.find(name);
  if (!v) ADD_FAILURE() << "no draw named " << name;
  return v.value_or(NAN);
}

std::string error_of(const std::string& yaml) {
  try {
    parse_perturbation_spec(io::YamlNode::parse_string(yaml, "w.yaml"));
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ActuationDraw, TheTankWorldsSectionParsesAndIsOff) {
  const SimWorld design = load_sim_world("tank");
  EXPECT_FALSE(design.perturbations.enabled);
  const ActuationPerturbationSpec& a = design.perturbations.actuation;
  ASSERT_TRUE(a.deadband_half_width_us && a.thrust_scale && a.time_constant_s && a.battery && a.hydrodynamics);
  EXPECT_EQ(a.thrust_scale->lo, 0.9);
  EXPECT_EQ(a.battery->end_V, 14.8);
  EXPECT_EQ(a.hydrodynamics->source, "bluerov2-heavy-vonbenzon2022");
  EXPECT_TRUE(a.slosh_force);
  EXPECT_FALSE(load_sim_world("sea-cage").perturbations.enabled);
}

TEST(ActuationDraw, DeadbandScaleAndLagLieInTheirDistributionsOverManySeeds) {
  const SimWorld design = tank_twin("thrusters");
  double scale_sum = 0.0, scale_min = 2.0, scale_max = 0.0, db_min_us = 1e9, db_max_us = 0.0, tau_min = 9.0, tau_max = 0.0;
  int n = 0;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    PerturbationDraw d;
    const SimWorld w = draw_true_world(design, seed, &d);
    for (const EscTruth& e : w.plant.esc) {
      ASSERT_GE(e.thrust_scale, 0.9);
      ASSERT_LE(e.thrust_scale, 1.1);
      ASSERT_GE(e.deadband_half_width_us, 25.0);
      ASSERT_LE(e.deadband_half_width_us, 39.0);
      scale_sum += e.thrust_scale;
      scale_min = std::min(scale_min, e.thrust_scale);
      scale_max = std::max(scale_max, e.thrust_scale);
      db_min_us = std::min(db_min_us, e.deadband_half_width_us);
      db_max_us = std::max(db_max_us, e.deadband_half_width_us);
      ++n;
    }
    tau_min = std::min(tau_min, w.plant.thruster_time_constant_s);
    tau_max = std::max(tau_max, w.plant.thruster_time_constant_s);
    EXPECT_EQ(value(d, "thruster4.scale"), w.plant.esc[3].thrust_scale);
    EXPECT_NEAR(value(d, "thruster2.deadband_half_width_s"), w.plant.esc[1].deadband_half_width_us * 1e-6, 1e-15);
    // Only the thrusters group is selected: the battery, plant and water keep their design values.
    EXPECT_FALSE(w.plant.battery.enabled);
    EXPECT_FALSE(w.plant.free_surface.enabled);
    EXPECT_EQ(w.vehicle.body.linear_damping, design.vehicle.body.linear_damping);
  }
  // Uniform on [0.9, 1.1]: mean 1.0, standard error 0.2 / sqrt(12 n); the draws fill the range.
  EXPECT_NEAR(scale_sum / n, 1.0, 4.0 * 0.2 / std::sqrt(12.0 * n));
  EXPECT_LT(scale_min, 0.901);
  EXPECT_GT(scale_max, 1.099);
  EXPECT_LT(db_min_us, 25.1);
  EXPECT_GT(db_max_us, 38.9);
  EXPECT_LT(tau_min, 0.052);
  EXPECT_GT(tau_max, 0.198);
}

TEST(ActuationDraw, TheSameSeedGivesTheSameDrawAndEffectsDrawIndependently) {
  PerturbationDraw a, b, c, only_scale;
  draw_true_world(tank_twin(), 11, &a);
  draw_true_world(tank_twin(), 11, &b);
  draw_true_world(tank_twin(), 12, &c);
  draw_true_world(tank_twin("thrusters.scale"), 11, &only_scale);
  EXPECT_EQ(a.values, b.values);
  EXPECT_NE(a.values, c.values);
  // Switching the other effects off does not move the scale draw (each effect has its own stream).
  ASSERT_EQ(only_scale.values.size(), 6u);
  for (int i = 1; i <= 6; ++i) {
    const std::string name = "thruster" + std::to_string(i) + ".scale";
    EXPECT_EQ(value(only_scale, name), value(a, name));
  }
  PerturbationDraw none;
  draw_true_world(tank_twin("none"), 11, &none);
  EXPECT_TRUE(none.values.empty());
}

TEST(ActuationDraw, HydrodynamicsComeFromTheOtherPublishedSet) {
  const SimWorld design = tank_twin("plant.hydrodynamics");
  PerturbationDraw d;
  const SimWorld w = draw_true_world(design, 1, &d);
  const model::VehicleParams vb = model::load_vehicle_params(std::string(NETPEN_CONFIG_DIR) +
                                                             "/vehicles/bluerov2-heavy-vonbenzon2022.yaml");
  EXPECT_EQ(w.vehicle.body.added_mass, vb.body.added_mass);
  EXPECT_EQ(w.vehicle.body.quadratic_damping, vb.body.quadratic_damping);
  EXPECT_EQ(value(d, "plant.quadratic_damping.heave"), 190.0);
  // The onboard nominal model (config/vehicles/bluerov2.yaml, Wu 2018) differs in every hydrodynamic row.
  const model::VehicleParams nominal = model::load_vehicle_params(std::string(NETPEN_CONFIG_DIR) + "/vehicles/bluerov2.yaml");
  EXPECT_NE(w.vehicle.body.linear_damping, nominal.body.linear_damping);
  EXPECT_NE(w.vehicle.body.added_mass, nominal.body.added_mass);
  // The rigid body stays the design vehicle's.
  EXPECT_EQ(w.vehicle.body.mass_kg, design.vehicle.body.mass_kg);
  // A set identical to the world's vehicle is refused at its line.
  SimWorld same = design;
  same.perturbations.actuation = parse_actuation_perturbation_spec(io::YamlNode::parse_string(
      "plant:\n  hydrodynamics: " + std::string(NETPEN_CONFIG_DIR) + "/worlds/vehicles/bluerov2.yaml\n", "w.yaml"));
  try {
    draw_true_world(same, 1);
    FAIL() << "accepted the nominal set as the truth";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("w.yaml:2: plant.hydrodynamics"), std::string::npos) << e.what();
  }
}

TEST(ActuationDraw, BadInputNamesItsFileLineAndKey) {
  EXPECT_NE(error_of("actuation:\n  thrusters:\n    scale: [1.1, 0.9]\n").find("w.yaml:3: actuation.thrusters.scale: the lower bound"),
            std::string::npos)
      << error_of("actuation:\n  thrusters:\n    scale: [1.1, 0.9]\n");
  EXPECT_NE(error_of("actuation:\n  thrusters:\n    scale: [0.9, 3.0]\n").find("w.yaml:3: actuation.thrusters.scale"),
            std::string::npos);
  EXPECT_NE(error_of("actuation:\n  thrusters:\n    time_constant_s: [0.1]\n").find("w.yaml:3"), std::string::npos);
  const std::string sag =
      "actuation:\n  battery:\n    start_V: 15.0\n    end_V: 15.5\n    duration_s: 60\n"
      "    low_table: {voltage_V: 14, pwm_us: [1100, 1472, 1528, 1900], thrust_kgf: [-3.5, 0, 0, 4.5]}\n";
  EXPECT_NE(error_of(sag).find("w.yaml:4: actuation.battery.end_V: the battery sags"), std::string::npos) << error_of(sag);
  const std::string high_table =
      "actuation:\n  battery:\n    start_V: 16.0\n    end_V: 14.8\n    duration_s: 60\n"
      "    low_table: {voltage_V: 15, pwm_us: [1100, 1472, 1528, 1900], thrust_kgf: [-3.5, 0, 0, 4.5]}\n";
  EXPECT_NE(error_of(high_table).find("w.yaml:6: actuation.battery.low_table: its voltage_V"), std::string::npos)
      << error_of(high_table);
  const std::string bad_table =
      "actuation:\n  battery:\n    start_V: 16.0\n    end_V: 14.8\n    duration_s: 60\n"
      "    low_table: {voltage_V: 14, pwm_us: [1100, 1472, 1528, 1900], thrust_kgf: [-3.5, 0, 0]}\n";
  EXPECT_NE(error_of(bad_table).find("w.yaml:6: actuation.battery.low_table.thrust_kgf"), std::string::npos)
      << error_of(bad_table);
  EXPECT_NE(error_of("actuation:\n  plant:\n    free_surface: {hull_height_m: -1}\n").find("w.yaml:3"), std::string::npos);
  EXPECT_NE(error_of("actuation:\n  water:\n    slosh_forse: true\n").find("slosh_forse"), std::string::npos);
  EXPECT_NE(error_of("actuation:\n  plant:\n    hydrodynamics: no-such-file.yaml\n").find("w.yaml:3: actuation.plant.hydrodynamics"),
            std::string::npos);
  // A start voltage above the vehicle's 16 V table is found when drawn, at the block's line.
  SimWorld w = tank_twin("battery");
  w.perturbations.actuation = parse_actuation_perturbation_spec(io::YamlNode::parse_string(
      "battery:\n  start_V: 16.8\n  end_V: 14.8\n  duration_s: 60\n"
      "  low_table: {voltage_V: 14, pwm_us: [1100, 1472, 1528, 1900], thrust_kgf: [-3.5, 0, 0, 4.5]}\n",
      "v.yaml"));
  try {
    draw_true_world(w, 1);
    FAIL() << "extrapolated above the vehicle's table";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("v.yaml:2: battery: start_V"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// The plant physics the draws switch on.

TEST(ActuationPlant, SpinUpLagFollowsTheFirstOrderSolution) {
  PlantParams pp;
  pp.thruster_time_constant_s = 0.15;
  TruthState start;
  start.p_WB_m = {0, 0, 5};
  Plant plant(wu2018(), pp, start);
  const double target = plant.static_thrust_N(0, 0.5);  // 1700 us: 1.82 kgf
  EXPECT_NEAR(target, 1.82 * kKgf, 1e-9);
  for (int k = 1; k <= 450; ++k) {
    plant.step({0.5, 0, 0, 0, 0, 0});
    if (k % 75 == 0) {
      const double t = k * plant.dt_s();
      EXPECT_NEAR(plant.thrust_N()[0], target * (1.0 - std::exp(-t / 0.15)), 1e-7 * target) << t;
    }
  }
}

TEST(ActuationPlant, EscScaleAndDeadbandShapeTheStaticThrust) {
  PlantParams pp;
  pp.esc[2] = {0.9, 35.0};
  const Plant plant(wu2018(), pp, TruthState{});
  EXPECT_NEAR(plant.static_thrust_N(2, 1.0), 0.9 * 5.25 * kKgf, 1e-9);
  EXPECT_EQ(plant.static_thrust_N(2, 34.0 / 400), 0.0);   // inside this ESC's +-35 us
  EXPECT_GT(plant.static_thrust_N(0, 34.0 / 400), 0.0);   // outside the table's +-28 us
  EXPECT_NEAR(plant.static_thrust_N(0, 1.0), 5.25 * kKgf, 1e-9);
}

TEST(ActuationPlant, BatterySagsLinearlyAndTheThrustFollowsTheTables) {
  SimWorld w = tank_twin("battery.sag");
  const SimWorld t = draw_true_world(w, 3);
  ASSERT_TRUE(t.plant.battery.enabled);
  PlantParams pp = t.plant;
  pp.battery.duration_s = 0.2;  // the tank's 90 s, shortened for the test
  TruthState start;
  start.p_WB_m = {0, 0, 5};
  Plant plant(t.vehicle, pp, start);
  EXPECT_DOUBLE_EQ(plant.battery_voltage_V(), 16.0);
  EXPECT_NEAR(plant.static_thrust_N(0, 1.0), 5.25 * kKgf, 1e-9);
  for (int k = 0; k < 100; ++k) plant.step({});
  EXPECT_NEAR(plant.battery_voltage_V(), 15.4, 1e-9);  // half way
  for (int k = 0; k < 200; ++k) plant.step({});
  EXPECT_NEAR(plant.battery_voltage_V(), 14.8, 1e-12);  // held after duration_s
  // 14.8 V: 0.6 * 4.53 + 0.4 * 5.25 kgf at full stick, 0.6 * 0.518 + 0.4 * 0.60 at 1600 us.
  EXPECT_NEAR(plant.static_thrust_N(0, 1.0), 4.818 * kKgf, 1e-9);
  EXPECT_NEAR(plant.static_thrust_N(5, 0.25), (0.6 * 0.518 + 0.4 * 0.60) * kKgf, 1e-9);
}

TEST(ActuationPlant, FreeSurfaceBuoyancyIsTheSubmergedFraction) {
  const model::VehicleParams v = wu2018();
  PlantParams pp;
  pp.free_surface = {true, 0.254};
  // The CB (at the origin for Wu 2018) on the surface: half the hull is out of the water.
  TruthState s;
  s.p_WB_m = {0, 0, 0.0};
  Plant plant(v, pp, s);
  EXPECT_DOUBLE_EQ(plant.submerged_fraction(), 0.5);
  // From rest, level: (m + Z_wdot) w_dot = W - B f (no damping or Coriolis at rest; the CG offset
  // couples surge and sway to pitch and roll, not heave): (112.8 - 57.4) / (11.5 + 14.57).
  plant.step({}, Eigen::Vector3d::Zero(), Vector6d::Zero(), 1e-4);
  EXPECT_NEAR(plant.state().a_W_m_s2.z(), (112.8 - 0.5 * 114.8) / (11.5 + 14.57), 1e-3);
  for (const auto& [z, f] : {std::pair{0.127, 1.0}, {0.2, 1.0}, {0.0635, 0.75}, {-0.127, 0.0}, {-1.0, 0.0}}) {
    s.p_WB_m.z() = z;
    plant.reset(s);
    EXPECT_NEAR(plant.submerged_fraction(), f, 1e-12) << z;
  }
}

TEST(ActuationPlant, APositivelyBuoyantVehicleFloatsAtItsDraftInsteadOfFlyingOut) {
  const model::VehicleParams v = wu2018();
  TruthState s;
  s.p_WB_m = {0, 0, 1.0};
  PlantParams pp;
  // Today's plant: 2 N of net buoyancy and nothing stops it at the surface.
  Plant flying(v, pp, s);
  for (int k = 0; k < 60000; ++k) flying.step({});
  EXPECT_LT(flying.state().p_WB_m.z(), -5.0);
  // With the free surface it rests where W = B f: z_CB = h (W / B - 1/2).
  pp.free_surface = {true, 0.254};
  Plant floating(v, pp, s);
  for (int k = 0; k < 60000; ++k) floating.step({});
  const double z_expected = 0.254 * (112.8 / 114.8 - 0.5);  // 0.1226 m: the hull's top 4.4 mm out
  EXPECT_NEAR(floating.state().p_WB_m.z(), z_expected, 2e-3);
  EXPECT_LT(std::abs(floating.state().v_B_m_s.z()), 2e-3);
}

TEST(ActuationWater, FroudeKrylovAndAddedMassForceByHand) {
  const model::VehicleParams v = wu2018();
  const double rho_v = v.body.buoyancy_N / kKgf;  // 11.706 kg of water displaced
  const Eigen::Vector3d a_W(0.3, 0.0, 0.0);
  const Vector6d w = water_acceleration_wrench_B(a_W, Eigen::Matrix3d::Identity(), rho_v, v.body.added_mass.head<3>(),
                                                 Eigen::Vector3d::Zero());
  // rho V (1 + C_a) a with C_a = X_udot / (rho V) = 5.5 / 11.706.
  EXPECT_NEAR(w[0], rho_v * (1.0 + 5.5 / rho_v) * 0.3, 1e-12);
  EXPECT_NEAR(w[0], (11.706 + 5.5) * 0.3, 1e-3);
  EXPECT_EQ(w.tail<5>().norm(), 0.0);
  // Heading east (yaw +90 deg), water accelerating north pushes the body toward its -y (left) side.
  const Eigen::Matrix3d R = quaternion_from_rpy(0.0, 0.0, kPi / 2).toRotationMatrix();
  const Vector6d e = water_acceleration_wrench_B(a_W, R, rho_v, v.body.added_mass.head<3>(), Eigen::Vector3d(0, 0, -0.01));
  EXPECT_NEAR(e[1], -(rho_v + 12.7) * 0.3, 1e-9);
  EXPECT_NEAR(e[0], 0.0, 1e-12);
  // The Froude-Krylov part acts at the CB, 1 cm above the origin: moment r_b x F_FK.
  EXPECT_NEAR(e[3], -(-0.01) * (-rho_v * 0.3), 1e-9);
}

TEST(ActuationWater, SloshAccelerationIsTheDerivativeOfItsVelocity) {
  DisturbanceParams p;
  p.slosh = {true, 0.01, 6.5, 90.0, 30.0, true};
  Disturbances d(p, 1);
  for (int k = 0; k < 5; ++k) {
    d.step(0.7);
    const Eigen::Vector3d v0 = d.slosh_current_W_m_s();
    const Eigen::Vector3d a = d.slosh_acceleration_W_m_s2();
    Disturbances ahead = d;
    ahead.step(1e-6);
    EXPECT_NEAR(((ahead.slosh_current_W_m_s() - v0) / 1e-6 - a).norm(), 0.0, 1e-7);
    // Amplitude 0.01 m/s at 2 pi / 6.5 rad/s: |a| <= 9.67 mm/s^2, along the flow axis (east).
    EXPECT_LE(a.norm(), 0.01 * 2 * kPi / 6.5 + 1e-15);
    EXPECT_NEAR(a.x(), 0.0, 1e-15);
  }
}

}  // namespace
}  // namespace netpen::sim
