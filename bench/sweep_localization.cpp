// Per-frame localization accuracy on tank-loop against turbidity (issue #4).
//
// Replays the TRUE rig trajectory of a `netpen survey --scenario tank-loop` recording (its
// truth_frames.csv, evaluation only) and, for each water type, re-renders the camera at those poses
// (motion blur from the trajectory's finite-difference velocity), runs the scenario's AprilTag front
// end and mapping::Localizer (scenario `localizer:`; gravity hint from the recording's IMU), once
// on the true map (the world's tags) and, with --map, on the survey map (expressed in the world by
// aligning its reference tag, as `netpen map --compare-scenario` does). The frames are localized in
// sequence, so the localizer warm-starts as on the vehicle (every `stride`-th frame: 20 Hz / stride).
//
// Water rows: the scenario's own camera (clear tank water) and the ocean / coastal / harbour /
// turbid types with their Beer-Lambert coefficients (sim::attenuation_for_water_type), with the
// turbid-water optics of bench/sweep_vision.cpp (veiling light 0.35, forward scatter sigma 2 px
// with weight 1 - exp(-0.25 c r)). The detector is the scenario's, unchanged.
//
//   sweep_localization --recording DIR [--map FILE [--map-only]] [--stride N] [--scenario NAME|PATH]
//                      [--localizer FILE] [--clear-only] [--out FILE]
// Prints a markdown table (and writes it to FILE with --out). --map-only prints the map's error split
// in the tag frames and bins the recording's detections against the true corners (size, image
// border, view angle, Hamming). Diagnostics by environment variable: SWEEP_SHOW_BAD=1 lists
// detections with a corner RMS > 2 px (--map-only) and poses off by > 2 cm; SWEEP_RECHECK=FRAME
// re-renders one frame at its true pose and prints each tag's corner errors with and without
// sub-pixel refinement and decimation.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "netpen/core/angles.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/mission/survey.hpp"
#include "netpen/mapping/localizer.hpp"
#include "netpen/mapping/recording.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/mission/metrics.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/vision/tag_detector.hpp"

