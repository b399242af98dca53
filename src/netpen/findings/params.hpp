#pragma once
// Every tunable of findings:: (placement, merging, coverage, fouling), with its YAML parser.
// Defaults: config/inspect/findings.yaml; meaning of each key: docs/inspection.md.
#include <filesystem>

namespace netpen::io {
class YamlNode;
}

namespace netpen::findings {

struct PlacementParams {
  double pixel_sigma_px = 1.5;       // 1-sigma noise of a detection's centroid, each pixel axis
  double max_range_m = 6.0;          // hits farther along the ray are not placed (visibility)
  double min_cos_incidence = 0.25;   // grazing hits (cos of the angle to the panel normal below this) are not placed
  double jacobian_step_rad = 1e-4;   // central-difference step of the pose rotation
  double jacobian_step_m = 1e-3;     // central-difference step of the pose position
  double jacobian_step_px = 0.5;     // central-difference step of the pixel
};

struct MergingParams {
  double gate_mahalanobis = 3.0;     // a sighting joins a finding when sqrt(r' (P_f + P_s)^-1 r) is below this
  double gate_min_sigma_m = 0.05;    // floor on each axis' sigma in the gate (a fused finding never gates tighter)
  int confirm_sightings = 3;         // sightings (frames) needed to confirm a finding ...
  double confirm_window_s = 3.0;     // ... within this window
  // ... and in at least this fraction of the frames of that window that looked at it: frames whose
  // inspection resolved the net and in which the candidate's believed net position projects at least
  // look_margin_px (plus half its largest size seen, for a hole or a tear) inside the image, within
  // placement.max_range_m. Damage stays where it is on the
  // net; a detector's noise does not, so noise confirmed by chance at one place in 3 of 60 frames is
  // not a finding. 0 = count sightings only.
  double confirm_min_detection_rate = 0.5;
  double look_margin_px = 16.0;
  // A confirmed finding that has since been looked at at least retract_min_looks times and seen in
  // fewer than retract_below_rate of those looks is retracted (back to a candidate): damage stays.
  // 0 = never retract.
  double retract_below_rate = 0.2;
  int retract_min_looks = 40;
  double candidate_timeout_s = 5.0;  // an unconfirmed candidate not seen for this long is dropped
  double crop_margin = 0.5;          // crop = outline's bounding box grown by this fraction on each side
  int crop_min_side_px = 32;         // crops are at least this many pixels a side (clamped to the image)
  int crop_max_side_px = 160;        // larger crops are scaled down to this side
};

struct CoverageParams {
  double cell_size_m = 0.25;         // grid cell side, along the net and in depth
  int footprint_cols = 17;           // rays cast per frame: a grid of cols x rows pixels over the image
  int footprint_rows = 13;
  double pixels_per_mesh = 4.0;      // pixels across a mesh opening to resolve it
  double resolve_threshold_m = 0.0275; // a cell is seen when its finest resolvable mesh is at most this (m): the nets' mesh
  double max_range_m = 6.0;          // rays farther than this see nothing (visibility)
  double band_margin_m = 0.5;        // the planned band: the mission's depth layers, extended by this above and below
  bool require_net_resolved = true;  // only frames whose inspection resolved the net count
  double revisit_standoff_m = 1.0;   // second-pass waypoints: this far from the net, facing it
};

struct FindingsParams {
  PlacementParams placement;
  MergingParams merging;
  CoverageParams coverage;
};

// Strict: unknown keys, missing sections, NaN or out-of-range values are io::ConfigError
// "file:line: key: what is wrong". Every key is optional (the defaults above).
FindingsParams parse_findings_params(const io::YamlNode& node);
FindingsParams load_findings_params(const std::filesystem::path& path);

}  // namespace netpen::findings
