// io::Installation: the frame tree is resolved to the body by composing parent poses (checked
// against hand-composed transforms), and every malformed tree is a ConfigError naming file:line and
// the key.
#include <gtest/gtest.h>

#include "netpen/io/installation.hpp"

namespace netpen::io {
namespace {

Installation parse(const std::string& text, const std::vector<std::string>& required = {}) {
  return Installation::parse(YamlNode::parse_string(text, "inst.yaml"), required);
}

std::string error_of(const std::string& text, const std::vector<std::string>& required = {}) {
  try {
    parse(text, required);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Installation, ChainsComposeToTheBody) {
  const Installation inst = parse(
      "frames:\n"
      "  body: {}\n"
      "  housing: {parent: body, position_m: [0.2, 0.0, 0.1], rpy_deg: [0, 0, 90]}\n"
      "  camera0: {parent: housing, position_m: [0.05, 0.0, 0.0], rotation: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}\n"
      "  depth: {parent: body, position_m: [-0.15, 0, 0]}\n");
  // housing: yawed 90 deg, so its x axis is the body's y axis.
  const Pose3& X_BH = inst.X_B("housing");
  EXPECT_TRUE(X_BH.translation().isApprox(Eigen::Vector3d(0.2, 0.0, 0.1)));
  EXPECT_NEAR((X_BH.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
  // camera0 is 5 cm along the housing's x (= body y) from the housing origin.
  const Pose3& X_BC = inst.X_B("camera0");
  EXPECT_NEAR((X_BC.translation() - Eigen::Vector3d(0.2, 0.05, 0.1)).norm(), 0.0, 1e-15);
  Eigen::Matrix3d R_HC;
  R_HC << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  EXPECT_NEAR((X_BC.linear() - X_BH.linear() * R_HC).norm(), 0.0, 1e-15);
  // A 'rotation' is taken exactly: no trigonometry.
  const Installation direct = parse("frames:\n  body: {}\n  c: {parent: body, rotation: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}\n");
  EXPECT_EQ(direct.X_B("c").linear(), R_HC);
  EXPECT_EQ(inst.X_B("body").matrix(), Pose3::Identity().matrix());
  EXPECT_EQ(inst.frames(), (std::vector<std::string>{"body", "camera0", "depth", "housing"}));
}

TEST(Installation, MalformedTreesAreRejectedWithFileLineAndKey) {
  EXPECT_NE(error_of("frames:\n  body: {}\n  imu: {parent: bogus}\n").find("inst.yaml:3"), std::string::npos);
  EXPECT_NE(error_of("frames:\n  body: {}\n  imu: {parent: bogus}\n").find("unknown frame 'bogus'"), std::string::npos);
  const std::string cycle = error_of("frames:\n  body: {}\n  a: {parent: b}\n  b: {parent: a}\n");
  EXPECT_NE(cycle.find("cycle"), std::string::npos) << cycle;
  const std::string nan = error_of("frames:\n  body: {}\n  imu: {parent: body, position_m: [0, .nan, 0]}\n");
  EXPECT_NE(nan.find("inst.yaml:3"), std::string::npos) << nan;
  EXPECT_NE(nan.find("position_m"), std::string::npos) << nan;
  const std::string missing = error_of("frames:\n  body: {}\n  imu: {parent: body}\n", {"imu", "dvl"});
  EXPECT_NE(missing.find("missing frame 'dvl'"), std::string::npos) << missing;
  EXPECT_NE(error_of("frames:\n  body: {}\n  base: {}\n").find("second root"), std::string::npos);
  EXPECT_NE(error_of("frames:\n  b0: {}\n").find("must be called 'body'"), std::string::npos);
  EXPECT_NE(error_of("frames:\n  body: {position_m: [1, 0, 0]}\n").find("root frame has no parent"), std::string::npos);
  const std::string skew =
      error_of("frames:\n  body: {}\n  c: {parent: body, rotation: [[1, 0, 0], [0, 1, 0], [0, 0.1, 1]]}\n");
  EXPECT_NE(skew.find("is not a rotation"), std::string::npos) << skew;
  const std::string mirror =
      error_of("frames:\n  body: {}\n  c: {parent: body, rotation: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}\n");
  EXPECT_NE(mirror.find("is not a rotation"), std::string::npos) << mirror;
  const std::string typo = error_of("frames:\n  body: {}\n  imu: {parent: body, positon_m: [0, 0, 0]}\n");
  EXPECT_NE(typo.find("positon_m"), std::string::npos) << typo;
  EXPECT_NE(error_of("frames:\n  body: {}\n  c: {parent: body, rpy_deg: [0, 0, 0], rotation: [[1,0,0],[0,1,0],[0,0,1]]}\n")
                .find("not both"),
            std::string::npos);
  EXPECT_NE(error_of("framez: {}\n").find("frames"), std::string::npos);
}

}  // namespace
}  // namespace netpen::io
