#include "netpen/vision/tag_pose.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "netpen/core/angles.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/vision/internal/pose_refine.hpp"

namespace netpen::vision {

namespace {

constexpr double kRmsFloorPx = 1e-9;

Pose3 pose_from_rt(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) Re(r, c) = R(r, c);
  }
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return make_pose(Re, t);
}

double rms_px(const Pose3& X_CT, const TagObservation& obs, double size_m, const cv::Matx33d& K) {
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = X_CT * tag_corner_in_tag(i, size_m);
    if (p.z() <= 0.0) return std::numeric_limits<double>::infinity();
    const Eigen::Vector2d px(K(0, 0) * p.x() / p.z() + K(0, 2), K(1, 1) * p.y() / p.z() + K(1, 2));
    sum += (px - obs.corners_undistorted_px[i]).squaredNorm();
  }
  return std::sqrt(sum / 4.0);
}

// Both IPPE solutions, best first, NaN ones dropped (OpenCV 4.6's IPPE returns NaN for an exactly
// fronto-parallel square, where both solutions coincide, so nothing is lost).
std::vector<TagPoseSolution> solve_ippe(const std::vector<cv::Point3d>& object, const std::vector<cv::Point2d>& image,
                                        const TagObservation& obs, double size_m, const cv::Matx33d& K) {
  std::vector<cv::Mat> rvecs, tvecs;
  const int n = cv::solvePnPGeneric(object, image, K, cv::noArray(), rvecs, tvecs, false, cv::SOLVEPNP_IPPE_SQUARE);
  std::vector<TagPoseSolution> sols;
  for (std::size_t i = 0; i < std::min<std::size_t>(static_cast<std::size_t>(std::max(n, 0)), 2); ++i) {
    if (!cv::checkRange(rvecs[i]) || !cv::checkRange(tvecs[i])) continue;
    TagPoseSolution s;
    s.X_CT = pose_from_rt(rvecs[i], tvecs[i]);
    s.reprojection_rms_px = rms_px(s.X_CT, obs, size_m, K);
    if (std::isfinite(s.reprojection_rms_px)) sols.push_back(s);
  }
  if (sols.size() == 2 && sols[1].reprojection_rms_px < sols[0].reprojection_rms_px) std::swap(sols[0], sols[1]);
  return sols;
}

// Levenberg-Marquardt on one solution, to the least-squares reprojection optimum that IPPE's
// homography-based solution only approximates under noise (internal/pose_refine.hpp: the optimum
// of cv::solvePnPRefineLM, at a tenth of its cost). Kept only if it lowers the error.
void polish(const std::vector<cv::Point3d>& object, const std::vector<cv::Point2d>& image,
            const TagObservation& obs, double size_m, const cv::Matx33d& K, TagPoseSolution* best) {
  std::array<Eigen::Vector3d, 4> p_T;
  std::array<Eigen::Vector2d, 4> u_px;
  for (std::size_t i = 0; i < 4; ++i) {
    p_T[i] = Eigen::Vector3d(object[i].x, object[i].y, object[i].z);
    u_px[i] = Eigen::Vector2d(image[i].x, image[i].y);
  }
  TagPoseSolution s = *best;
  if (!internal::refine_pose_lm(p_T, u_px, internal::PinholeK{K(0, 0), K(1, 1), K(0, 2), K(1, 2)}, &s.X_CT)) return;
  s.reprojection_rms_px = rms_px(s.X_CT, obs, size_m, K);
  if (s.X_CT.matrix().allFinite() && s.reprojection_rms_px <= best->reprojection_rms_px) *best = s;
}

