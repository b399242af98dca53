// netpen map --tagslam-project DIR (in cmd_map.cpp) and netpen tagslam-compare CASE_DIR...: a TagSLAM
// project through netpen's map builder (tagslam/run.hpp), and TagSLAM's regression cases against
// TagSLAM's own results (tagslam/compare.hpp, docs/tagslam.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/tagslam/compare.hpp"
#include "netpen/tagslam/output.hpp"
#include "netpen/tagslam/project.hpp"
#include "netpen/tagslam/run.hpp"

namespace netpen::app {

namespace {

void print_run(const tagslam::RunResult& r, const std::string& out_dir) {
  for (const auto& n : r.notes) std::fprintf(stderr, "netpen map: note: %s\n", n.c_str());
  std::printf("%6s %10s %10s %12s\n", "tag", "seen", "used", "rms_px");
  for (const auto& t : r.report.tags) {
    if (t.observations_used > 0) {
      std::printf("%6d %10d %10d %12.3f\n", t.id, t.observations_seen, t.observations_used, t.reprojection_rms_px);
    } else {
      std::printf("%6d %10d %10d %12s\n", t.id, t.observations_seen, 0, "not mapped");
    }
  }
  std::printf("tags mapped: %zu of %zu seen; gauge: %s (alignment support %d prior tag(s))\n", r.map.tag_count(),
              r.report.tags.size(), r.report.gauge_from_priors ? "the pose priors" : "the first keyframe",
              r.report.prior_alignment_support);
  std::printf("frames: %d, detections %d (ignored %d, remapped %d), keyframes %d; body priors %d, tags in bodies %d\n",
              r.frames, r.detections, r.detections_ignored, r.detections_remapped, r.report.keyframes,
              r.report.body_priors, r.report.tags_in_bodies);
  for (int c : r.report.cameras_initialized_from_data) {
    const auto k = static_cast<std::size_t>(c);
    if (k < r.report.camera_extrinsics_covariance.size() && r.report.camera_extrinsics_covariance[k]) {
      const Eigen::Matrix<double, 6, 6>& C = *r.report.camera_extrinsics_covariance[k];
      const Eigen::Vector3d sr = C.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt();
      const Eigen::Vector3d sp = C.diagonal().tail<3>().cwiseMax(0.0).cwiseSqrt();
      std::printf("camera %d: extrinsics calibrated from the data, 1-sigma rotation (%.3f, %.3f, %.3f) mrad, "
                  "position (%.3f, %.3f, %.3f) mm (rig axes)\n",
                  c, 1e3 * sr.x(), 1e3 * sr.y(), 1e3 * sr.z(), 1e3 * sp.x(), 1e3 * sp.y(), 1e3 * sp.z());
    } else {
      std::printf("camera %d: extrinsics calibrated from the data (no covariance estimate)\n", c);
    }
  }
  for (int c : r.report.cameras_unplaced) {
    std::fprintf(stderr, "netpen map: WARNING: camera %d: no pose in camera_poses.yaml and too few views agree on one: "
                         "its detections are not used\n", c);
  }
  std::printf("observations: %d, invalid %d (gates: Hamming, margin, size, lens), rejected before the graph %d, after "
              "the solve %d, used %d; reprojection RMS %.3f px\n",
              r.report.observations, r.report.observations_invalid, r.report.observations_rejected_init,
              r.report.observations_rejected_solve, r.report.observations_used, r.report.reprojection_rms_px);
  if (r.report.odometry_links > 0 || r.odometry_messages > 0 || r.report.odometry_rejected) {
    std::printf("odometry: %d links in the graph, %d keyframes placed by it, whitened residual RMS %.2f%s\n",
                r.report.odometry_links, r.report.keyframes_initialized_by_odometry, r.report.odometry_residual_rms,
                r.report.odometry_rejected ? " (REJECTED: the map was built without it)" : "");
  }
  // Surveyed measurements: TagSLAM's distance / coordinate diagnostics, measured against estimated.
  for (const auto& m : r.report.measurements) {
    if (m.used) {
      const double d = m.estimated_m - m.measured_m;
      std::printf("measurement %s (%s): measured %.4f m, estimated %.4f m, difference %+.2f mm (%.1f sigma)\n",
                  m.name.c_str(), m.distance ? "distance" : "coordinate", m.measured_m, m.estimated_m, 1e3 * d,
                  std::abs(d) / m.sigma_m);
    } else {
      std::fprintf(stderr, "netpen map: note: measurement %s is not used: %s\n", m.name.c_str(), m.why_unused.c_str());
    }
  }
  for (int id : r.report.suspect_prior_tags) {
    std::fprintf(stderr,
                 "netpen map: WARNING: tag %d is held by a pose prior but reprojects far worse than the map's tags: "
                 "its prior contradicts the views (a wrong surveyed pose, or a map folded onto it)\n", id);
  }
  std::printf("rig trajectory: %zu poses; time: read %.2f s, build %.2f s%s%s\n", r.X_E_rig.size(), r.read_s, r.build_s,
              out_dir.empty() ? "" : "; wrote poses.yaml, camera_poses.yaml, rig.tum in ", out_dir.c_str());
}

}  // namespace

void run_tagslam_project(const std::string& dir, const std::string& bag, const std::string& config, const std::string& out) {
  if (out.empty()) throw CommandError("--tagslam-project needs --out DIR (poses.yaml, camera_poses.yaml, rig.tum go there)");
  const mapping::MapBuilderParams base = mapping::load_map_builder_params(config);
  const tagslam::Project pr = tagslam::load_project(dir);
  tagslam::RunResult r;
  try {
    r = tagslam::run_project(pr, bag.empty() ? tagslam::case_bag(dir) : std::filesystem::path(bag), base);
  } catch (const std::runtime_error& e) {
    throw CommandError(std::string(e.what()) + " (TagSLAM project " + dir + ")");
  }
  tagslam::write_outputs(out, pr, r);
  print_run(r, out);
}

void register_tagslam_compare(CLI::App& app) {
  struct Opts {
    std::vector<std::string> cases;
    std::string config = std::string(NETPEN_CONFIG_DIR) + "/mapping/map-builder-tagslam.yaml";
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("tagslam-compare", "TagSLAM regression cases against TagSLAM's own results (table)");
  cmd->add_option("cases", o->cases, "case folders (tagslam.yaml, cameras.yaml, camera_poses.yaml, tag_detections.bag[.bz2], reference_*)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--config", o->config, "map builder parameters (one configuration for every case)")->check(CLI::ExistingFile);
  cmd->add_option("--out-dir", o->out,
                  "also write each case's poses.yaml, camera_poses.yaml, rig.tum and frames.csv (per common frame: "
                  "position difference, each estimator's corner RMS) into OUT/CASE");
  cmd->callback([o]() {
    const mapping::MapBuilderParams base = mapping::load_map_builder_params(o->config);
    std::vector<tagslam::CaseComparison> rows;
    bool failed = false;
    for (const auto& c : o->cases) {
      try {
        rows.push_back(tagslam::compare_case(c, base));
        const auto& row = rows.back();
        for (int id : row.suspect_prior_tags) {
          std::fprintf(stderr, "netpen tagslam-compare: WARNING: %s: prior tag %d reprojects far worse than the rest\n",
                       row.name.c_str(), id);
        }
        if (!o->out.empty()) {
          const std::filesystem::path d = std::filesystem::path(o->out) / row.name;
          tagslam::write_outputs(d, tagslam::load_project(c), row.run);
          io::write_file_atomic(d / "frames.csv", tagslam::format_frames_csv(row));
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "netpen tagslam-compare: %s: %s\n", c.c_str(), e.what());
        failed = true;
      }
    }
    std::printf("%s", tagslam::format_comparison_table(rows).c_str());
    std::printf("\nWhere the rig trajectories part (each estimator's poses against the frame's own corners):\n\n%s",
                tagslam::format_frame_summary(rows).c_str());
    if (failed) throw CommandError("some cases failed (see above)");
  });
}

}  // namespace netpen::app
