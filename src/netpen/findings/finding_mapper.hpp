#pragma once
// Findings on the net (docs/inspection.md, "Findings"): each frame's detections are placed on the
// believed net (placement.hpp), gated against the findings so far (Mahalanobis in arc/depth,
// kind-compatible), fused into one finding with a covariance, confirmed after N sightings within T
// seconds in at least a given fraction of the frames that looked at it (the camera pose puts the
// candidate in view), and dropped as unconfirmed candidates when not seen for a while. Each finding keeps its
// best crop. The same frames feed the coverage map and the fouling per panel.
//
// Onboard: plain data in and out, no I/O, no clock (time is the frames' stamps).
#include <array>
#include <cstddef>
#include <deque>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "netpen/core/net_frame.hpp"
#include "netpen/core/time.hpp"
#include "netpen/findings/coverage.hpp"
#include "netpen/findings/params.hpp"
#include "netpen/findings/placement.hpp"
#include "netpen/inspect/inspection.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::findings {

// Holes and torn twines may be one piece of damage seen at two scales; fouling merges only with fouling.
bool kinds_compatible(NetDamageKind a, NetDamageKind b);

struct FindingCrop {
  cv::Mat pixels;          // the crop (8-bit, 1 or 3 channels), empty until an image came with a sighting
  Time stamp = 0;          // the frame it came from
  double score = 0.0;
  double range_m = 0.0;
  double quality = -1.0;   // score / max(range, 0.1 m): the crop kept is the highest
  Eigen::Vector2i origin_px = Eigen::Vector2i::Zero();  // top-left of the crop in that frame
};

struct Finding {
  int id = 0;                           // 1, 2, ... in order of first sighting (ids of dropped candidates are not reused)
  NetDamageKind kind = NetDamageKind::kHole;
  int panel = -1;
  double arc_m = 0.0;                   // fused, wrapped
  double depth_m = 0.0;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // of (arc, depth)
  double size_m = 0.0;                  // mean of the sightings' sizes weighted by 1 / metres_per_px^2
  double size_max_m = 0.0;
  double area_m2 = 0.0;                 // same weighting
  int sightings = 0;                    // frames that saw it
  int detections = 0;                   // detections merged (a frame may hold more than one)
  int looks = 0;                        // resolved frames that looked at it (those that saw it included)
  int retractions = 0;
  Time first_seen = 0;
  Time last_seen = 0;
  bool confirmed = false;
  Time confirmed_at = 0;
  double best_score = 0.0;
  double min_range_m = 0.0;
  std::array<int, 3> kind_votes{0, 0, 0};  // detections per NetDamageKind
  FindingCrop crop;

  // internal bookkeeping
  std::deque<Time> recent;              // sighting stamps within the confirmation window
  std::deque<Time> recent_looks;        // look stamps within the confirmation window
  double size_weight = 0.0;
};

// Fouling aggregated per panel through the same projection: each resolved cell of a frame's fouling
// grid is placed at its centre pixel and weighted by its area on the net.
struct PanelFouling {
  double observed_m2 = 0.0;     // net area the fouling cells covered (overlapping frames count again)
  double weighted_sum = 0.0;    // sum of fraction x area
  int cells = 0;
  double mean_fraction() const { return observed_m2 > 0.0 ? weighted_sum / observed_m2 : 0.0; }
};

struct MapperCounters {
  int frames = 0;
  int frames_without_pose = 0;        // pose or covariance not finite: skipped
  int frames_not_resolved = 0;        // inspection did not resolve the net (no coverage from them)
  int detections = 0;
  int placed = 0;
  int not_placed_no_hit = 0;
  int not_placed_too_far = 0;
  int not_placed_grazing = 0;
  int not_placed_bad_input = 0;
  int merged = 0;                     // detections that joined an existing finding
  int candidates_created = 0;
  int candidates_expired = 0;
  int confirmed = 0;
  int confirm_held_by_rate = 0;       // sightings that met confirm_sightings but not confirm_min_detection_rate
  int retracted = 0;                  // confirmed findings later retracted (seen in too few of their looks)
};

class FindingMapper {
 public:
  // The camera is the onboard camera model (its intrinsics and distortion; the pose comes with each
  // frame). The net is the BELIEVED net. The band: the planned depth band (the coverage's).
  FindingMapper(const FindingsParams& params, const vision::CameraModel& camera, const NetFrame& net,
                double band_top_m, double band_bottom_m);

  // One frame: its inspection, the camera pose estimate at its stamp and, optionally, the image
  // (for crops; an empty Mat keeps none). Frames must come in stamp order.
  void add_frame(const inspect::FrameInspection& inspection, const CameraPoseEstimate& pose, const cv::Mat& image);

  // All live findings: confirmed ones and candidates not yet expired, by id.
  const std::vector<Finding>& findings() const { return findings_; }
  std::vector<Finding> confirmed() const;
  const CoverageMap& coverage() const { return coverage_; }
  const std::vector<PanelFouling>& fouling() const { return fouling_; }
  const MapperCounters& counters() const { return counters_; }
  const FindingsParams& params() const { return params_; }
  const NetFrame& net() const { return net_; }

 private:
  void add_sighting(const inspect::ImageDetection& d, const Placement& p, Time stamp, const cv::Mat& image);
  void add_fouling(const inspect::FrameInspection& inspection, const CameraPoseEstimate& pose);
  void expire(Time now);
  void count_looks(const CameraPoseEstimate& pose, Time stamp);
  void try_confirm(Finding& f, Time stamp);

  FindingsParams params_;
  vision::CameraModel camera_;
  NetFrame net_;
  CoverageMap coverage_;
  std::vector<Finding> findings_;
  std::vector<PanelFouling> fouling_;
  MapperCounters counters_;
  int next_id_ = 1;
  Time last_stamp_ = 0;
  std::vector<Eigen::Vector3d> fouling_rays_C_;  // centre rays of the last fouling grid's cells
  int fouling_rows_ = 0, fouling_cols_ = 0;
};

// Crops the region of a detection (its outline's bounding box grown by crop_margin, at least
// crop_min_side_px, clamped to the image, scaled down to crop_max_side_px); returns a deep copy
// and its top-left corner.
cv::Mat crop_detection(const cv::Mat& image, const inspect::ImageDetection& d, const MergingParams& params,
                       Eigen::Vector2i* origin_px);

}  // namespace netpen::findings