double rotation_distance(const Pose3& a, const Pose3& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// Polishes both solutions, so that the callers' chi-square gap between them compares two local
// optima instead of a polished best with IPPE's unpolished approximation of the other (whose
// excess error under noise inflated the gap). The other solution's polish is kept only while it
// stays in its own basin (closer to where it started than to the best one): sliding into the best
// one's basin would erase the ambiguity it stands for. Best first again afterwards.
void polish_all(const std::vector<cv::Point3d>& object, const std::vector<cv::Point2d>& image,
                const TagObservation& obs, double size_m, const cv::Matx33d& K, std::vector<TagPoseSolution>* sols) {
  if (sols->empty()) return;
  polish(object, image, obs, size_m, K, &(*sols)[0]);
  if (sols->size() < 2) return;
  TagPoseSolution other = (*sols)[1];
  polish(object, image, obs, size_m, K, &other);
  if (rotation_distance(other.X_CT, (*sols)[1].X_CT) < rotation_distance(other.X_CT, (*sols)[0].X_CT)) {
    (*sols)[1] = other;
  }
  if ((*sols)[1].reprojection_rms_px < (*sols)[0].reprojection_rms_px) std::swap((*sols)[0], (*sols)[1]);
}

double view_angle(const Pose3& X_CT) {
  const Eigen::Vector3d normal_C = X_CT.linear().col(2);
  const Eigen::Vector3d to_camera_C = -X_CT.translation();
  const double c = normal_C.dot(to_camera_C) / std::max(to_camera_C.norm(), 1e-12);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

}  // namespace

const char* to_string(TagPoseStatus s) {
  switch (s) {
    case TagPoseStatus::kAccepted:
      return "accepted";
    case TagPoseStatus::kInvalidInput:
      return "invalid_input";
    case TagPoseStatus::kSolverFailed:
      return "solver_failed";
    case TagPoseStatus::kBehindCamera:
      return "behind_camera";
    case TagPoseStatus::kTooSmall:
      return "too_small";
    case TagPoseStatus::kShallowView:
      return "shallow_view";
    case TagPoseStatus::kAmbiguous:
      return "ambiguous";
    case TagPoseStatus::kBadFit:
      return "bad_fit";
  }
  return "?";
}

void validate(const TagPoseParams& p) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("tag_pose: " + what); };
  if (!(p.max_view_angle_deg > 0.0 && p.max_view_angle_deg <= 90.0)) bad("max_view_angle_deg must be in (0, 90]");
  if (!(p.min_side_px >= 0.0) || !std::isfinite(p.min_side_px)) bad("min_side_px must be >= 0");
  if (!(p.max_ambiguity_ratio >= 0.0 && p.max_ambiguity_ratio <= 1.0)) bad("max_ambiguity_ratio must be in [0, 1]");
  if (!(p.max_flip_angle_deg >= 0.0 && p.max_flip_angle_deg <= 180.0)) bad("max_flip_angle_deg must be in [0, 180]");
  if (!(p.max_reprojection_rms_px > 0.0) || !std::isfinite(p.max_reprojection_rms_px)) {
    bad("max_reprojection_rms_px must be > 0");
  }
}

TagPoseParams parse_tag_pose_params(const io::YamlNode& node) {
  TagPoseParams p;
  p.max_view_angle_deg = node.get_double("max_view_angle_deg", p.max_view_angle_deg, {0.0, 90.0, true, false});
  p.min_side_px = node.get_double("min_side_px", p.min_side_px, io::Range::non_negative());
  p.max_ambiguity_ratio = node.get_double("max_ambiguity_ratio", p.max_ambiguity_ratio, io::Range::closed(0.0, 1.0));
  p.max_flip_angle_deg = node.get_double("max_flip_angle_deg", p.max_flip_angle_deg, io::Range::closed(0.0, 180.0));
  p.max_reprojection_rms_px = node.get_double("max_reprojection_rms_px", p.max_reprojection_rms_px, io::Range::positive());
  node.expect_done();
  return p;
}

