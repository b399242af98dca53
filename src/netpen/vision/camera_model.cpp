#include "netpen/vision/camera_model.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>

#include "netpen/io/yaml_node.hpp"

namespace netpen::vision {

namespace {

constexpr double kMinDepthM = 1e-9;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A pinhole with a 174 deg field of view: far beyond any real lens, so no clamp is felt in practice.
constexpr double kRadiusCap = 20.0;

// OpenCV's iterative undistortion stops on either count; the default 5 iterations leave errors of a
// few hundredths of a pixel at the image corners, too much for sub-pixel corner work.
const cv::TermCriteria kUndistortCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);

// Radial magnification of OpenCV's rational radial-tangential model, tangential terms ignored.
double radial_plumb_bob(const std::vector<double>& d, double r) {
  const double r2 = r * r;
  const double k1 = d[0], k2 = d[1];
  const double k3 = d.size() > 4 ? d[4] : 0.0;
  const double k4 = d.size() > 5 ? d[5] : 0.0, k5 = d.size() > 6 ? d[6] : 0.0, k6 = d.size() > 7 ? d[7] : 0.0;
  const double num = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double den = 1.0 + r2 * (k4 + r2 * (k5 + r2 * k6));
  return den > 1e-12 ? r * num / den : kNaN;
}

// Distorted radius of the equidistant model as a function of the undistorted angle theta.
double theta_d_equidistant(const std::vector<double>& d, double theta) {
  const double t2 = theta * theta;
  return theta * (1.0 + t2 * (d[0] + t2 * (d[1] + t2 * (d[2] + t2 * d[3]))));
}

// Largest normalised radius over which the radial map stays strictly increasing (a bijection).
double compute_max_radius(const CameraIntrinsics& in) {
  switch (in.model) {
    case DistortionModel::kNone:
      return kRadiusCap;
    case DistortionModel::kPlumbBob: {
      const double step = 1e-3;
      double prev = 0.0;
      for (double r = step; r <= kRadiusCap; r += step) {
        const double rd = radial_plumb_bob(in.distortion, r);
        if (!std::isfinite(rd) || rd <= prev) return r - step;
        prev = rd;
      }
      return kRadiusCap;
    }
    case DistortionModel::kEquidistant: {
      const double theta_cap = std::atan(kRadiusCap);
      const double step = 1e-4;
      double prev = 0.0;
      for (double t = step; t <= theta_cap; t += step) {
        const double td = theta_d_equidistant(in.distortion, t);
        if (!std::isfinite(td) || td <= prev) return std::tan(t - step);
        prev = td;
      }
      return kRadiusCap;
    }
  }
  return 0.0;
}

std::vector<cv::Point2d> to_cv(const std::vector<Eigen::Vector2d>& v) {
  std::vector<cv::Point2d> out;
  out.reserve(v.size());
  for (const auto& p : v) out.emplace_back(p.x(), p.y());
  return out;
}

}  // namespace

const char* to_string(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return "none";
    case DistortionModel::kPlumbBob:
      return "plumb_bob";
    case DistortionModel::kEquidistant:
      return "equidistant";
  }
  return "?";
}

void validate_intrinsics(const CameraIntrinsics& in) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("camera intrinsics: " + what); };
  if (in.width_px < kMinImageSidePx || in.height_px < kMinImageSidePx) {
    bad("image size must be at least " + std::to_string(kMinImageSidePx) + "x" + std::to_string(kMinImageSidePx) +
        " px, got " + std::to_string(in.width_px) + "x" + std::to_string(in.height_px));
  }
  for (double v : {in.fx, in.fy, in.cx, in.cy}) {
    if (!std::isfinite(v)) bad("fx, fy, cx, cy must be finite");
  }
  if (!(in.fx > 0.0) || !(in.fy > 0.0)) bad("fx and fy must be positive");
  for (double v : in.distortion) {
    if (!std::isfinite(v)) bad("distortion coefficients must be finite");
  }
  const std::size_t n = in.distortion.size();
  switch (in.model) {
    case DistortionModel::kNone:
      if (n != 0) bad("model 'none' takes no distortion coefficients");
      break;
    case DistortionModel::kPlumbBob:
      if (n != 4 && n != 5 && n != 8) bad("plumb_bob takes 4, 5 or 8 coefficients, got " + std::to_string(n));
      break;
    case DistortionModel::kEquidistant:
      if (n != 4) bad("equidistant takes 4 coefficients, got " + std::to_string(n));
      break;
  }
}

