#pragma once
// A calibrated monocular camera: pinhole intrinsics, lens distortion and the extrinsic X_GC.
//
// Camera frame C is OpenCV's: x right, y down, z forward (out of the lens). Pixel (0, 0) is the
// centre of the top-left pixel, as in OpenCV and libapriltag.
// Distortion models, with OpenCV doing the numerics:
//   kNone        ideal pinhole;
//   kPlumbBob    OpenCV's radial-tangential model, coefficients k1 k2 p1 p2 [k3 [k4 k5 k6]]
//                (4, 5 or 8 values; ROS "plumb_bob"/"rational_polynomial", Kalibr "radtan");
//   kEquidistant OpenCV's fisheye (Kannala-Brandt) model, coefficients k1 k2 k3 k4
//                (ROS "equidistant", Kalibr "equidistant").
// "Ideal pixels" are the pixels an undistorted pinhole camera with the same K would see.
//
// A lens model is only a bijection inside the radius where its radial map is still increasing;
// beyond it points fold back into the image. project() refuses such points instead of returning a
// wrong pixel, so a renderer can trust every pixel it gets.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "netpen/core/pose.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::vision {

enum class DistortionModel { kNone, kPlumbBob, kEquidistant };

const char* to_string(DistortionModel model);

struct CameraIntrinsics {
  int width_px = 0;
  int height_px = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  DistortionModel model = DistortionModel::kNone;
  std::vector<double> distortion;  // see the model list above; empty for kNone
};

// The smallest image width and height netpen accepts for a camera: enough for the tag detector at
// its largest decimate (8: TagDetector::min_image_side_px() is 25) and for one tag to be seen.
inline constexpr int kMinImageSidePx = 32;

// Throws std::invalid_argument naming the first bad field (non-finite value, a size under
// kMinImageSidePx or a non-positive focal length, wrong coefficient count for the model).
void validate_intrinsics(const CameraIntrinsics& intrinsics);

class CameraModel {
 public:
  // Validates the intrinsics (throws std::invalid_argument) and precomputes the valid radius.
  explicit CameraModel(CameraIntrinsics intrinsics, const Pose3& X_GC = Pose3::Identity());

  // Projects a point in C to distorted pixels. False (px untouched) when the point is not in front of
  // the camera (z <= 1e-9 m), not finite, or beyond the lens model's valid radius. The pixel may lie
  // outside the image; use in_image() for that.
  bool project(const Eigen::Vector3d& p_C, Eigen::Vector2d* px) const;
  // Batch version: px gets one entry per point (NaN where invalid); returns how many are valid.
  // One OpenCV call for the whole batch.
  std::size_t project(const std::vector<Eigen::Vector3d>& p_C, std::vector<Eigen::Vector2d>* px,
                      std::vector<bool>* valid = nullptr) const;

  // Distorted pixel -> ideal pinhole pixel with the same K (iterative inverse, converged to ~1e-10 of a
  // normalised unit). The batch version does one OpenCV call.
  Eigen::Vector2d undistort_px(const Eigen::Vector2d& px) const;
  std::vector<Eigen::Vector2d> undistort_px(const std::vector<Eigen::Vector2d>& px) const;
  // Ideal pinhole pixel -> distorted pixel (the forward lens model). NaN outside the valid radius.
  Eigen::Vector2d distort_px(const Eigen::Vector2d& ideal_px) const;
  // Unit ray in C through a distorted pixel.
  Eigen::Vector3d ray_C(const Eigen::Vector2d& px) const;

  bool in_image(const Eigen::Vector2d& px, double margin_px = 0.0) const;

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const Pose3& X_GC() const { return X_GC_; }
  int width_px() const { return intrinsics_.width_px; }
  int height_px() const { return intrinsics_.height_px; }
  cv::Matx33d K() const;
  // 1xN CV_64F row of the coefficients (empty for kNone), as OpenCV's functions take them.
  cv::Mat dist_coeffs() const;
  // Largest normalised radius sqrt(x^2 + y^2) (x = X/Z, y = Y/Z) inside which the model is valid.
  double max_normalized_radius() const { return max_radius_; }

  // Throws std::invalid_argument with a user-facing message if an image is not this camera's size.
  void check_image_size(int width_px, int height_px) const;

 private:
  CameraIntrinsics intrinsics_;
  Pose3 X_GC_;
  double max_radius_ = 0.0;
};

// Loads a calibration file, detecting its format:
//  * ROS camera_info YAML (camera_calibration's output): image_width, image_height, camera_name,
//    camera_matrix, distortion_model (plumb_bob | rational_polynomial | equidistant | none),
//    distortion_coefficients, rectification_matrix, projection_matrix;
//  * Kalibr camchain YAML: cam0, cam1, ... each with camera_model (pinhole), intrinsics [fx fy cx cy],
//    distortion_model (radtan | equidistant | none), distortion_coeffs, resolution [w h], and
//    optionally T_cam_imu, T_cn_cnm1, cam_overlaps, rostopic, timeshift_cam_imu. `kalibr_camera` picks
//    the entry; every entry is validated.
// netpen extension (either format; in Kalibr inside the camera's map): netpen_T_rig_camera, a 4x4
// row-major rigid transform. Without it, a Kalibr T_cam_imu (X_CI) gives X_GC = X_CI^-1 (the rig
// is the IMU frame); otherwise X_GC is the identity.
// Strict: unknown keys, missing keys, NaN and bad sizes are io::ConfigError "file:line: key: message".
CameraModel load_camera_file(const std::filesystem::path& path, const std::string& kalibr_camera = "cam0");
// The same on an already loaded node (for a camera embedded in another config).
CameraModel parse_camera(const io::YamlNode& node, const std::string& kalibr_camera = "cam0");

// `camera` mounted at X_BC, the pose an installation file gives it (the rig is then the body). A
// camera file may repeat its mount (netpen_T_rig_camera, any X_GC but the identity) but not
// contradict it: when its X_GC differs from X_BC by more than 1e-9 in any matrix entry, returns
// std::nullopt and the caller reports the two files. The intrinsics are kept as they are.
std::optional<CameraModel> mount_on_body(const CameraModel& camera, const Pose3& X_BC);

}  // namespace netpen::vision