TagPoseResult estimate_tag_pose(const TagObservation& obs, double size_m, const CameraModel& camera,
                                const TagPoseParams& params) {
  TagPoseResult res;
  res.id = obs.id;
  auto reject = [&res](TagPoseStatus s, std::string why) {
    res.accepted = false;
    res.status = s;
    res.reason = std::move(why);
    return res;
  };
  if (!std::isfinite(size_m) || size_m <= 0.0) return reject(TagPoseStatus::kInvalidInput, "tag size must be > 0");
  for (const auto& c : obs.corners_undistorted_px) {
    if (!c.allFinite()) return reject(TagPoseStatus::kInvalidInput, "non-finite corner");
  }
  res.min_side_px = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    res.min_side_px = std::min(res.min_side_px, (obs.corners_undistorted_px[(i + 1) % 4] - obs.corners_undistorted_px[i]).norm());
  }

  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d o = tag_corner_in_tag(i, size_m);
    object.emplace_back(o.x(), o.y(), o.z());
    image.emplace_back(obs.corners_undistorted_px[i].x(), obs.corners_undistorted_px[i].y());
  }
  const cv::Matx33d K = camera.K();
  std::vector<TagPoseSolution> sols;
  try {
    sols = solve_ippe(object, image, obs, size_m, K);
    // OpenCV 4.6's IPPE breaks down on exactly mirror-symmetric quads (a square tilted about one of
    // its own axes with the optical axis in its symmetry plane: errors of px to tens of px), and
    // returns one NaN solution for an exactly fronto-parallel one. Real corners are never exact,
    // simulated ones can be; a 1e-4 px jitter, far below any detection noise, moves the input off the
    // degenerate set, and the result is then judged on the original corners. A sound IPPE solution
    // explains the corners to about their noise, so the retry runs only when fewer than two solutions
    // came back or IPPE's best fit is off by more than kIppeBreakdownFraction of the tag's shortest
    // side (1 px on a 20 px tag). This is judged before the polish: from a broken-down start the
    // polish may still reach the true pose, but the second solution would then be no mirror of it.
    constexpr double kIppeBreakdownFraction = 0.05;
    constexpr double kJitterPx = 1e-4;  // 1e-6 left a 40 deg, 31 px view at 2.8 px (test)
    const double breakdown_px = std::max(1e-3, kIppeBreakdownFraction * res.min_side_px);
    const bool broke_down = sols.size() < 2 || sols[0].reprojection_rms_px > breakdown_px;
    polish_all(object, image, obs, size_m, K, &sols);
    if (broke_down) {
      std::vector<cv::Point2d> jittered = image;
      for (std::size_t i = 0; i < jittered.size(); ++i) {
        jittered[i] += cv::Point2d(i % 2 ? kJitterPx : -kJitterPx, i / 2 ? kJitterPx : -kJitterPx) * (1.0 + 0.37 * static_cast<double>(i));
      }
      auto retry = solve_ippe(object, jittered, obs, size_m, K);
      // A retry whose IPPE did not break down gives a sound pair (its fit is judged on the
      // original corners); it is taken unless the first attempt's polished best is clearly better.
      const bool retry_sound = retry.size() == 2 && retry[0].reprojection_rms_px <= breakdown_px;
      polish_all(object, image, obs, size_m, K, &retry);
      if (!retry.empty() &&
          (sols.empty() || retry.size() > sols.size() || retry[0].reprojection_rms_px < sols[0].reprojection_rms_px ||
           (retry_sound && retry[0].reprojection_rms_px <= sols[0].reprojection_rms_px + kJitterPx))) {
        sols = std::move(retry);
      }
    }
  } catch (const cv::Exception& e) {
    return reject(TagPoseStatus::kSolverFailed, std::string("OpenCV: ") + e.what());
  }
  if (sols.empty()) return reject(TagPoseStatus::kSolverFailed, "IPPE returned no finite pose");
  res.num_solutions = static_cast<int>(sols.size());
  for (std::size_t i = 0; i < sols.size(); ++i) res.solutions[i] = sols[i];
  const Pose3& best = res.solutions[0].X_CT;
  res.view_angle_rad = view_angle(best);
  res.distance_m = best.translation().norm();
  if (res.num_solutions == 2) {
    const double e0 = res.solutions[0].reprojection_rms_px + kRmsFloorPx;
    const double e1 = res.solutions[1].reprojection_rms_px + kRmsFloorPx;
    res.ambiguity_ratio = std::isfinite(e1) ? e0 / e1 : 0.0;
    const Eigen::Vector3d n0 = best.linear().col(2);
    const Eigen::Vector3d n1 = res.solutions[1].X_CT.linear().col(2);
    res.flip_angle_rad = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0));
  }

  if (best.translation().z() <= 0.0) return reject(TagPoseStatus::kBehindCamera, "tag behind the camera");
  if (res.solutions[0].reprojection_rms_px > params.max_reprojection_rms_px) {
    return reject(TagPoseStatus::kBadFit, "reprojection RMS " + fmt(res.solutions[0].reprojection_rms_px) + " px > " +
                                              fmt(params.max_reprojection_rms_px));
  }
  if (rad_to_deg(res.view_angle_rad) > params.max_view_angle_deg) {
    return reject(TagPoseStatus::kShallowView, "view angle " + fmt(rad_to_deg(res.view_angle_rad)) + " deg > " +
                                                   fmt(params.max_view_angle_deg));
  }
  if (res.min_side_px < params.min_side_px) {
    return reject(TagPoseStatus::kTooSmall, "shortest side " + fmt(res.min_side_px) + " px < " + fmt(params.min_side_px));
  }
  if (res.num_solutions == 2 && res.ambiguity_ratio > params.max_ambiguity_ratio &&
      rad_to_deg(res.flip_angle_rad) > params.max_flip_angle_deg) {
    return reject(TagPoseStatus::kAmbiguous, "ambiguity " + fmt(res.ambiguity_ratio) + " > " +
                                                 fmt(params.max_ambiguity_ratio) + " with the other pose " +
                                                 fmt(rad_to_deg(res.flip_angle_rad)) + " deg away");
  }
  res.accepted = true;
  res.status = TagPoseStatus::kAccepted;
  res.reason.clear();
  return res;
}

}  // namespace netpen::vision
