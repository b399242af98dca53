// CameraModel against hand-written lens formulas (independent of OpenCV) and round-trip invariants;
// calibration loaders against the files in config/cameras and deliberately broken variants.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "netpen/io/yaml_node.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::vision {
namespace {

const std::filesystem::path kCameras = std::filesystem::path(NETPEN_CONFIG_DIR) / "cameras";

CameraIntrinsics plumb_bob_intrinsics() {
  CameraIntrinsics in;
  in.width_px = 640;
  in.height_px = 480;
  in.fx = 400.0;
  in.fy = 410.0;
  in.cx = 322.0;
  in.cy = 236.0;
  in.model = DistortionModel::kPlumbBob;
  in.distortion = {-0.12, 0.03, 0.001, -0.0008, 0.002};
  return in;
}

CameraIntrinsics equidistant_intrinsics() {
  CameraIntrinsics in = plumb_bob_intrinsics();
  in.model = DistortionModel::kEquidistant;
  in.distortion = {-0.01, 0.02, -0.015, 0.004};
  return in;
}

// Brown-Conrady as written in OpenCV's documentation, evaluated by hand.
Eigen::Vector2d brown_conrady(const CameraIntrinsics& in, const Eigen::Vector3d& p) {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const auto& d = in.distortion;
  const double radial = 1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  const double xd = x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
  return {in.fx * xd + in.cx, in.fy * yd + in.cy};
}

// Kannala-Brandt equidistant model by hand.
Eigen::Vector2d kannala_brandt(const CameraIntrinsics& in, const Eigen::Vector3d& p) {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r = std::hypot(x, y);
  const double t = std::atan(r);
  const auto& k = in.distortion;
  const double t2 = t * t;
  const double td = t * (1 + k[0] * t2 + k[1] * t2 * t2 + k[2] * t2 * t2 * t2 + k[3] * t2 * t2 * t2 * t2);
  const double s = r > 0 ? td / r : 1.0;
  return {in.fx * s * x + in.cx, in.fy * s * y + in.cy};
}

std::vector<Eigen::Vector3d> grid_points() {
  std::vector<Eigen::Vector3d> pts;
  for (double x = -0.8; x <= 0.8; x += 0.2) {
    for (double y = -0.6; y <= 0.6; y += 0.2) pts.emplace_back(x * 2.0, y * 2.0, 2.0);
  }
  return pts;
}

TEST(CameraModel, PlumbBobMatchesHandFormula) {
  const CameraModel cam(plumb_bob_intrinsics());
  for (const auto& p : grid_points()) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.project(p, &px));
    EXPECT_LT((px - brown_conrady(cam.intrinsics(), p)).norm(), 1e-9);
  }
}

TEST(CameraModel, EquidistantMatchesHandFormula) {
  const CameraModel cam(equidistant_intrinsics());
  for (const auto& p : grid_points()) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.project(p, &px));
    EXPECT_LT((px - kannala_brandt(cam.intrinsics(), p)).norm(), 1e-9);
  }
}

TEST(CameraModel, PinholeIsKTimesNormalised) {
  CameraIntrinsics in = plumb_bob_intrinsics();
  in.model = DistortionModel::kNone;
  in.distortion.clear();
  const CameraModel cam(in);
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.project({0.3, -0.2, 1.5}, &px));
  EXPECT_NEAR(px.x(), 400.0 * 0.2 + 322.0, 1e-12);
  EXPECT_NEAR(px.y(), 410.0 * (-0.2 / 1.5) + 236.0, 1e-12);
  EXPECT_LT((cam.undistort_px(px) - px).norm(), 1e-12);
}