CameraModel::CameraModel(CameraIntrinsics intrinsics, const Pose3& X_GC)
    : intrinsics_(std::move(intrinsics)), X_GC_(X_GC) {
  validate_intrinsics(intrinsics_);
  if (!X_GC_.matrix().allFinite()) throw std::invalid_argument("camera: X_GC (the camera's pose in the rig) must be finite");
  // With every coefficient zero the lens is a pinhole; skipping OpenCV then is exact and cheaper.
  bool all_zero = true;
  for (double v : intrinsics_.distortion) all_zero = all_zero && v == 0.0;
  if (all_zero && intrinsics_.model == DistortionModel::kPlumbBob) {
    intrinsics_.model = DistortionModel::kNone;
    intrinsics_.distortion.clear();
  }
  max_radius_ = compute_max_radius(intrinsics_);
}

cv::Matx33d CameraModel::K() const {
  const auto& in = intrinsics_;
  return {in.fx, 0.0, in.cx, 0.0, in.fy, in.cy, 0.0, 0.0, 1.0};
}

cv::Mat CameraModel::dist_coeffs() const {
  if (intrinsics_.distortion.empty()) return cv::Mat();
  return cv::Mat(intrinsics_.distortion, true).reshape(1, 1);
}

bool CameraModel::in_image(const Eigen::Vector2d& px, double margin_px) const {
  // Pixel centres run from 0 to size-1; the image area extends half a pixel beyond them.
  return px.x() >= -0.5 + margin_px && px.y() >= -0.5 + margin_px &&
         px.x() <= intrinsics_.width_px - 0.5 - margin_px && px.y() <= intrinsics_.height_px - 0.5 - margin_px;
}

bool CameraModel::project(const Eigen::Vector3d& p_C, Eigen::Vector2d* px) const {
  std::vector<Eigen::Vector2d> out;
  std::vector<bool> valid;
  project(std::vector<Eigen::Vector3d>{p_C}, &out, &valid);
  if (!valid[0]) return false;
  *px = out[0];
  return true;
}

std::size_t CameraModel::project(const std::vector<Eigen::Vector3d>& p_C, std::vector<Eigen::Vector2d>* px,
                                 std::vector<bool>* valid) const {
  const std::size_t n = p_C.size();
  px->assign(n, Eigen::Vector2d(kNaN, kNaN));
  if (valid) valid->assign(n, false);
  std::vector<cv::Point3d> obj;
  std::vector<std::size_t> index;
  obj.reserve(n);
  index.reserve(n);
  const double r2_max = max_radius_ * max_radius_;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = p_C[i];
    if (!p.allFinite() || p.z() <= kMinDepthM) continue;
    const double x = p.x() / p.z(), y = p.y() / p.z();
    if (x * x + y * y > r2_max) continue;
    obj.emplace_back(x, y, 1.0);
    index.push_back(i);
  }
  if (obj.empty()) return 0;
  std::vector<cv::Point2d> img;
  if (intrinsics_.model == DistortionModel::kNone) {
    img.reserve(obj.size());
    for (const auto& o : obj) img.emplace_back(intrinsics_.fx * o.x + intrinsics_.cx, intrinsics_.fy * o.y + intrinsics_.cy);
  } else {
    const cv::Vec3d zero(0.0, 0.0, 0.0);
    if (intrinsics_.model == DistortionModel::kPlumbBob) {
      cv::projectPoints(obj, zero, zero, K(), dist_coeffs(), img);
    } else {
      cv::fisheye::projectPoints(obj, img, zero, zero, K(), dist_coeffs());
    }
  }
  for (std::size_t k = 0; k < index.size(); ++k) {
    (*px)[index[k]] = Eigen::Vector2d(img[k].x, img[k].y);
    if (valid) (*valid)[index[k]] = true;
  }
  return index.size();
}

std::vector<Eigen::Vector2d> CameraModel::undistort_px(const std::vector<Eigen::Vector2d>& px) const {
  if (intrinsics_.model == DistortionModel::kNone || px.empty()) return px;
  const std::vector<cv::Point2d> src = to_cv(px);
  std::vector<cv::Point2d> dst;
  const cv::Matx33d k = K();
  if (intrinsics_.model == DistortionModel::kPlumbBob) {
    cv::undistortPoints(src, dst, k, dist_coeffs(), cv::noArray(), k, kUndistortCriteria);
  } else {
    cv::fisheye::undistortPoints(src, dst, k, dist_coeffs(), cv::noArray(), k, kUndistortCriteria);
  }
  std::vector<Eigen::Vector2d> out;
  out.reserve(dst.size());
  for (const auto& p : dst) out.emplace_back(p.x, p.y);
  return out;
}

Eigen::Vector2d CameraModel::undistort_px(const Eigen::Vector2d& px) const {
  return undistort_px(std::vector<Eigen::Vector2d>{px})[0];
}

Eigen::Vector2d CameraModel::distort_px(const Eigen::Vector2d& ideal_px) const {
  const auto& in = intrinsics_;
  const Eigen::Vector3d p((ideal_px.x() - in.cx) / in.fx, (ideal_px.y() - in.cy) / in.fy, 1.0);
  Eigen::Vector2d out(kNaN, kNaN);
  project(p, &out);
  return out;
}

