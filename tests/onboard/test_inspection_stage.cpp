// The onboard inspection stage: the camera pose covariance from the EKF's body covariance (against a
// numeric differentiation of X_WC = X_WB X_BC under the error conventions), and the profile section.
#include <random>

#include <gtest/gtest.h>

#include "netpen/core/tag_geometry.hpp"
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

// A 640 x 480 pinhole camera, f = 400 px, principal point at the centre.
vision::CameraIntrinsics pinhole_640x480() {
  vision::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 400.0;
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

// The net mask against the closed form: a pinhole camera 2 m in front of a flat panel, looking
// square at it with image rows along depth, sees depth z(v) = z_C + 2 (v - cy) / fy at row v. A
// cell is off the net exactly when z at its centre row lies outside [top + margin, bottom - margin].
TEST(InspectionStage, NetMaskLeavesOutWhatIsAboveOrBelowTheNet) {
  const vision::CameraIntrinsics k = pinhole_640x480();
  const vision::CameraModel camera(k);
  const Polygon2 square{{-5, -5}, {5, -5}, {5, 5}, {-5, 5}};
  const NetFrame net(square, 0.0, 3.0);
  const int cell = 16;
  const auto rays = net_mask_rays_C(camera, 640, 480, cell);
  ASSERT_EQ(rays.size(), 40u * 30u);
  // C: z forward = +x_W, y down = +z_W (depth), x = y_C x z_C = +y_W.
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = Eigen::Vector3d::UnitY();
  R_WC.col(1) = Eigen::Vector3d::UnitZ();
  R_WC.col(2) = Eigen::Vector3d::UnitX();
  for (const double z_C : {0.3, 2.5, 1.5}) {
    const Pose3 X_WC = make_pose(R_WC, Eigen::Vector3d(3.0, 0.0, z_C));
    std::int64_t off = -1;
    const auto rects = off_net_cells_px(rays, 640, 480, cell, X_WC, net, 0.05, &off);
    int expected_rows = 0;
    for (int r = 0; r < 30; ++r) {
      const double v = r * cell + 7.5;
      const double z = z_C + 2.0 * (v - k.cy) / k.fy;
      if (z < 0.05 || z > 2.95) ++expected_rows;
    }
    EXPECT_EQ(off, 40 * expected_rows) << "z_C " << z_C;
    ASSERT_EQ(rects.size(), static_cast<std::size_t>(expected_rows)) << "z_C " << z_C;  // one full-width run per row
    for (const auto& q : rects) {
      ASSERT_EQ(q.size(), 4u);
      EXPECT_EQ(q[0].x(), -0.5);
      EXPECT_EQ(q[1].x(), 639.5);
      const double v = q[0].y() + 0.5 + 7.5;  // the cell's centre row
      const double z = z_C + 2.0 * (v - k.cy) / k.fy;
      EXPECT_TRUE(z < 0.05 || z > 2.95) << "masked row at depth " << z;
    }
  }
  // Looking up at the surface from inside the cage: no ray meets the net between its depths.
  Eigen::Matrix3d R_up;
  R_up.col(0) = Eigen::Vector3d::UnitY();
  R_up.col(1) = Eigen::Vector3d::UnitX();
  R_up.col(2) = -Eigen::Vector3d::UnitZ();
  std::int64_t off = 0;
  const auto all = off_net_cells_px(rays, 640, 480, cell, make_pose(R_up, Eigen::Vector3d(0, 0, 1.0)), net, 0.05, &off);
  EXPECT_EQ(off, 1200);
  EXPECT_EQ(all.size(), 30u);
  EXPECT_THROW(off_net_cells_px(rays, 641, 480, cell, Pose3::Identity(), net, 0.05), std::invalid_argument);
}

// A map tag's mask: its corners grown about the centre, by the pinhole projection u = fx X/Z + cx.
TEST(InspectionStage, MapTagsAreMaskedWhereThePoseEstimatePutsThem) {
  const vision::CameraIntrinsics k = pinhole_640x480();
  const vision::CameraModel camera(k);
  // A 0.16 m tag 2 m in front of the camera (C = W), 0.3 m to the right.
  std::array<Eigen::Vector3d, 4> corners;
  for (int i = 0; i < 4; ++i)
    corners[static_cast<std::size_t>(i)] = Eigen::Vector3d(0.3, 0.0, 2.0) + tag_corner_in_tag(i, 0.16);
  const auto poly = map_tag_polygon_px(camera, Pose3::Identity(), corners, 1.25, 0.02, 6.0);
  ASSERT_TRUE(poly.has_value());
  ASSERT_EQ(poly->size(), 4u);
  for (int i = 0; i < 4; ++i) {
    // 1.25 x 0.16 m = 0.2 m, then 2 cm more on each side: a 0.24 m square, i.e. 1.5 x the edge.
    const Eigen::Vector3d g = Eigen::Vector3d(0.3, 0.0, 2.0) + 1.5 * tag_corner_in_tag(i, 0.16);
    EXPECT_NEAR((*poly)[static_cast<std::size_t>(i)].x(), 400.0 * g.x() / g.z() + 319.5, 1e-9);
    EXPECT_NEAR((*poly)[static_cast<std::size_t>(i)].y(), 400.0 * g.y() / g.z() + 239.5, 1e-9);
  }
  // Behind the camera, beyond the range, or wholly beside the image: nothing to mask.
  auto moved = [&](const Eigen::Vector3d& d) {
    std::array<Eigen::Vector3d, 4> c = corners;
    for (auto& p : c) p += d;
    return c;
  };
  EXPECT_FALSE(map_tag_polygon_px(camera, Pose3::Identity(), moved({0, 0, -4.0}), 1.5, 0.0, 6.0));
  EXPECT_FALSE(map_tag_polygon_px(camera, Pose3::Identity(), moved({0, 0, 5.0}), 1.5, 0.0, 6.0));
  EXPECT_FALSE(map_tag_polygon_px(camera, Pose3::Identity(), moved({3.0, 0, 0}), 1.5, 0.0, 6.0));
  // Half out of the image: still masked.
  EXPECT_TRUE(map_tag_polygon_px(camera, Pose3::Identity(), moved({1.3, 0, 0}), 1.5, 0.0, 6.0));
}

}  // namespace
}  // namespace netpen::onboard
