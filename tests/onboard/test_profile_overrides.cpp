// onboard::replace_installation and replace_camera (the `--installation` and CameraInfo overrides of
// `netpen ros2-localize` and `netpen replay --bag`): the mounts follow the new file, against the poses
// written into it; what the profile needs and a contradicting mount are refused.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "netpen/io/yaml_node.hpp"
#include "netpen/onboard/profile.hpp"

namespace netpen::onboard {
namespace {

namespace fs = std::filesystem;

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("netpen_test_profile_" + name + ".yaml");
  std::ofstream(p) << text;
  return p;
}

TEST(ProfileOverrides, ReplaceInstallationRemountsCameraImuAndDepth) {
  OnboardProfile p = load_onboard_profile("tank");
  const vision::CameraIntrinsics k = p.cameras[0].intrinsics();
  // camera0 10 cm ahead, 2 cm right, the same optical axes; the IMU 3 cm below the origin, yawed 90 deg;
  // the depth port 20 cm behind.
  const fs::path f = write("inst", R"(frames:
  body: {}
  camera0: {parent: body, position_m: [0.10, 0.02, 0.0], rotation: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}
  imu: {parent: body, position_m: [0.0, 0.0, 0.03], rpy_deg: [0, 0, 90]}
  depth: {parent: body, position_m: [-0.2, 0.0, 0.0]}
  dvl: {parent: body, position_m: [0.0, 0.0, 0.0]}
)");
  replace_installation(p, f);
  EXPECT_EQ(p.installation_path, f);
  EXPECT_TRUE(p.cameras[0].X_GC().translation().isApprox(Eigen::Vector3d(0.10, 0.02, 0.0)));
  Eigen::Matrix3d R_BC;
  R_BC << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  EXPECT_TRUE(p.cameras[0].X_GC().linear().isApprox(R_BC));
  EXPECT_EQ(p.cameras[0].intrinsics().fx, k.fx);  // the calibration itself is kept
  EXPECT_TRUE(p.ekf.imu.X_BI.translation().isApprox(Eigen::Vector3d(0, 0, 0.03)));
  // Yaw 90 deg: the IMU's x is the body's y.
  EXPECT_TRUE((p.ekf.imu.X_BI.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(p.ekf.depth.p_BP_m.isApprox(Eigen::Vector3d(-0.2, 0, 0)));
  EXPECT_TRUE(p.ekf.rig_pose.X_BG.isApprox(Pose3::Identity()));

  const fs::path no_imu = write("noimu", R"(frames:
  body: {}
  camera0: {parent: body, position_m: [0.05, 0.0, 0.0]}
  depth: {parent: body, position_m: [0.0, 0.0, 0.0]}
  dvl: {parent: body, position_m: [0.0, 0.0, 0.0]}
)");
  OnboardProfile q = load_onboard_profile("tank");
  const Pose3 before = q.cameras[0].X_GC();
  EXPECT_THROW(replace_installation(q, no_imu), io::ConfigError);
  EXPECT_TRUE(q.cameras[0].X_GC().isApprox(before)) << "a refused file leaves the profile as it was";
  fs::remove(f);
  fs::remove(no_imu);
}

TEST(ProfileOverrides, ReplaceCameraKeepsTheInstallationsMount) {
  OnboardProfile p = load_onboard_profile("tank");
  const Pose3 X_BC = p.cameras[0].X_GC();
  vision::CameraIntrinsics k = p.cameras[0].intrinsics();
  k.fx += 7.0;
  replace_camera(p, vision::CameraModel(k));  // an unmounted calibration (a CameraInfo's)
  EXPECT_EQ(p.cameras[0].intrinsics().fx, k.fx);
  EXPECT_TRUE(p.cameras[0].X_GC().isApprox(X_BC));
  // A calibration that states another mount contradicts the installation.
  Pose3 X_other = X_BC;
  X_other.translation().x() += 0.01;
  EXPECT_THROW(replace_camera(p, vision::CameraModel(k, X_other)), std::invalid_argument);
  EXPECT_THROW(replace_camera(p, vision::CameraModel(k), 1), std::out_of_range);
}

}  // namespace
}  // namespace netpen::onboard