Eigen::Vector3d CameraModel::ray_C(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d u = undistort_px(px);
  const auto& in = intrinsics_;
  return Eigen::Vector3d((u.x() - in.cx) / in.fx, (u.y() - in.cy) / in.fy, 1.0).normalized();
}

void CameraModel::check_image_size(int width_px, int height_px) const {
  if (width_px != intrinsics_.width_px || height_px != intrinsics_.height_px) {
    throw std::invalid_argument("image is " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                                " but the camera calibration is for " + std::to_string(intrinsics_.width_px) + "x" +
                                std::to_string(intrinsics_.height_px));
  }
}

// ---- calibration files -------------------------------------------------------------------------

namespace {

// A 4x4 row-major rigid transform given as four rows of four numbers.
Pose3 parse_rigid_4x4(const io::YamlNode& parent, const std::string& key) {
  const io::YamlNode n = parent.at(key);
  if (!n.is_sequence() || n.size() != 4) n.fail("expected a 4x4 matrix (four rows of four numbers)");
  Eigen::Matrix4d M;
  for (std::size_t r = 0; r < 4; ++r) {
    const auto row = n[r].as_doubles(4);
    for (std::size_t c = 0; c < 4; ++c) M(static_cast<int>(r), static_cast<int>(c)) = row[c];
  }
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) n.fail("last row must be [0, 0, 0, 1]");
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  // Calibration tools print about 8 digits, so orthonormality holds only to that precision; project the
  // matrix onto SO(3) after checking it is close.
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-5 || R.determinant() < 0.0) {
    n.fail("the upper-left 3x3 block is not a rotation");
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return make_pose(Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose()), Eigen::Vector3d(M.topRightCorner<3, 1>()));
}

// ROS's {rows, cols, data} matrix block.
std::vector<double> parse_ros_matrix(const io::YamlNode& parent, const std::string& key, int rows, int cols,
                                     bool any_cols = false) {
  const io::YamlNode n = parent.at(key);
  const int r = n.get_int("rows", io::Range::closed(1, 100));
  const int c = n.get_int("cols", io::Range::closed(0, 100));
  if (r != rows || (!any_cols && c != cols)) {
    n.fail("expected a " + std::to_string(rows) + "x" + (any_cols ? std::string("N") : std::to_string(cols)) +
           " matrix, found " + std::to_string(r) + "x" + std::to_string(c));
  }
  const auto data = n.get_doubles("data", static_cast<std::size_t>(r * c));
  n.expect_done();
  return data;
}

CameraModel make_camera(const io::YamlNode& node, CameraIntrinsics in, const Pose3& T) {
  try {
    return CameraModel(std::move(in), T);
  } catch (const std::invalid_argument& e) {
    node.fail(e.what());
  }
}

CameraModel parse_ros(const io::YamlNode& node) {
  CameraIntrinsics in;
  in.width_px = node.get_int("image_width", io::Range::closed(kMinImageSidePx, 100000));
  in.height_px = node.get_int("image_height", io::Range::closed(kMinImageSidePx, 100000));
  node.get_string("camera_name", "");
  const auto K = parse_ros_matrix(node, "camera_matrix", 3, 3);
  if (K[1] != 0.0 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    node.fail("camera_matrix", "must be [fx 0 cx; 0 fy cy; 0 0 1] (netpen does not model skew)");
  }
  in.fx = K[0];
  in.cx = K[2];
  in.fy = K[4];
  in.cy = K[5];
  const std::string model =
      node.get_enum("distortion_model", {"plumb_bob", "rational_polynomial", "equidistant", "none"});
  in.distortion = parse_ros_matrix(node, "distortion_coefficients", 1, 0, true);
  if (model == "none") {
    in.model = DistortionModel::kNone;
  } else if (model == "equidistant") {
    in.model = DistortionModel::kEquidistant;
  } else {
    in.model = DistortionModel::kPlumbBob;
    if (model == "rational_polynomial" && in.distortion.size() != 8) {
      node.fail("distortion_coefficients", "rational_polynomial takes 8 coefficients");
    }
  }
  // Monocular: the rectification is the identity and P repeats K; they are read so that the file is
  // fully validated, and otherwise unused.
  if (node.has("rectification_matrix")) parse_ros_matrix(node, "rectification_matrix", 3, 3);
  if (node.has("projection_matrix")) parse_ros_matrix(node, "projection_matrix", 3, 4);
  Pose3 T = Pose3::Identity();
  if (node.has("netpen_T_rig_camera")) T = parse_rigid_4x4(node, "netpen_T_rig_camera");
  node.expect_done();
  return make_camera(node, std::move(in), T);
}