namespace {

using namespace netpen;

struct Errors {
  std::vector<double> pos_m, yaw_rad;
  std::array<std::vector<double>, 4> pos_by_tags;  // 1, 2, 3+ tags used (index 0 unused)
  std::vector<double> pos_confident_m, yaw_confident_rad;  // frames whose reported position 1-sigma is < 2 cm
  void add(const Pose3& est, const Pose3& truth, int tags, const Matrix6d& cov) {
    const double e = (est.translation() - truth.translation()).norm();
    pos_m.push_back(e);
    const double yaw = angle_diff(yaw_from_rotation(est.linear()), yaw_from_rotation(truth.linear()));
    if (std::sqrt(cov.bottomRightCorner<3, 3>().trace()) < 0.02) {
      pos_confident_m.push_back(e);
      yaw_confident_rad.push_back(yaw);
    }
    pos_by_tags[static_cast<std::size_t>(std::clamp(tags, 1, 3))].push_back(e);
    yaw_rad.push_back(angle_diff(yaw_from_rotation(est.linear()), yaw_from_rotation(truth.linear())));
  }
};

double rms(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}
double median_abs(std::vector<double> v) {
  if (v.empty()) return NAN;
  for (double& x : v) x = std::abs(x);
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
std::string fmt(double v, const char* f) {
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Tags fully in the image, in front of the camera, with their printed face toward it.
int visible_tags(const sim::WorldSpec& world, const vision::CameraModel& cam, const Pose3& X_WC) {
  const Pose3 X_CW = X_WC.inverse();
  int n = 0;
  for (const auto& t : world.tags) {
    const Pose3 X_CT = X_CW * t.X_WT;
    if (X_CT.linear().col(2).dot(-X_CT.translation()) <= 0.0) continue;
    bool in = true;
    for (int c = 0; c < 4 && in; ++c) {
      Eigen::Vector2d px;
      in = cam.project(X_CT * tag_corner_in_tag(c, t.size_m), &px) && px.x() >= 0 && px.y() >= 0 &&
           px.x() < cam.intrinsics().width_px && px.y() < cam.intrinsics().height_px;
    }
    n += in ? 1 : 0;
  }
  return n;
}

// Tags whose printed square (with the white border, 10/8 of the black edge for the 36h11/25h9
// families) comes within its own size of a tag on another net panel: at a polygon corner the two
// overlap in the world and each hides part of the other (see docs/mapping.md).
std::vector<bool> corner_tags(const sim::WorldSpec& world) {
  std::vector<bool> out(world.tags.size(), false);
  for (std::size_t a = 0; a < world.tags.size(); ++a) {
    for (std::size_t b = 0; b < world.tags.size(); ++b) {
      const auto& A = world.tags[a];
      const auto& B = world.tags[b];
      if (a == b || A.X_WT.linear().col(2).dot(B.X_WT.linear().col(2)) > 0.9) continue;
      if ((A.X_WT.translation() - B.X_WT.translation()).norm() < 1.25 * (A.size_m + B.size_m)) out[a] = true;
    }
  }
  return out;
}

struct Row {
  std::string water;
  double attenuation = 0;
  long frames = 0, frames_visible = 0, tags_visible = 0, tags_detected = 0;
  long loc_true = 0, loc_built = 0;
  Errors e_true, e_built;
  Errors e_true_clean;  // frames whose used detections include no corner tag
};

}  // namespace

int main(int argc, char** argv) {
  std::string rec_dir, map_path, out_path, scenario = NETPEN_CONFIG_DIR "/scenarios/tank-loop.yaml";
  int stride = 5;
  bool only_map = false;    // --map-only: just the map's error breakdown, no rendering
  bool clear_only = false;  // --clear-only: the scenario's water only
  std::string localizer_path;  // --localizer FILE: a `localizer:` file instead of the scenario's
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(std::string(argv[i]) + " needs a value");
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--recording")) rec_dir = next();
    else if (!std::strcmp(argv[i], "--map")) map_path = next();
    else if (!std::strcmp(argv[i], "--out")) out_path = next();
    else if (!std::strcmp(argv[i], "--scenario")) scenario = next();
    else if (!std::strcmp(argv[i], "--map-only")) only_map = true;
    else if (!std::strcmp(argv[i], "--clear-only")) clear_only = true;
    else if (!std::strcmp(argv[i], "--localizer")) localizer_path = next();
    else if (!std::strcmp(argv[i], "--stride")) stride = std::max(1, std::atoi(next().c_str()));
    else {
      std::fprintf(stderr, "usage: sweep_localization --recording DIR [--map FILE] [--stride N] [--scenario S] [--out F]\n");
      return 2;
    }
  }
  if (rec_dir.empty()) {
    std::fprintf(stderr, "sweep_localization: --recording DIR is required (a netpen survey of tank-loop)\n");
    return 2;
  }
  mission::Scenario sc = mission::load_scenario(scenario);
  if (!localizer_path.empty()) sc.onboard.localizer = mapping::load_localizer_params(localizer_path);
  const mapping::SurveyRecording rec = mapping::read_recording(rec_dir);
  const std::vector<Pose3> truth = mission::read_truth_frames(std::filesystem::path(rec_dir) / "truth_frames.csv");
  if (truth.size() != rec.frames.size()) throw std::runtime_error("truth_frames.csv does not match the recording");
  const vision::CameraModel& cam = sc.sim.cameras.front();  // renders; the localizer gets the same model
  const Pose3& X_BC = cam.X_GC();

  const mapping::TagMap true_map = mission::true_tag_map(sc.sim.world);
  std::optional<mapping::TagMap> built;
  Pose3 X_WM = Pose3::Identity();
  int ref = -1;
  if (!map_path.empty()) {
    built = mapping::load_tag_map(map_path);
    ref = sc.onboard.map_builder.reference_tag_id;
    const mapping::MapTag* mref = ref >= 0 ? built->find(ref) : nullptr;
    const sim::TagPlacement* tref = nullptr;
    for (const auto& t : sc.sim.world.tags) {
      if (t.id == ref) tref = &t;
    }
    if (!mref || !tref) throw std::runtime_error("the map does not hold the scenario's reference tag");
    // The built map's X_WT is in its own frame M until aligned on the reference tag (docs/frames.md).
    X_WM = tref->X_WT * mref->X_WT.inverse();
    // The map's own error, split in each true tag's frame: in-plane vs along-normal position, and
    // rotation about the normal vs tilt (what limits a map of small tags is usually the tilt).
    std::vector<double> in_plane, normal, twist, tilt, pos_clean, rot_clean;
    const std::vector<bool> corner = corner_tags(sc.sim.world);
    for (std::size_t k = 0; k < sc.sim.world.tags.size(); ++k) {
      const auto& t = sc.sim.world.tags[k];
      const mapping::MapTag* m = built->find(t.id);
      if (!m) continue;
      const Pose3 est = X_WM * m->X_WT;
      const Eigen::Vector3d dp = t.X_WT.linear().transpose() * (est.translation() - t.X_WT.translation());
      const Eigen::Vector3d dr = so3_log(t.X_WT.linear().transpose() * est.linear());
      in_plane.push_back(dp.head<2>().norm());
      normal.push_back(dp.z());
      twist.push_back(dr.z());
      tilt.push_back(dr.head<2>().norm());
      if (!corner[k]) {
        pos_clean.push_back(dp.norm());
        rot_clean.push_back(dr.norm());
      }
    }
    std::printf("survey map, the %zu tags clear of the net corners: position RMS %.2f mm, orientation RMS %.3f deg\n",
                pos_clean.size(), 1e3 * rms(pos_clean), rad_to_deg(rms(rot_clean)));
    std::printf("survey map vs truth (aligned on tag %d, %zu tags), in the tag frames: position in-plane RMS %.2f mm, "
                "along the normal RMS %.2f mm; rotation about the normal RMS %.3f deg, tilt RMS %.3f deg\n",
                ref, in_plane.size(), 1e3 * rms(in_plane), 1e3 * rms(normal), rad_to_deg(rms(twist)),
                rad_to_deg(rms(tilt)));
  }

  if (const char* fr = std::getenv("SWEEP_RECHECK")) {
    // Re-render one frame at the true pose and detect with and without sub-pixel refinement.
    const std::size_t i = static_cast<std::size_t>(std::atol(fr));
    const sim::CameraRenderer renderer(sc.sim.world, cam, sc.sim.camera_sim);
    const ImageU8 image = renderer.render(truth[i] * X_BC, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1);
    const Pose3 X_CW = (truth[i] * X_BC).inverse();
    for (bool refine : {false, true}) {
      vision::TagDetectorParams dp = sc.onboard.detector;
      dp.subpixel_refine = refine;
      for (double dec : {2.0, 1.0}) {
        dp.decimate = dec;
        const vision::TagDetector det(dp);
        for (const auto& d : det.detect(image, &cam)) {
          for (const auto& t : sc.sim.world.tags) {
            if (t.id != d.id) continue;
            std::printf("refine %d decimate %.0f id %d:", refine ? 1 : 0, dec, d.id);
            for (int c = 0; c < 4; ++c) {
              Eigen::Vector2d px;
              cam.project(X_CW * (t.X_WT * tag_corner_in_tag(c, t.size_m)), &px);
              std::printf(" (%.2f, %.2f)", d.corners_px[c].x() - px.x(), d.corners_px[c].y() - px.y());
            }
            std::printf("\n");
          }
        }
      }
    }
    return 0;
  }
  if (only_map) {
    // Diagnostics of the recording's detections against the true corners (distorted px), binned by
    // what could make a corner bad: tag size, closeness to the image border, view angle.
    struct Bin {
      long n = 0, bad = 0;
      double sq = 0;
    };
    std::map<std::string, Bin> bins;
    for (std::size_t i = 0; i < rec.frames.size(); ++i) {
      const Pose3 X_CW = (truth[i] * X_BC).inverse();
      for (const auto& d : rec.frames[i].tags) {
        const sim::TagPlacement* tp = nullptr;
        for (const auto& t : sc.sim.world.tags) {
          if (t.id == d.id) tp = &t;
        }
        if (!tp) continue;
        std::array<Eigen::Vector2d, 4> px;
        bool ok = true;
        for (int c = 0; c < 4 && ok; ++c) ok = cam.project(X_CW * (tp->X_WT * tag_corner_in_tag(c, tp->size_m)), &px[c]);
        if (!ok) continue;
        double e2 = 0, side = 1e9, border = 1e9;
        for (int c = 0; c < 4; ++c) {
          e2 += (d.corners_px[c] - px[c]).squaredNorm();
          side = std::min(side, (px[(c + 1) % 4] - px[c]).norm());
          border = std::min({border, px[c].x(), px[c].y(), cam.intrinsics().width_px - px[c].x(),
                             cam.intrinsics().height_px - px[c].y()});
        }
        const double rms_c = std::sqrt(e2 / 4);
        static int shown = 0;
        if (std::getenv("SWEEP_SHOW_BAD") && rms_c > 2.0 && border >= 40 && shown < 12) {
          ++shown;
          std::printf("  bad: frame %zu id %d side %.0f px, corners err", i, d.id, side);
          for (int c = 0; c < 4; ++c) std::printf(" (%.2f, %.2f)", d.corners_px[c].x() - px[c].x(), d.corners_px[c].y() - px[c].y());
          std::printf("\n");
        }
        const Pose3 X_CT = X_CW * tp->X_WT;
        const double view = rad_to_deg(std::acos(std::clamp(
            X_CT.linear().col(2).dot(-X_CT.translation().normalized()), -1.0, 1.0)));
        auto add = [&](const std::string& k) {
          Bin& b = bins[k];
          ++b.n;
          b.sq += e2 / 4;
          b.bad += rms_c > 1.0 ? 1 : 0;
        };
        add(std::string("side ") + (side < 30 ? "<30" : side < 45 ? "30-45" : side < 60 ? "45-60" : ">=60") + " px");
        add(std::string("border ") + (border < 5 ? "<5" : border < 15 ? "5-15" : border < 40 ? "15-40" : ">=40") + " px");
        add(std::string("view ") + (view < 20 ? "<20" : view < 40 ? "20-40" : view < 60 ? "40-60" : ">=60") + " deg");
        add(std::string("hamming ") + std::to_string(d.hamming));
      }
    }
    for (const auto& [k, b] : bins) {
      std::printf("  %-16s %6ld detections, corner RMS %.3f px, %.1f %% with corner RMS > 1 px\n", k.c_str(), b.n,
                  std::sqrt(b.sq / static_cast<double>(std::max(1L, b.n))), 100.0 * static_cast<double>(b.bad) / static_cast<double>(std::max(1L, b.n)));
    }
    return 0;
  }

  struct Water {
    const char* name;
    sim::WaterType type;
  };
  const std::vector<Water> waters = {{"clear (scenario)", sim::WaterType::kClear},
                                     {"ocean", sim::WaterType::kOcean},
                                     {"coastal", sim::WaterType::kCoastal},
                                     {"harbour", sim::WaterType::kHarbour},
                                     {"turbid", sim::WaterType::kTurbid}};
  std::set<int> is_corner;
  {
    const auto c = corner_tags(sc.sim.world);
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (c[k]) is_corner.insert(sc.sim.world.tags[k].id);
    }
  }
  std::vector<Row> rows;
  const double dt = 1.0 / sc.sim.camera_sim.rate_hz;
  for (const Water& w : waters) {
    if (only_map || (clear_only && w.type != sim::WaterType::kClear)) continue;
    sim::CameraSimParams p = sc.sim.camera_sim;
    if (w.type != sim::WaterType::kClear) {
      p.water_type = w.type;
      p.attenuation_per_m = sim::attenuation_for_water_type(w.type);
      p.backscatter = 0.35;
      p.forward_scatter_sigma_px = 2.0;
      p.forward_scatter_per_m = 0.25 * p.attenuation_per_m;
    }
    const sim::CameraRenderer renderer(sc.sim.world, cam, p);
    const vision::TagDetector detector(sc.onboard.detector);
    mapping::Localizer loc_true(true_map, {cam}, sc.onboard.localizer);
    std::optional<mapping::Localizer> loc_built;
    if (built) loc_built.emplace(*built, std::vector<vision::CameraModel>{cam}, sc.onboard.localizer);
    Row row;
    row.water = w.name;
    row.attenuation = p.attenuation_per_m;
    std::size_t imu = 0;
    for (std::size_t i = 1; i + 1 < truth.size(); i += static_cast<std::size_t>(stride)) {
      const Pose3 X_WC = truth[i] * X_BC;
      // Central differences of the true trajectory (body frame), then moved to the camera.
      const Eigen::Vector3d v_W = (truth[i + 1].translation() - truth[i - 1].translation()) / (2 * dt);
      const Eigen::Vector3d w_B = so3_log(truth[i - 1].linear().transpose() * truth[i + 1].linear()) / (2 * dt);
      const Eigen::Matrix3d R_CB = X_BC.linear().transpose();
      const Eigen::Vector3d v_C = R_CB * (truth[i].linear().transpose() * v_W + w_B.cross(X_BC.translation()));
      const ImageU8 image = renderer.render(X_WC, v_C, R_CB * w_B, p.frame_seed(i));
      DetectionFrame f;
      f.capture_stamp = rec.frames[i].capture_stamp;
      f.delivery_stamp = rec.frames[i].delivery_stamp;
      f.camera_index = 0;
      f.tags = detector.detect(image, &cam);
      ++row.frames;
      const int vis = visible_tags(sc.sim.world, cam, X_WC);
      row.tags_visible += vis;
      row.frames_visible += vis > 0 ? 1 : 0;
      for (const auto& t : f.tags) row.tags_detected += true_map.find(t.id) ? 1 : 0;
      while (imu + 1 < rec.imu.size() && rec.imu[imu + 1].stamp <= f.capture_stamp) ++imu;
      if (!rec.imu.empty()) {
        loc_true.set_gravity_hint(rec.imu[imu].accel_m_s2);
        if (loc_built) loc_built->set_gravity_hint(rec.imu[imu].accel_m_s2);
      }
      bool has_corner = false;
      for (const auto& t : f.tags) has_corner = has_corner || is_corner.count(t.id) > 0;
      const long warm_before = loc_true.stats().frames_warm_started;
      if (const auto m = loc_true.localize(f)) {
        if (std::getenv("SWEEP_SHOW_BAD") && (m->X_WG.translation() - truth[i].translation()).norm() > 0.02) {
          std::printf("  bad pose: frame %zu, %d of %zu tags used, %s, error %.1f mm (1-sigma %.1f mm), rms %.2f px, ids", i, m->tags_used,
                      f.tags.size(), loc_true.stats().frames_warm_started > warm_before ? "warm" : "search",
                      1e3 * (m->X_WG.translation() - truth[i].translation()).norm(),
                      1e3 * std::sqrt(m->covariance.bottomRightCorner<3, 3>().trace()), m->reprojection_rms_px);
          for (const auto& t : f.tags) std::printf(" %d%s", t.id, is_corner.count(t.id) ? "c" : "");
          std::printf("\n");
        }
        ++row.loc_true;
        row.e_true.add(m->X_WG, truth[i], m->tags_used, m->covariance);
        if (!has_corner) row.e_true_clean.add(m->X_WG, truth[i], m->tags_used, m->covariance);
      }
      if (loc_built) {
        if (const auto m = loc_built->localize(f)) {
          ++row.loc_built;
          row.e_built.add(X_WM * m->X_WG, truth[i], m->tags_used, m->covariance);
        }
      }
    }
    std::fprintf(stderr, "%s: %ld frames, %ld localized on the true map\n", w.name, row.frames, row.loc_true);
    rows.push_back(std::move(row));
  }

