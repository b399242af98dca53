#pragma once
// What one camera image shows of the net: the output of inspect::NetInspector (one image, no pose)
// and the input of findings:: (placement on the net, merging, coverage). Onboard: no truth here.
//
// Pixel coordinates are those of the image as captured (distorted), u right, v down, the centre of
// the top-left pixel at (0, 0), as everywhere in netpen (vision/camera_model.hpp).
#include <vector>

#include <Eigen/Core>

#include "netpen/core/net_frame.hpp"
#include "netpen/core/time.hpp"

namespace netpen::inspect {

// One damage candidate in one image.
struct ImageDetection {
  NetDamageKind kind = NetDamageKind::kHole;
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> outline_px;  // closed polygon around the region (implied closing edge)
  double area_px2 = 0.0;                    // region area
  // Holes and torn twines: the region's area over the image's median mesh-opening area (1 = an
  // intact mesh, 2 = a torn twine's double mesh, >> 1 a hole). Fouling: the covered fraction [0, 1].
  double opening_ratio = 0.0;
  double score = 0.0;  // [0, 1]: how far beyond the outlier threshold (0 = at it)
};

struct FrameInspection {
  Time stamp = 0;                // the image's capture stamp
  bool net_resolved = false;     // twine segmented and openings measured
  double mesh_pitch_px = 0.0;    // median mesh pitch (twine centre to centre); 0 when not resolved
  int openings_measured = 0;     // intact openings the statistics came from
  std::vector<ImageDetection> detections;
  // The fouling fraction over a grid of image cells, row-major, fouling_rows x fouling_cols; NaN
  // where no net is resolved in the cell.
  int fouling_rows = 0;
  int fouling_cols = 0;
  std::vector<float> fouling_fraction;
};

}  // namespace netpen::inspect
