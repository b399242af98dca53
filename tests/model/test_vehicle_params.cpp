#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "netpen/io/atomic_file.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/model/vehicle_params.hpp"

namespace netpen::model {
namespace {

const std::string kDir = std::string(NETPEN_CONFIG_DIR) + "/vehicles/";

std::string error_of_text(const std::string& text) {
  try {
    parse_vehicle_params(io::YamlNode::parse_string(text, "v.yaml"));
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string base_text() { return io::read_file(kDir + "bluerov2.yaml"); }

// Replaces the first occurrence of `from` in the vehicle file text.
std::string edited(const std::string& from, const std::string& to) {
  std::string s = base_text();
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(VehicleParams, LoadsWu2018) {
  const VehicleParams v = load_vehicle_params(kDir + "bluerov2.yaml");
  EXPECT_EQ(v.name, "bluerov2");
  EXPECT_DOUBLE_EQ(v.body.mass_kg, 11.5);
  EXPECT_DOUBLE_EQ(v.body.buoyancy_N - v.body.weight_N, 2.0);
  EXPECT_DOUBLE_EQ(v.body.added_mass[2], 14.57);
  EXPECT_DOUBLE_EQ(v.body.quadratic_damping[0], 18.18);
  EXPECT_EQ(v.allocation.policy, SaturationPolicy::kPrioritiseDepthYaw);
  // The YAML geometry is the standard frame.
  EXPECT_TRUE(v.geometry.matrix6().isApprox(ThrusterGeometry::bluerov2_standard().matrix6(), 1e-12));
  EXPECT_NEAR(T200(v.t200).max_forward_thrust_N(), 5.25 * 9.80665, 1e-9);
}

TEST(VehicleParams, LoadsVonBenzon2022) {
  const VehicleParams v = load_vehicle_params(kDir + "bluerov2-heavy-vonbenzon2022.yaml");
  EXPECT_DOUBLE_EQ(v.body.mass_kg, 13.5);
  EXPECT_DOUBLE_EQ(v.body.r_b_B_m.z(), -0.01);
  EXPECT_DOUBLE_EQ(v.body.quadratic_damping[1], 217.0);
}

TEST(VehicleParams, FourDofReduction) {
  const VehicleParams v = load_vehicle_params(kDir + "bluerov2.yaml");
  const Rov4DofParams p = v.rov4dof();
  EXPECT_DOUBLE_EQ(p.mass_diag[0], 11.5 + 5.5);
  EXPECT_DOUBLE_EQ(p.mass_diag[1], 11.5 + 12.7);
  EXPECT_DOUBLE_EQ(p.mass_diag[2], 11.5 + 14.57);
  EXPECT_DOUBLE_EQ(p.mass_diag[3], 0.16 + 0.12);  // CG on the z axis: I_zz(O) = I_zz(G)
  EXPECT_DOUBLE_EQ(p.linear_damping[3], 0.07);
  EXPECT_DOUBLE_EQ(p.quadratic_damping[3], 1.55);
  EXPECT_DOUBLE_EQ(p.coriolis_m11_kg, p.mass_diag[0]);
}

TEST(VehicleParams, RejectsUnknownKey) {
  EXPECT_NE(error_of_text(edited("  mass_kg: 11.5", "  mass_kg: 11.5\n  colour: yellow")).find("rigid_body.colour: unknown key"),
            std::string::npos);
}

TEST(VehicleParams, RejectsMissingKey) {
  const std::string e = error_of_text(edited("  mass_kg: 11.5", ""));
  EXPECT_NE(e.find("rigid_body.mass_kg: missing required key"), std::string::npos) << e;
}

TEST(VehicleParams, RejectsNanAndInf) {
  std::string e = error_of_text(edited("mass_kg: 11.5", "mass_kg: .nan"));
  EXPECT_NE(e.find("must be finite"), std::string::npos) << e;
  e = error_of_text(edited("weight_N: 112.8", "weight_N: .inf"));
  EXPECT_NE(e.find("rigid_body.weight_N"), std::string::npos) << e;
}

TEST(VehicleParams, RejectsOutOfRange) {
  const std::string e = error_of_text(edited("linear_damping: [4.03", "linear_damping: [-4.03"));
  EXPECT_NE(e.find("hydrodynamics.linear_damping"), std::string::npos) << e;
  EXPECT_EQ(e.rfind("v.yaml:", 0), 0u) << e;  // file:line: first
}

TEST(VehicleParams, RejectsMisorderedThrusters) {
  const std::string e = error_of_text(edited("{name: M1,", "{name: M2,"));
  EXPECT_NE(e.find("ArduSub order"), std::string::npos) << e;
}

TEST(VehicleParams, RejectsInconsistentT200Table) {
  const std::string e = error_of_text(edited("thrust_kgf: [-4.07, -2.71", "thrust_kgf: [-2.71, -4.07"));
  EXPECT_NE(e.find("t200"), std::string::npos) << e;
}

TEST(VehicleParams, RejectsUnknownSaturationPolicy) {
  const std::string e = error_of_text(edited("saturation_policy: prioritise_depth_yaw", "saturation_policy: maybe"));
  EXPECT_NE(e.find("allocation.saturation_policy: must be one of"), std::string::npos) << e;
}

}  // namespace
}  // namespace netpen::model
