// Controller YAML: shipped configs load, the resolver maps CLI names, bad configs give located errors.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "netpen/control/load.hpp"
#include "netpen/model/vehicle_params.hpp"

namespace netpen::control {
namespace {

const std::filesystem::path kDir = std::filesystem::path(NETPEN_CONFIG_DIR) / "controllers";

std::unique_ptr<Controller> from_text(const std::string& text) {
  return parse_controller(io::YamlNode::parse_string(text, "test.yaml"), WrenchLimiter::unlimited());
}

std::string read(const std::filesystem::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

void expect_error(const std::string& text, const std::string& needle) {
  try {
    from_text(text);
    ADD_FAILURE() << "no error, expected one containing '" << needle << "'";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.yaml:"), std::string::npos) << e.what();
  }
}

TEST(ControlLoad, EveryShippedConfigLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kDir)) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(load_controller(e.path(), WrenchLimiter::unlimited())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(ControlLoad, PaperConfigHoldsThePaperNumbers) {
  const NfcParams p = parse_nfc_params(io::YamlNode::load_file(kDir / "nfc-paper.yaml"));
  EXPECT_EQ(p.nominal.mass_diag, Vector4d(25.2, 25.2, 25.2, 0.402));
  EXPECT_EQ(p.nominal.coriolis_m11_kg, 12.5);
  EXPECT_EQ(p.nominal.coriolis_m22_kg, 12.5);
  EXPECT_EQ(p.nominal.linear_damping, Vector4d(5.5, 7.0, 8.0, 1.0));
  EXPECT_EQ(p.gains.k1, Vector4d(-300, -350, -1500, -250));
  EXPECT_EQ(p.gains.k2, Vector4d(-100, -70, -300, -60));
  EXPECT_EQ(p.tau_e0_W, Vector4d::Zero());
  const PidParams q = parse_pid_params(io::YamlNode::load_file(kDir / "pid-paper.yaml"));
  EXPECT_EQ(q.axes[0].kp, 350);  // throttle = surge
  EXPECT_EQ(q.axes[0].kd, 15);
  EXPECT_EQ(q.axes[1].kp, 400);  // lateral = sway
  EXPECT_EQ(q.axes[1].kd, 50);
  EXPECT_EQ(q.axes[2].kp, 500);
  EXPECT_EQ(q.axes[2].kd, 50);
  EXPECT_EQ(q.axes[3].kp, 150);
  EXPECT_EQ(q.axes[3].kd, 15);
}

TEST(ControlLoad, ConsistentConfigMatchesTheVehicleModelReduction) {
  const NfcParams p = parse_nfc_params(io::YamlNode::load_file(kDir / "nfc-consistent.yaml"));
  model::VehicleParams v;  // Wu 2018 defaults
  const std::filesystem::path vehicle = std::filesystem::path(NETPEN_CONFIG_DIR) / "vehicles" / "bluerov2.yaml";
  if (std::filesystem::exists(vehicle)) v = model::load_vehicle_params(vehicle);
  const model::Rov4DofParams r = v.rov4dof();
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(p.nominal.mass_diag[i], r.mass_diag[i], 1e-9) << i;
    EXPECT_NEAR(p.nominal.linear_damping[i], r.linear_damping[i], 1e-9) << i;
    EXPECT_NEAR(p.nominal.quadratic_damping[i], r.quadratic_damping[i], 1e-9) << i;
  }
  EXPECT_NEAR(p.nominal.coriolis_m11_kg, r.coriolis_m11_kg, 1e-9);
  EXPECT_NEAR(p.nominal.coriolis_m22_kg, r.coriolis_m22_kg, 1e-9);
  EXPECT_NEAR(p.nominal.weight_N, r.weight_N, 1e-9);
  EXPECT_NEAR(p.nominal.buoyancy_N, r.buoyancy_N, 1e-9);
}

TEST(ControlLoad, ResolverMapsCliNames) {
  EXPECT_EQ(resolve_controller("nfc").filename(), "nfc-paper.yaml");
  EXPECT_EQ(resolve_controller("pid").filename(), "pid-paper.yaml");
  EXPECT_EQ(resolve_controller("nfc-dob").filename(), "nfc-dob.yaml");
  EXPECT_EQ(resolve_controller((kDir / "stsmc.yaml").string()).filename(), "stsmc.yaml");
  EXPECT_THROW(resolve_controller("no-such-controller"), io::ConfigError);
  EXPECT_EQ(load_controller(resolve_controller("nfc"), WrenchLimiter::unlimited())->name(), "nfc");
  EXPECT_EQ(load_controller(resolve_controller("pid"), WrenchLimiter::unlimited())->name(), "pid");
}

TEST(ControlLoad, BadConfigsGiveLocatedErrors) {
  const std::string nfc = read(kDir / "nfc-paper.yaml");
  expect_error(replace(nfc, "k1: [-300.0, -350.0, -1500.0, -250.0]", "k1: [300.0, -350.0, -1500.0, -250.0]"), "Hurwitz");
  expect_error(replace(nfc, "k2: [-100.0, -70.0, -300.0, -60.0]", "k2: [-100.0, .nan, -300.0, -60.0]"), "k2");
  expect_error(replace(nfc, "k1: [-300.0, -350.0, -1500.0, -250.0]", "k1: [-300.0, -350.0, .inf, -250.0]"), "k1");
  expect_error(replace(nfc, "mass_diag: [25.2, 25.2, 25.2, 0.402]", "mass_diag: [25.2, 0.0, 25.2, 0.402]"), "singular");
  expect_error(replace(nfc, "tau_e0_W:", "tau_e0_typo:"), "tau_e0");
  expect_error(replace(nfc, "type: nfc", "type: lqr"), "type");
  expect_error(nfc + "extra_key: 1\n", "extra_key");
  const std::string pid = read(kDir / "pid-paper.yaml");
  expect_error(replace(pid, "kp: 350.0", "kp: -350.0"), "kp");
  expect_error(replace(pid, "anti_windup: clamping", "anti_windup: none"), "anti_windup");
  expect_error(replace(pid, "output_limit: 15.0", "output_limit: 0.0"), "output_limit");
  const std::string dob = read(kDir / "nfc-dob.yaml");
  expect_error(replace(dob, "bandwidth_rad_s: [", "bandwidth_rad_s: [0.0, "), "bandwidth_rad_s");
  const std::string st = read(kDir / "stsmc.yaml");
  expect_error(replace(st, "lambda: [", "lambda: [-1.0, "), "lambda");
}

}  // namespace
}  // namespace netpen::control