TEST(CameraModel, UndistortInvertsDistortAndRaysPointBack) {
  for (const auto& in : {plumb_bob_intrinsics(), equidistant_intrinsics()}) {
    const CameraModel cam(in);
    for (const auto& p : grid_points()) {
      Eigen::Vector2d px;
      ASSERT_TRUE(cam.project(p, &px));
      // The ideal pixel is K times the normalised point, which is known exactly.
      const Eigen::Vector2d ideal(in.fx * p.x() / p.z() + in.cx, in.fy * p.y() / p.z() + in.cy);
      EXPECT_LT((cam.undistort_px(px) - ideal).norm(), 1e-6) << to_string(in.model);
      EXPECT_LT((cam.distort_px(ideal) - px).norm(), 1e-9);
      EXPECT_GT(cam.ray_C(px).dot(p.normalized()), 1.0 - 1e-12);
      EXPECT_NEAR(cam.ray_C(px).norm(), 1.0, 1e-12);
    }
  }
}

TEST(CameraModel, BatchProjectionAgreesWithSingle) {
  const CameraModel cam(plumb_bob_intrinsics());
  std::vector<Eigen::Vector3d> pts = grid_points();
  pts.emplace_back(0.0, 0.0, -1.0);  // behind
  std::vector<Eigen::Vector2d> px;
  std::vector<bool> valid;
  EXPECT_EQ(cam.project(pts, &px, &valid), pts.size() - 1);
  ASSERT_EQ(px.size(), pts.size());
  EXPECT_FALSE(valid.back());
  EXPECT_TRUE(std::isnan(px.back().x()));
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    Eigen::Vector2d one;
    ASSERT_TRUE(cam.project(pts[i], &one));
    EXPECT_TRUE(valid[i]);
    EXPECT_LT((one - px[i]).norm(), 1e-12);
  }
}

TEST(CameraModel, RefusesPointsBehindNonFiniteAndBeyondValidRadius) {
  CameraIntrinsics in = plumb_bob_intrinsics();
  in.distortion = {-0.5, 0.0, 0.0, 0.0, 0.0};  // r_d = r - 0.5 r^3 peaks at r = sqrt(2/3)
  const CameraModel cam(in);
  EXPECT_NEAR(cam.max_normalized_radius(), std::sqrt(2.0 / 3.0), 2e-3);
  Eigen::Vector2d px(7, 7);
  EXPECT_FALSE(cam.project({0.0, 0.0, -1.0}, &px));
  EXPECT_FALSE(cam.project({0.0, 0.0, 0.0}, &px));
  EXPECT_FALSE(cam.project({std::nan(""), 0.0, 1.0}, &px));
  EXPECT_FALSE(cam.project({1.0, 0.0, 1.0}, &px));  // r = 1 would fold back into the image
  EXPECT_EQ(px, Eigen::Vector2d(7, 7));
  EXPECT_TRUE(cam.project({0.7, 0.0, 1.0}, &px));
}

TEST(CameraModel, RejectsBadIntrinsics) {
  CameraIntrinsics in = plumb_bob_intrinsics();
  in.fx = std::nan("");
  EXPECT_THROW(CameraModel{in}, std::invalid_argument);
  in = plumb_bob_intrinsics();
  in.distortion = {0.1, 0.2, 0.3};
  EXPECT_THROW(CameraModel{in}, std::invalid_argument);
  in = equidistant_intrinsics();
  in.distortion.push_back(0.0);
  EXPECT_THROW(CameraModel{in}, std::invalid_argument);
  in.width_px = 0;
  EXPECT_THROW(CameraModel{in}, std::invalid_argument);
}

TEST(CameraModel, ImageSizeCheckNamesBothSizes) {
  const CameraModel cam(plumb_bob_intrinsics());
  EXPECT_NO_THROW(cam.check_image_size(640, 480));
  try {
    cam.check_image_size(800, 600);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("800x600"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("640x480"), std::string::npos);
  }
}

