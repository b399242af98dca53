#include "netpen/tagslam/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <Eigen/Geometry>

#include "netpen/core/frames.hpp"
#include "netpen/tagslam/output.hpp"

namespace netpen::tagslam {

namespace {

double angle_deg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle() * 180.0 / M_PI;
}

}  // namespace

std::filesystem::path case_bag(const std::filesystem::path& dir) {
  for (const char* n : {"tag_detections.bag", "tag_detections.bag.bz2"}) {
    if (std::filesystem::is_regular_file(dir / n)) return dir / n;
  }
  throw std::runtime_error(dir.string() + ": no tag_detections.bag or tag_detections.bag.bz2");
}

CaseComparison compare_case(const std::filesystem::path& dir, const mapping::MapBuilderParams& base) {
  CaseComparison c;
  c.name = dir.filename().string();
  const auto t0 = std::chrono::steady_clock::now();
  const Project pr = load_project(dir);
  c.run = run_project(pr, case_bag(dir), base);
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const RunResult& r = c.run;
  c.tags_mapped = static_cast<int>(r.map.tag_count());
  c.reprojection_rms_px = r.report.reprojection_rms_px;
  c.suspect_prior_tags = r.report.suspect_prior_tags;
  const auto ref = load_reference_tags(dir / "reference_tags.yaml");
  c.tags_reference = static_cast<int>(ref.size());
  double sp = 0, sa = 0;
  for (const auto& [id, rp] : ref) {
    const mapping::MapTag* t = r.map.find(id);
    if (!t) {
      c.tags_missing.push_back(id);
      continue;
    }
    const Pose3 X_ET = object_pose_ned_to_enu(t->X_WT);
    const double e = (X_ET.translation() - rp.X.translation()).norm();
    const double a = angle_deg(X_ET.linear(), rp.X.linear());
    sp += e * e;
    sa += a * a;
    c.position_max_m = std::max(c.position_max_m, e);
    ++c.tags_common;
  }
  if (c.tags_common) {
    c.position_rms_m = std::sqrt(sp / c.tags_common);
    c.angle_rms_deg = std::sqrt(sa / c.tags_common);
  }
  const auto cams = load_reference_cams(dir / "reference_cams.yaml");
  for (std::size_t k = 0; k < pr.cameras.size() && k < r.X_rig_cam.size(); ++k) {
    const auto it = cams.find(pr.cameras[k].name);
    if (it == cams.end()) continue;
    c.camera_position_max_m =
        std::max(c.camera_position_max_m, (r.X_rig_cam[k].translation() - it->second.X.translation()).norm());
    c.camera_angle_max_deg = std::max(c.camera_angle_max_deg, angle_deg(r.X_rig_cam[k].linear(), it->second.X.linear()));
    ++c.cameras_compared;
  }
  const auto rig = load_tum(dir / "reference_rig.tum");
  c.rig_poses_reference = static_cast<int>(rig.size());
  std::map<Time, Pose3> mine(r.X_E_rig.begin(), r.X_E_rig.end());
  double sr = 0;
  // TagSLAM's TUM stamps went through a double (~100 ns off the header stamps): the nearest
  // netpen stamp within 1 ms is the same frame.
  constexpr Time kStampTolerance = 1000000;
  for (const auto& [t, X] : rig) {
    auto it = mine.lower_bound(t - kStampTolerance);
    if (it == mine.end() || it->first > t + kStampTolerance) continue;
    const double e = (it->second.translation() - X.translation()).norm();
    sr += e * e;
    ++c.rig_poses_compared;
  }
  if (c.rig_poses_compared) c.rig_ate_m = std::sqrt(sr / c.rig_poses_compared);
  return c;
}

std::string format_comparison_table(const std::vector<CaseComparison>& rows) {
  std::string out =
      "| case | tags mapped / TagSLAM | position RMS (max) mm | angle RMS deg | camera extrinsics max diff mm / deg | "
      "rig ATE mm (poses) | reprojection RMS px | wall s |\n"
      "|---|---|---|---|---|---|---|---|\n";
  char b[512];
  for (const auto& c : rows) {
    std::string cam = "-";
    if (c.cameras_compared > 0) {
      char cb[96];
      std::snprintf(cb, sizeof cb, "%.2f / %.3f (%d)", 1e3 * c.camera_position_max_m, c.camera_angle_max_deg,
                    c.cameras_compared);
      cam = cb;
    }
    std::snprintf(b, sizeof b, "| %s | %d / %d | %.3f (%.3f) | %.3f | %s | %.2f (%d of %d) | %.3f | %.2f |\n",
                  c.name.c_str(), c.tags_common, c.tags_reference, 1e3 * c.position_rms_m, 1e3 * c.position_max_m,
                  c.angle_rms_deg, cam.c_str(), 1e3 * c.rig_ate_m, c.rig_poses_compared, c.rig_poses_reference,
                  c.reprojection_rms_px, c.wall_s);
    out += b;
  }
  return out;
}

}  // namespace netpen::tagslam
