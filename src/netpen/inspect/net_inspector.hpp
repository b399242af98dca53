#pragma once
// inspect::NetInspector: net damage candidates in one grey image, by classical computer vision
// (OpenCV imgproc only; docs/inspection.md, "Detection on images").
//
//  1. Twine. The twine is segmented by local contrast: a pixel is twine when it differs from the
//     mean of a square window around it (window ~ 2 mesh pitches), on the twine's side, by more than
//     an offset that scales with the image's noise (after a Gaussian pre-smoothing). The dim periphery
//     (vignetting, the lamps' falloff), where the twine is not resolved above the noise, is left out.
//     The twine can be darker
//     (back-lit, or seen against bright water) or brighter (lamp-lit against dark water) than what
//     lies behind it; `polarity: auto` picks, per image, the side of the residual with the heavier
//     tail (the twine is the thin minority structure, the background the majority).
//  2. Openings. The mesh openings are the 4-connected components of the non-twine pixels. Those that
//     touch the image border or the masked regions (InspectHint::masked_px, e.g. the tags the tag
//     detector found) are never measured. The intact openings' area is summarised by its median and
//     MAD; the mesh pitch is the median distance from an opening's centroid to its nearest neighbour.
//  3. Outliers. An opening whose area is `torn_min_ratio` .. `hole_min_ratio` times the median (and
//     `min_robust_z` MADs above it) is a torn twine (two meshes opened into one); at least
//     `hole_min_ratio` times the median, a hole. A large region whose mean intensity is nearer the
//     twine's than the openings' is not an opening seen through: it is solid growth (fouling).
//     Each candidate is confirmed by its surroundings: damage in a resolved net is ringed by intact
//     openings; where faint twine breaks up under noise, the neighbours are broken too.
//  4. Fouling. Over a grid of image cells, the fouling fraction is 1 - (open area in the cell) /
//     (the net's clean open fraction x the cell's net area), in [0, 1]; the clean open fraction is
//     the median opening area over the pitch squared. Connected cells at or above
//     `fouling_min_fraction` form one fouling detection.
//
// No I/O, no clock, no globals. One NetInspector holds reusable buffers and its counters, so it must
// not be used from two threads at once.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/msgs.hpp"
#include "netpen/core/time.hpp"
#include "netpen/inspect/inspection.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::inspect {

enum class TwinePolarity { kAuto, kDark, kBright };

// Every tunable of the inspector; config/inspect/default.yaml holds these defaults, documented.
struct NetInspectorParams {
  TwinePolarity polarity = TwinePolarity::kAuto;
  // Local-contrast window: this many mesh pitches wide (odd, clamped to [min, max] px). With no
  // pitch hint the first pass uses default_window_px, and the image is segmented again with the
  // window from the measured pitch when the two differ by more than a factor 1.5.
  double window_pitches = 2.0;
  int default_window_px = 15;
  int min_window_px = 5;
  int max_window_px = 151;
  // Gaussian pre-smoothing of the image against sensor noise (px; 0 = none), and the twine threshold
  // below (dark) / above (bright) the local mean: max(offset_dn, noise_k x the noise), the noise being
  // the MAD of neighbour differences (the smaller of the two axes), scaled for the pre-smoothing.
  // The residual is averaged over line_px pixels along rows and along columns (the twine is a line:
  // its contrast stays, the noise falls by sqrt(line_px)); the noise in the threshold is scaled to
  // match. close_gaps bridges one-pixel breaks of the twine mask (3 x 3 closing).
  double presmooth_sigma_px = 0.0;
  double offset_dn = 3.0;
  double noise_k = 2.5;
  int line_px = 5;
  bool close_gaps = true;
  // The dim periphery connected to the image border whose local contrast (mean |residual|) is below
  // min_contrast_k x the noise is not inspected (0 = inspect everything).
  double min_contrast_k = 2.0;
  // An opening smaller than this is noise, not a mesh (px^2); the net is resolved only when at least
  // min_openings intact openings are measured and their median area is at least min_median_area_px.
  double min_opening_area_px = 3.0;
  int min_openings = 30;
  double min_median_area_px = 6.0;
  // Outlier thresholds on area / median area, and the robust z ((area - median) / (1.4826 MAD)).
  double torn_min_ratio = 1.6;
  double hole_min_ratio = 3.2;
  double min_robust_z = 4.0;
  // A hole larger than this many median openings is not a hole but the edge of the net (or open
  // water): dropped.
  double max_hole_ratio = 4000.0;
  // A region is solid (fouling) rather than seen-through when its mean intensity lies within this
  // fraction of the way from the twine's median intensity to the openings' median intensity.
  double solid_max_level = 0.5;
  // Confirmation of a torn-twine or hole candidate: at least this fraction of the non-twine pixels
  // within confirm_ring_pitches of its box must be intact openings (damage in a resolved net is
  // surrounded by intact meshes; where faint twine breaks up, the neighbours are broken too).
  double confirm_ring_pitches = 1.5;
  double confirm_min_intact_fraction = 0.6;
  // Fouling grid: cells of about this many pixels (rows and columns from the image size), the
  // fraction of a cell that must be net for its fraction to be defined, and the detection threshold.
  int fouling_cell_px = 32;
  double fouling_min_net_fraction = 0.5;
  double fouling_min_fraction = 0.5;
  // Detection outlines: polygon simplification tolerance (px).
  double outline_epsilon_px = 0.7;
  // At most this many detections per frame (largest first); the rest are counted as dropped.
  int max_detections = 64;
};

// Throws io::ConfigError "file:line: key: what is wrong" (unknown keys included).
NetInspectorParams parse_net_inspector_params(const io::YamlNode& node);
// Loads a file holding an `inspector:` section (config/inspect/default.yaml).
NetInspectorParams load_net_inspector_params(const std::string& path);
// Throws std::invalid_argument naming the first inconsistent field.
void validate(const NetInspectorParams& params);

// What the onboard side may know about this image.
struct InspectHint {
  // Expected mesh pitch (twine centre to centre) in pixels, from the camera-to-net range and the
  // net's mesh size; 0 = unknown (the inspector measures it).
  double mesh_pitch_px = 0.0;
  // Image regions to leave out (closed polygons, px), e.g. the tags found in this frame.
  std::vector<std::vector<Eigen::Vector2d>> masked_px;
};

struct InspectStats {
  std::int64_t frames = 0;             // inspect() calls
  std::int64_t frames_rejected = 0;    // empty, wrong size or all one value
  std::int64_t frames_resolved = 0;    // net_resolved
  std::int64_t detections_dropped = 0; // beyond max_detections
  std::int64_t candidates_unconfirmed = 0;  // torn-twine / hole candidates the confirmation rejected
  std::array<std::int64_t, 3> detections_by_kind{};  // indexed by NetDamageKind
};

class NetInspector {
 public:
  // Throws std::invalid_argument for invalid params.
  explicit NetInspector(const NetInspectorParams& params);
  ~NetInspector();
  NetInspector(NetInspector&&) noexcept;
  NetInspector& operator=(NetInspector&&) noexcept;

  // A rejected image gives net_resolved = false, no detections and no fouling grid.
  FrameInspection inspect(const ImageU8& image, Time stamp, const InspectHint& hint = {});
  const InspectStats& stats() const { return stats_; }
  const NetInspectorParams& params() const { return params_; }

 private:
  struct Buffers;
  NetInspectorParams params_;
  InspectStats stats_;
  std::unique_ptr<Buffers> buf_;
};

}  // namespace netpen::inspect