  std::ostringstream md;
  md << "| water (c, 1/m) | frames with a tag in view | tags detected / in view | map | localized / frames with a tag"
        " | position RMSE mm (median) | yaw RMSE deg | RMSE by tags used 1 / 2 / 3+ mm (frames) |"
        " frames reporting a position 1-sigma < 2 cm: share, RMSE mm, yaw RMSE deg |\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    for (int which = 0; which < (built ? 3 : 2); ++which) {
      const Errors& e = which == 0 ? r.e_true : which == 1 ? r.e_true_clean : r.e_built;
      const long n = which == 0 ? r.loc_true : which == 1 ? static_cast<long>(r.e_true_clean.pos_m.size()) : r.loc_built;
      md << "| " << r.water << " (" << fmt(r.attenuation, "%.2f") << ") | " << r.frames_visible << " / " << r.frames
         << " | " << fmt(r.tags_visible ? 100.0 * static_cast<double>(r.tags_detected) / static_cast<double>(r.tags_visible) : NAN, "%.1f %%")
         << " | " << (which == 0 ? "true" : which == 1 ? "true, no corner tag in view" : "survey") << " | "
         << fmt(r.frames_visible ? 100.0 * static_cast<double>(n) / static_cast<double>(r.frames_visible) : NAN, "%.1f %%")
         << " | " << fmt(1e3 * rms(e.pos_m), "%.2f") << " (" << fmt(1e3 * median_abs(e.pos_m), "%.2f") << ") | "
         << fmt(rad_to_deg(rms(e.yaw_rad)), "%.3f") << " | " << fmt(1e3 * rms(e.pos_by_tags[1]), "%.1f") << " ("
         << e.pos_by_tags[1].size() << ") / " << fmt(1e3 * rms(e.pos_by_tags[2]), "%.1f") << " ("
         << e.pos_by_tags[2].size() << ") / " << fmt(1e3 * rms(e.pos_by_tags[3]), "%.1f") << " ("
         << e.pos_by_tags[3].size() << ") | "
         << fmt(e.pos_m.empty() ? NAN : 100.0 * static_cast<double>(e.pos_confident_m.size()) / static_cast<double>(e.pos_m.size()), "%.1f %%")
         << ", " << fmt(1e3 * rms(e.pos_confident_m), "%.2f") << ", " << fmt(rad_to_deg(rms(e.yaw_confident_rad)), "%.3f")
         << " |\n";
    }
  }
  std::printf("%s", md.str().c_str());
  if (!out_path.empty()) io::write_file_atomic(out_path, md.str());
  return 0;
}
