// Truth plant (6-DoF sim::Plant, T200 lag, allocator) with ground-truth state on the tank-line
// pass: the issue-7 acceptance comparison of the beyond-the-paper controllers against the paper NFC
// in the "current + noise" case, at the runner's 50 Hz control rate. Fixed seed; ~1 s in total.
#include <gtest/gtest.h>

#include "netpen/control/load.hpp"
#include "netpen/model/thruster_allocation.hpp"
#include "tankline.hpp"

namespace netpen::control {
namespace {

struct Fixture : ::testing::Test {
  model::VehicleParams vehicle =
      model::load_vehicle_params(std::filesystem::path(NETPEN_CONFIG_DIR) / "vehicles" / "bluerov2.yaml");
  WrenchLimiter limiter = make_limiter(vehicle);
  eval::TanklineResult run(const std::string& name, const eval::TanklineCase& c) {
    auto ctrl = load_controller(resolve_controller(name), vehicle);
    return eval::run_tankline(*ctrl, vehicle, c);
  }
};

TEST_F(Fixture, BeyondPaperControllersMatchNfcMaeAtAThirdOfItsChatter) {
  const eval::TanklineCase c = eval::current_and_noise_case();
  const eval::TanklineResult nfc = run("nfc", c);
  for (const std::string name : {"nfc-dob", "stsmc"}) {
    const eval::TanklineResult r = run(name, c);
    EXPECT_LE(r.mae_x_m, 1.1 * nfc.mae_x_m) << name;
    EXPECT_LE(r.mae_z_m, 1.1 * nfc.mae_z_m) << name;
    EXPECT_LE(r.mae_yaw_rad, 1.1 * nfc.mae_yaw_rad) << name;
    EXPECT_LE(r.chatter_per_s, nfc.chatter_per_s / 3.0) << name;
    EXPECT_LT(r.energy_J, nfc.energy_J) << name;
  }
}

TEST_F(Fixture, CleanPassIsTrackedTightlyWithoutSaturation) {
  const eval::TanklineResult r = run("nfc-dob", eval::TanklineCase{});
  EXPECT_LT(r.mae_x_m, 1e-3);
  EXPECT_LT(r.mae_z_m, 1e-3);
  EXPECT_LT(r.mae_yaw_rad, 1e-3);
  EXPECT_EQ(r.saturated_fraction, 0.0);
}

TEST_F(Fixture, CurrentWithoutObserverLeavesOffsetThatObserverRemoves) {
  // Same soft gains with and without the observer (tau_e0 = 0): the current's drag is only removed
  // by the observer. No noise, so the difference is the offset alone.
  eval::TanklineCase c;
  c.current_W_m_s = Eigen::Vector3d(0.2, 0, 0);
  const eval::TanklineResult dob = run("nfc-dob", c);
  NfcParams soft = parse_nfc_params(io::YamlNode::load_file(resolve_controller("nfc-consistent")));
  const NfcDobParams dp = parse_nfc_dob_params(io::YamlNode::load_file(resolve_controller("nfc-dob")));
  soft.gains = dp.nfc.gains;
  Nfc plain(soft, limiter);
  const eval::TanklineResult r = eval::run_tankline(plain, vehicle, c);
  // Drag at 0.2 m/s across: 4.03 * 0.2 + 18.18 * 0.04 = 1.53 N; offset ~ F / (m11 |k1|) = 1.53 / 68 m.
  EXPECT_GT(r.mae_x_m, 0.015);
  EXPECT_LT(dob.mae_x_m, 0.1 * r.mae_x_m);
}

}  // namespace
}  // namespace netpen::control
