#include "netpen/findings/params.hpp"

#include <limits>

#include "netpen/io/yaml_node.hpp"

namespace netpen::findings {
namespace {

using io::Range;

constexpr double kInf = std::numeric_limits<double>::infinity();

PlacementParams parse_placement(const io::YamlNode& n) {
  const PlacementParams d;
  PlacementParams p;
  p.pixel_sigma_px = n.get_double("pixel_sigma_px", d.pixel_sigma_px, Range::positive());
  p.max_range_m = n.get_double("max_range_m", d.max_range_m, Range::positive());
  p.min_cos_incidence = n.get_double("min_cos_incidence", d.min_cos_incidence, Range{0.0, 1.0, true, false});
  p.jacobian_step_rad = n.get_double("jacobian_step_rad", d.jacobian_step_rad, Range{0.0, 0.1, true, false});
  p.jacobian_step_m = n.get_double("jacobian_step_m", d.jacobian_step_m, Range{0.0, 0.1, true, false});
  p.jacobian_step_px = n.get_double("jacobian_step_px", d.jacobian_step_px, Range{0.0, 10.0, true, false});
  n.expect_done();
  return p;
}

MergingParams parse_merging(const io::YamlNode& n) {
  const MergingParams d;
  MergingParams p;
  p.gate_mahalanobis = n.get_double("gate_mahalanobis", d.gate_mahalanobis, Range::positive());
  p.gate_min_sigma_m = n.get_double("gate_min_sigma_m", d.gate_min_sigma_m, Range::non_negative());
  p.confirm_sightings = n.get_int("confirm_sightings", d.confirm_sightings, Range{1.0, 1000.0});
  p.confirm_window_s = n.get_double("confirm_window_s", d.confirm_window_s, Range::positive());
  p.confirm_min_detection_rate =
      n.get_double("confirm_min_detection_rate", d.confirm_min_detection_rate, Range{0.0, 1.0});
  p.look_margin_px = n.get_double("look_margin_px", d.look_margin_px, Range{0.0, 4096.0});
  p.retract_below_rate = n.get_double("retract_below_rate", d.retract_below_rate, Range{0.0, 1.0});
  p.retract_min_looks = n.get_int("retract_min_looks", d.retract_min_looks, Range{1.0, 1e6});
  if (p.retract_below_rate > 0.0 && p.confirm_min_detection_rate > 0.0 && p.retract_below_rate > p.confirm_min_detection_rate)
    n.fail("retract_below_rate", "must not exceed confirm_min_detection_rate (" +
                                     std::to_string(p.confirm_min_detection_rate) + ")");
  p.candidate_timeout_s = n.get_double("candidate_timeout_s", d.candidate_timeout_s, Range::positive());
  p.crop_margin = n.get_double("crop_margin", d.crop_margin, Range{0.0, 10.0});
  p.crop_min_side_px = n.get_int("crop_min_side_px", d.crop_min_side_px, Range{1.0, 4096.0});
  p.crop_max_side_px = n.get_int("crop_max_side_px", d.crop_max_side_px, Range{8.0, 4096.0});
  if (p.crop_min_side_px > p.crop_max_side_px)
    n.fail("crop_min_side_px", "must not exceed crop_max_side_px (" + std::to_string(p.crop_max_side_px) + ")");
  n.expect_done();
  return p;
}

CoverageParams parse_coverage(const io::YamlNode& n) {
  const CoverageParams d;
  CoverageParams p;
  p.cell_size_m = n.get_double("cell_size_m", d.cell_size_m, Range{0.01, 10.0});
  p.footprint_cols = n.get_int("footprint_cols", d.footprint_cols, Range{2.0, 200.0});
  p.footprint_rows = n.get_int("footprint_rows", d.footprint_rows, Range{2.0, 200.0});
  p.pixels_per_mesh = n.get_double("pixels_per_mesh", d.pixels_per_mesh, Range{0.0, 1000.0, true, false});
  p.resolve_threshold_m = n.get_double("resolve_threshold_m", d.resolve_threshold_m, Range::positive());
  p.max_range_m = n.get_double("max_range_m", d.max_range_m, Range::positive());
  p.band_margin_m = n.get_double("band_margin_m", d.band_margin_m, Range{0.0, kInf});
  p.require_net_resolved = n.get_bool("require_net_resolved", d.require_net_resolved);
  p.revisit_standoff_m = n.get_double("revisit_standoff_m", d.revisit_standoff_m, Range::positive());
  n.expect_done();
  return p;
}

}  // namespace

FindingsParams parse_findings_params(const io::YamlNode& node) {
  FindingsParams p;
  if (!node.is_map()) node.fail("expected a map with placement, merging and coverage");
  if (auto n = node.find("placement")) p.placement = parse_placement(*n);
  if (auto n = node.find("merging")) p.merging = parse_merging(*n);
  if (auto n = node.find("coverage")) p.coverage = parse_coverage(*n);
  node.expect_done();
  return p;
}

FindingsParams load_findings_params(const std::filesystem::path& path) {
  return parse_findings_params(io::YamlNode::load_file(path));
}

}  // namespace netpen::findings