CameraModel parse_kalibr_entry(const io::YamlNode& node) {
  node.get_enum("camera_model", {"pinhole"});
  CameraIntrinsics in;
  const auto k = node.get_doubles("intrinsics", 4);
  in.fx = k[0];
  in.fy = k[1];
  in.cx = k[2];
  in.cy = k[3];
  const auto res = node.get_doubles("resolution", 2, io::Range::closed(kMinImageSidePx, 100000));
  in.width_px = static_cast<int>(res[0]);
  in.height_px = static_cast<int>(res[1]);
  if (res[0] != in.width_px || res[1] != in.height_px) node.fail("resolution", "must be whole pixels");
  // TagSLAM's cameras.yaml (a Kalibr camchain with extra keys) also writes "plumb_bob" and a fifth
  // radtan coefficient k3 (OpenCV order k1 k2 p1 p2 k3).
  const std::string model = node.get_enum("distortion_model", {"radtan", "plumb_bob", "equidistant", "none"});
  in.model = model == "radtan" || model == "plumb_bob" ? DistortionModel::kPlumbBob
             : model == "equidistant"                  ? DistortionModel::kEquidistant
                                                       : DistortionModel::kNone;
  in.distortion = node.has("distortion_coeffs") ? node.get_doubles("distortion_coeffs") : std::vector<double>{};
  if (in.model == DistortionModel::kEquidistant && in.distortion.size() != 4) {
    node.fail("distortion_coeffs", "Kalibr equidistant takes 4 coefficients");
  }
  if (in.model == DistortionModel::kPlumbBob && in.distortion.size() != 4 && in.distortion.size() != 5) {
    node.fail("distortion_coeffs", model + " takes 4 coefficients (k1 k2 p1 p2), or 5 with k3 (TagSLAM)");
  }
  Pose3 T = Pose3::Identity();
  if (node.has("T_cam_imu")) T = parse_rigid_4x4(node, "T_cam_imu").inverse();
  if (node.has("netpen_T_rig_camera")) T = parse_rigid_4x4(node, "netpen_T_rig_camera");
  if (node.has("T_cn_cnm1")) parse_rigid_4x4(node, "T_cn_cnm1");
  node.get_string("rostopic", "");
  // TagSLAM's keys (tagslam/project.hpp reads them): the detections topic, the rig body, and the
  // per-frame "wiggle" noise of the extrinsics (netpen holds extrinsics constant over time).
  node.get_string("tagtopic", "");
  node.get_string("rig_body", "");
  node.get_double("wiggle_rotation", 0.0, io::Range::non_negative());
  node.get_double("wiggle_translation", 0.0, io::Range::non_negative());
  node.get_double("timeshift_cam_imu", 0.0, io::Range::any());
  if (node.has("cam_overlaps")) {
    const io::YamlNode o = node.at("cam_overlaps");
    for (std::size_t i = 0; i < o.size(); ++i) o[i].as_int(io::Range::non_negative());
  }
  node.expect_done();
  return make_camera(node, std::move(in), T);
}

}  // namespace

CameraModel parse_camera(const io::YamlNode& node, const std::string& kalibr_camera) {
  if (!node.is_map()) node.fail("expected a ROS camera_info or Kalibr camchain map");
  if (node.has("camera_matrix") || node.has("image_width")) return parse_ros(node);
  const auto keys = node.keys();
  bool kalibr = !keys.empty();
  for (const auto& k : keys) kalibr = kalibr && k.rfind("cam", 0) == 0 && node.raw()[k].IsMap();
  if (!kalibr) {
    node.fail("not a camera calibration: expected ROS camera_info keys (image_width, camera_matrix, ...) or Kalibr "
              "camchain entries (cam0, cam1, ...)");
  }
  if (!node.has(kalibr_camera)) node.fail("Kalibr camchain has no entry '" + kalibr_camera + "'");
  std::optional<CameraModel> chosen;
  for (const auto& k : keys) {
    CameraModel cam = parse_kalibr_entry(node.at(k));
    if (k == kalibr_camera) chosen.emplace(std::move(cam));
  }
  node.expect_done();
  return *chosen;
}

CameraModel load_camera_file(const std::filesystem::path& path, const std::string& kalibr_camera) {
  return parse_camera(io::YamlNode::load_file(path), kalibr_camera);
}

std::optional<CameraModel> mount_on_body(const CameraModel& camera, const Pose3& X_BC) {
  const Pose3& stated = camera.X_GC();
  const bool states_a_mount = !(stated.matrix() == Pose3::Identity().matrix());
  if (states_a_mount && !((stated.matrix() - X_BC.matrix()).cwiseAbs().maxCoeff() <= 1e-9)) return std::nullopt;
  return CameraModel(camera.intrinsics(), X_BC);
}

}  // namespace netpen::vision
