#pragma once
// One row of the TagSLAM comparison (docs/tagslam.md): a case folder of TagSLAM's regression suite
// (tagslam.yaml, cameras.yaml, camera_poses.yaml, tag_detections.bag[.bz2], reference_tags.yaml,
// reference_cams.yaml, reference_rig.tum) run through run_project and compared with TagSLAM's own
// results. No alignment: both maps are in the frame the case's own priors define.
#include <filesystem>
#include <string>
#include <vector>

#include "netpen/mapping/map_builder.hpp"
#include "netpen/tagslam/run.hpp"

namespace netpen::tagslam {

// One rig pose both netpen and TagSLAM have: how far apart, and how well each explains the frame's
// own detections (corner RMS in distorted pixels through that estimator's rig pose, tag map and
// camera extrinsics; NaN where no tag of the frame is in that map).
struct FrameComparison {
  Time stamp = 0;
  int detections = 0;
  double position_diff_m = 0.0;
  double netpen_rms_px = 0.0;
  double reference_rms_px = 0.0;
};

struct CaseComparison {
  std::string name;
  int tags_mapped = 0;          // by netpen
  int tags_reference = 0;       // in reference_tags.yaml
  int tags_common = 0;
  std::vector<int> tags_missing;  // in the reference, not mapped
  double position_rms_m = 0.0, position_max_m = 0.0;
  double angle_rms_deg = 0.0;
  int cameras_compared = 0;
  double camera_position_max_m = 0.0, camera_angle_max_deg = 0.0;  // extrinsics vs reference_cams.yaml
  int rig_poses_compared = 0, rig_poses_reference = 0;
  double rig_ate_m = 0.0;       // position RMS over common stamps
  std::vector<FrameComparison> frames;  // per common stamp
  double reprojection_rms_px = 0.0;
  double wall_s = 0.0;          // read + build + trajectory
  std::vector<int> suspect_prior_tags;
  RunResult run;
};

// The case's bag: tag_detections.bag, else tag_detections.bag.bz2. Throws std::runtime_error.
std::filesystem::path case_bag(const std::filesystem::path& dir);
CaseComparison compare_case(const std::filesystem::path& dir, const mapping::MapBuilderParams& base);
// Markdown table (header + one row per case).
std::string format_comparison_table(const std::vector<CaseComparison>& rows);
// Where the trajectories part: per case, the common frames more than diff_m apart and the corner
// RMS of each estimator's poses over those frames (a markdown table).
std::string format_frame_summary(const std::vector<CaseComparison>& rows, double diff_m = 0.01);
// frames.csv: stamp_ns,detections,position_diff_m,netpen_rms_px,reference_rms_px.
std::string format_frames_csv(const CaseComparison& c);

}  // namespace netpen::tagslam