// The installation's camera mount replaces the file's; a file that repeats it may differ only by
// rounding, and a contradicting one is refused.
TEST(CameraModel, MountOnBodyTakesTheInstallationsPoseAndRefusesAContradiction) {
  const Pose3 X_BC = make_pose(rotation_from_rpy(0.1, -0.2, 1.5), Eigen::Vector3d(0.2, -0.05, 0.1));
  const CameraModel unmounted(plumb_bob_intrinsics());
  const auto a = mount_on_body(unmounted, X_BC);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->X_GC().matrix(), X_BC.matrix());
  EXPECT_EQ(a->intrinsics().fx, unmounted.intrinsics().fx);
  EXPECT_EQ(a->intrinsics().distortion, unmounted.intrinsics().distortion);

  Pose3 rounded = X_BC;
  rounded.translation().x() += 5e-10;
  EXPECT_TRUE(mount_on_body(CameraModel(plumb_bob_intrinsics(), rounded), X_BC).has_value());
  Pose3 moved = X_BC;
  moved.translation().x() += 1e-3;  // a millimetre off
  EXPECT_FALSE(mount_on_body(CameraModel(plumb_bob_intrinsics(), moved), X_BC).has_value());
  const Pose3 turned = X_BC * make_pose(rotation_from_rpy(0.0, 0.0, 1e-6), Eigen::Vector3d::Zero());
  EXPECT_FALSE(mount_on_body(CameraModel(plumb_bob_intrinsics(), turned), X_BC).has_value());
}

