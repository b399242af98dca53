#include "netpen/tagslam/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>

#include <Eigen/Geometry>

#include "netpen/core/frames.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/tagslam/output.hpp"

namespace netpen::tagslam {

namespace {

double angle_deg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle() * 180.0 / M_PI;
}

// Corner RMS (distorted px) of the detections at stamp t through rig pose X_E_rig, tag poses X_ET
// (E) and extrinsics X_rig_cam; NaN when none of the frame's tags has a pose there.
double frame_rms_px(const Project& pr, const std::vector<const DetectionFrame*>& frames, const Pose3& X_E_rig,
                    const std::function<const Pose3*(int)>& tag_pose, const std::vector<Pose3>& X_rig_cam) {
  double sq = 0;
  int n = 0;
  for (const DetectionFrame* f : frames) {
    const auto k = static_cast<std::size_t>(f->camera_index);
    if (k >= pr.cameras.size() || k >= X_rig_cam.size()) continue;
    const Pose3 X_CE = (X_E_rig * X_rig_cam[k]).inverse();
    for (const TagObservation& o : f->tags) {
      const Pose3* X_ET = tag_pose(o.id);
      const double size = pr.tag_size(o.id);
      if (!X_ET || !(size > 0)) continue;
      for (int i = 0; i < 4; ++i) {
        Eigen::Vector2d px;
        if (!pr.cameras[k].model.project(X_CE * (*X_ET * tag_corner_in_tag(i, size)), &px)) continue;
        sq += (px - o.corners_px[static_cast<std::size_t>(i)]).squaredNorm();
        ++n;
      }
    }
  }
  return n ? std::sqrt(sq / n) : std::numeric_limits<double>::quiet_NaN();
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
  std::map<Time, std::vector<const DetectionFrame*>> by_stamp;
  for (const auto& f : r.recording.frames) by_stamp[f.capture_stamp].push_back(&f);
  std::map<int, Pose3> mine_tags;
  for (const auto& t : r.map.all_tags()) mine_tags[t.id] = object_pose_ned_to_enu(t.X_WT);
  std::vector<Pose3> ref_cams = r.X_rig_cam;
  for (std::size_t k = 0; k < pr.cameras.size() && k < ref_cams.size(); ++k) {
    if (const auto it = cams.find(pr.cameras[k].name); it != cams.end()) ref_cams[k] = it->second.X;
  }
  for (const auto& [t, X] : rig) {
    auto it = mine.lower_bound(t - kStampTolerance);
    if (it == mine.end() || it->first > t + kStampTolerance) continue;
    const double e = (it->second.translation() - X.translation()).norm();
    sr += e * e;
    ++c.rig_poses_compared;
    FrameComparison fc;
    fc.stamp = it->first;
    fc.position_diff_m = e;
    const auto fr = by_stamp.find(it->first);
    if (fr != by_stamp.end()) {
      for (const DetectionFrame* f : fr->second) fc.detections += static_cast<int>(f->tags.size());
      fc.netpen_rms_px = frame_rms_px(pr, fr->second, it->second, [&](int id) {
        const auto m = mine_tags.find(id);
        return m == mine_tags.end() ? nullptr : &m->second;
      }, r.X_rig_cam);
      fc.reference_rms_px = frame_rms_px(pr, fr->second, X, [&](int id) {
        const auto m = ref.find(id);
        return m == ref.end() ? nullptr : &m->second.X;
      }, ref_cams);
    } else {
      fc.netpen_rms_px = fc.reference_rms_px = std::numeric_limits<double>::quiet_NaN();
    }
    c.frames.push_back(fc);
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

std::string format_frame_summary(const std::vector<CaseComparison>& rows, double diff_m) {
  char b[512];
  std::snprintf(b, sizeof b,
                "| case | frames > %.0f mm apart (of common) | netpen corner RMS there px | TagSLAM corner RMS there px | "
                "frames where netpen fits worse |\n|---|---|---|---|---|\n",
                1e3 * diff_m);
  std::string out = b;
  for (const auto& c : rows) {
    double sn = 0, sr = 0;
    int n = 0, nv = 0, worse = 0;
    for (const auto& f : c.frames) {
      if (!(f.position_diff_m > diff_m)) continue;
      ++n;
      if (!std::isfinite(f.netpen_rms_px) || !std::isfinite(f.reference_rms_px)) continue;
      sn += f.netpen_rms_px * f.netpen_rms_px;
      sr += f.reference_rms_px * f.reference_rms_px;
      ++nv;
      worse += f.netpen_rms_px > f.reference_rms_px ? 1 : 0;
    }
    if (nv) {
      std::snprintf(b, sizeof b, "| %s | %d (of %zu) | %.3f | %.3f | %d |\n", c.name.c_str(), n, c.frames.size(),
                    std::sqrt(sn / nv), std::sqrt(sr / nv), worse);
    } else {
      std::snprintf(b, sizeof b, "| %s | %d (of %zu) | - | - | - |\n", c.name.c_str(), n, c.frames.size());
    }
    out += b;
  }
  return out;
}

std::string format_frames_csv(const CaseComparison& c) {
  std::string out = "stamp_ns,detections,position_diff_m,netpen_rms_px,reference_rms_px\n";
  char b[160];
  for (const auto& f : c.frames) {
    std::snprintf(b, sizeof b, "%lld,%d,%.6f,%.4f,%.4f\n", static_cast<long long>(f.stamp), f.detections,
                  f.position_diff_m, f.netpen_rms_px, f.reference_rms_px);
    out += b;
  }
  return out;
}

}  // namespace netpen::tagslam
