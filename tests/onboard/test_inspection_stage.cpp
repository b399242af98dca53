// The onboard inspection stage: the camera pose covariance from the EKF's body covariance (against a
// numeric differentiation of X_WC = X_WB X_BC under the error conventions), and the profile section.
#include <random>

#include <gtest/gtest.h>

#include "netpen/io/yaml_node.hpp"
#include "netpen/onboard/inspection_stage.hpp"
#include "netpen/onboard/profile.hpp"

namespace netpen::onboard {
namespace {

TEST(InspectionStage, CameraPoseCovarianceFollowsTheMount) {
  const Pose3 X_WB = make_pose(rotation_from_rpy(0.1, -0.2, 2.3), Eigen::Vector3d(3, -4, 5));
  const Pose3 X_BC = make_pose(rotation_from_rpy(-M_PI / 2, 0.0, -M_PI / 2), Eigen::Vector3d(0.25, 0.03, -0.04));
  // Numeric Jacobian of the camera error [δθ_C, δp_WC] w.r.t. the body error [δp_WB, δθ_B]:
  // R_WB = R̂ exp(δθ_B), p_WB = p̂ + δp_WB; δθ_C = log(R̂_WCᵀ R_WC), δp_WC = p_WC − p̂_WC.
  const Pose3 X_WC0 = X_WB * X_BC;
  Eigen::Matrix<double, 6, 6> J;
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Vector6d d = Vector6d::Zero();
    d(k) = h;
    const Pose3 X = make_pose(Eigen::Matrix3d(X_WB.linear() * so3_exp(d.tail<3>())),
                              Eigen::Vector3d(X_WB.translation() + d.head<3>()));
    const Pose3 X_WC = X * X_BC;
    J.col(k).head<3>() = so3_log(X_WC0.linear().transpose() * X_WC.linear()) / h;
    J.col(k).tail<3>() = (X_WC.translation() - X_WC0.translation()) / h;
  }
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  Eigen::Matrix<double, 6, 6> L;
  for (int i = 0; i < 36; ++i) L(i / 6, i % 6) = 0.1 * n01(rng);
  const Eigen::Matrix<double, 6, 6> S = L * L.transpose();
  const Matrix6d expected = J * S * J.transpose();
  const Matrix6d got = camera_pose_covariance(S, X_WB, X_BC);
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-6 * expected.cwiseAbs().maxCoeff()) << got << "\n\n" << expected;
}

TEST(InspectionStage, ProfileSectionIsStrict) {
  const auto p = load_onboard_profile("sea-cage");
  EXPECT_FALSE(p.inspection.enabled);  // off by default: no existing result changes
  EXPECT_EQ(p.inspection.mesh_pitch_m, 0.0275);
  EXPECT_FALSE(p.inspection.findings_path.empty());
  const auto parse = [](const std::string& text) {
    return parse_inspection_settings(io::YamlNode::parse_string(text, "p.yaml"));
  };
  EXPECT_TRUE(parse("enabled: true\n").enabled);
  try {
    parse("enabled: true\nmesh_pitch: 0.03\n");
    ADD_FAILURE() << "an unknown key was accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("p.yaml:2: mesh_pitch"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse("findings: no-such-file.yaml\n"), io::ConfigError);
}

}  // namespace
}  // namespace netpen::onboard