TEST(CameraFiles, SimCameraIsForwardLookingWithEightyDegreeFov) {
  const CameraModel cam = load_camera_file(kCameras / "sim-640x480.yaml");
  EXPECT_EQ(cam.width_px(), 640);
  EXPECT_EQ(cam.height_px(), 480);
  EXPECT_EQ(cam.intrinsics().model, DistortionModel::kPlumbBob);
  const double hfov_deg = 2.0 * std::atan(320.0 / cam.intrinsics().fx) * 180.0 / M_PI;
  EXPECT_NEAR(hfov_deg, 80.0, 1.0);
  const Eigen::Matrix3d R = cam.X_GC().linear();
  EXPECT_LT((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 1e-12);  // optical axis = body x
  EXPECT_LT((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12);  // image right = body y
  EXPECT_LT((R * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);  // image down = body z
  EXPECT_GT(cam.X_GC().translation().x(), 0.0);
  // The radial map is monotonic well beyond the image corners.
  EXPECT_GT(cam.max_normalized_radius(), 1.2 * std::hypot(320.0, 240.0) / cam.intrinsics().fx);
}

TEST(CameraFiles, RosExampleLoads) {
  const CameraModel cam = load_camera_file(kCameras / "example-ros-camera_info.yaml");
  EXPECT_EQ(cam.width_px(), 1280);
  EXPECT_DOUBLE_EQ(cam.intrinsics().fx, 912.4);
  EXPECT_DOUBLE_EQ(cam.intrinsics().cy, 358.9);
  ASSERT_EQ(cam.intrinsics().distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(cam.intrinsics().distortion[4], 0.0934);
  EXPECT_TRUE(cam.X_GC().isApprox(Pose3::Identity()));
}

TEST(CameraFiles, KalibrExampleLoadsBothCamerasAndInvertsTCamImu) {
  const CameraModel cam0 = load_camera_file(kCameras / "example-kalibr-camchain.yaml");
  EXPECT_EQ(cam0.intrinsics().model, DistortionModel::kEquidistant);
  EXPECT_EQ(cam0.width_px(), 752);
  EXPECT_DOUBLE_EQ(cam0.intrinsics().fy, 460.3);
  // X_CI maps IMU x to camera y; so the camera's y axis is the rig's x axis.
  const Pose3 T = cam0.X_GC();
  EXPECT_LT((T.linear() * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  // Camera origin in the rig: -R^T t of X_CI.
  EXPECT_LT((T.translation() - Eigen::Vector3d(0.06, -0.02, -0.01)).norm(), 1e-12);
  const CameraModel cam1 = load_camera_file(kCameras / "example-kalibr-camchain.yaml", "cam1");
  EXPECT_EQ(cam1.intrinsics().model, DistortionModel::kPlumbBob);
  EXPECT_THROW(load_camera_file(kCameras / "example-kalibr-camchain.yaml", "cam7"), io::ConfigError);
}

class BrokenFile : public ::testing::Test {
 protected:
  std::filesystem::path write(const std::string& text) {
    path_ = std::filesystem::temp_directory_path() /
            ("netpen_cam_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml");
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string error_of(const std::string& text) {
    try {
      load_camera_file(write(text));
    } catch (const io::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path path_;
};

const char* kRosGood =
    "image_width: 640\n"
    "image_height: 480\n"
    "camera_matrix: {rows: 3, cols: 3, data: [400, 0, 320, 0, 400, 240, 0, 0, 1]}\n"
    "distortion_model: plumb_bob\n"
    "distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}\n";

TEST_F(BrokenFile, MinimalRosFileLoads) { EXPECT_EQ(error_of(kRosGood), ""); }

// Red-team finding (issue 19): `image_height: 4` passed the loader (1 to 100000) and `netpen run`
// then segfaulted in libapriltag. The minimum is one the whole pipeline supports.
TEST_F(BrokenFile, ImageTooSmallForThePipelineIsRejected) {
  std::string text = kRosGood;
  text.replace(text.find("image_height: 480"), 17, "image_height: 4");
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find(":2: image_height: must be in [32, 100000], found 4"), std::string::npos) << msg;
  CameraIntrinsics in;
  in.width_px = 640;
  in.height_px = kMinImageSidePx - 1;
  in.fx = in.fy = 400;
  in.cx = 320;
  in.cy = 15;
  EXPECT_THROW(validate_intrinsics(in), std::invalid_argument);
  in.height_px = kMinImageSidePx;
  EXPECT_NO_THROW(validate_intrinsics(in));
}

TEST_F(BrokenFile, UnknownKeyIsRejectedWithLine) {
  const std::string msg = error_of(std::string(kRosGood) + "focal_lenght: 3\n");
  EXPECT_NE(msg.find(":6: focal_lenght: unknown key"), std::string::npos) << msg;
}

TEST_F(BrokenFile, NanIsRejected) {
  std::string text = kRosGood;
  text.replace(text.find("400, 0, 320"), 3, ".nan");
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find("camera_matrix.data"), std::string::npos) << msg;
  EXPECT_NE(msg.find("finite"), std::string::npos) << msg;
}

TEST_F(BrokenFile, WrongCoefficientCountIsRejected) {
  std::string text = kRosGood;
  text.replace(text.find("cols: 5, data: [0, 0, 0, 0, 0]"), 30, "cols: 3, data: [0, 0, 0]");
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find("plumb_bob takes 4, 5 or 8"), std::string::npos) << msg;
}

TEST_F(BrokenFile, MissingKeyAndSkewAndNonRigidExtrinsicAreRejected) {
  EXPECT_NE(error_of("image_width: 640\ncamera_matrix: {rows: 3, cols: 3, data: [1,0,0,0,1,0,0,0,1]}\n")
                .find("image_height: missing required key"),
            std::string::npos);
  std::string skew = kRosGood;
  skew.replace(skew.find("400, 0, 320"), 11, "400, 2, 320");
  EXPECT_NE(error_of(skew).find("skew"), std::string::npos);
  const std::string scaled = std::string(kRosGood) +
                             "netpen_T_rig_camera: [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n";
  EXPECT_NE(error_of(scaled).find("not a rotation"), std::string::npos);
}

TEST_F(BrokenFile, UnrecognisedFormatSaysWhatWasExpected) {
  EXPECT_NE(error_of("foo: 1\n").find("not a camera calibration"), std::string::npos);
  EXPECT_NE(error_of("cam0: {camera_model: omni, intrinsics: [1, 1, 1, 1], resolution: [10, 10], "
                     "distortion_model: none}\n")
                .find("camera_model"),
            std::string::npos);
}

}  // namespace
}  // namespace netpen::vision
