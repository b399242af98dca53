#include "netpen/findings/output.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "netpen/io/atomic_file.hpp"

namespace netpen::findings {
namespace {

using nlohmann::json;

// Metres to 0.1 mm: enough for a farm's systems, short in the file.
double r4(double v) { return std::round(v * 1e4) / 1e4; }

json finding_json(const Finding& f, const std::string& crop) {
  json j;
  j["id"] = f.id;
  j["kind"] = to_string(f.kind);
  j["panel"] = f.panel;
  j["arc_m"] = r4(f.arc_m);
  j["depth_m"] = r4(f.depth_m);
  j["sigma_arc_m"] = r4(std::sqrt(std::max(0.0, f.covariance(0, 0))));
  j["sigma_depth_m"] = r4(std::sqrt(std::max(0.0, f.covariance(1, 1))));
  j["cov_arc_depth_m2"] = std::round(f.covariance(0, 1) * 1e8) / 1e8;
  j["size_m"] = r4(f.size_m);
  j["size_max_m"] = r4(f.size_max_m);
  j["area_m2"] = std::round(f.area_m2 * 1e6) / 1e6;
  j["sightings"] = f.sightings;
  j["detections"] = f.detections;
  j["looks"] = f.looks;
  j["first_seen_s"] = r4(to_seconds(f.first_seen));
  j["last_seen_s"] = r4(to_seconds(f.last_seen));
  j["confirmed_s"] = r4(to_seconds(f.confirmed_at));
  j["best_score"] = r4(f.best_score);
  j["min_range_m"] = r4(f.min_range_m);
  j["crop"] = crop.empty() ? json(nullptr) : json(crop);
  return j;
}

}  // namespace

std::string crop_file_name(const Finding& f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "crops/finding-%03d.png", f.id);
  return buf;
}

json findings_json(const FindingMapper& mapper, const std::vector<std::string>& crop_files) {
  json j;
  j["frame"] = "net";  // arc length from the believed net's vertex 0, depth = W z (docs/inspection.md)
  j["perimeter_m"] = r4(mapper.net().perimeter_m());
  j["panels"] = mapper.net().panel_count();
  json polygon = json::array();  // the believed net's polygon in W (NED x, y), vertex 0 first
  for (const Eigen::Vector2d& v : mapper.net().polygon()) polygon.push_back({r4(v.x()), r4(v.y())});
  j["net_polygon_W_m"] = polygon;
  json starts = json::array();
  for (std::size_t i = 0; i < mapper.net().panel_count(); ++i) starts.push_back(r4(mapper.net().panel_start_arc_m(i)));
  j["panel_start_arc_m"] = starts;
  j["top_depth_m"] = mapper.net().top_depth_m();
  j["bottom_depth_m"] = mapper.net().bottom_depth_m();
  json list = json::array();
  std::size_t k = 0;
  int pending = 0;
  for (const Finding& f : mapper.findings()) {
    if (!f.confirmed) {
      ++pending;
      continue;
    }
    list.push_back(finding_json(f, k < crop_files.size() ? crop_files[k] : std::string()));
    ++k;
  }
  j["findings"] = list;
  j["candidates_pending"] = pending;
  json fouling = json::array();
  for (std::size_t i = 0; i < mapper.fouling().size(); ++i) {
    const PanelFouling& p = mapper.fouling()[i];
    fouling.push_back({{"panel", i},
                       {"fraction", p.observed_m2 > 0.0 ? json(r4(p.mean_fraction())) : json(nullptr)},
                       {"observed_m2", r4(p.observed_m2)},
                       {"cells", p.cells}});
  }
  j["fouling_per_panel"] = fouling;
  const MapperCounters& c = mapper.counters();
  j["counters"] = {{"frames", c.frames},
                   {"frames_without_pose", c.frames_without_pose},
                   {"frames_not_resolved", c.frames_not_resolved},
                   {"detections", c.detections},
                   {"placed", c.placed},
                   {"not_placed_no_hit", c.not_placed_no_hit},
                   {"not_placed_too_far", c.not_placed_too_far},
                   {"not_placed_grazing", c.not_placed_grazing},
                   {"not_placed_bad_input", c.not_placed_bad_input},
                   {"merged", c.merged},
                   {"candidates_created", c.candidates_created},
                   {"candidates_expired", c.candidates_expired},
                   {"confirmed", c.confirmed},
                   {"confirm_held_by_rate", c.confirm_held_by_rate},
                   {"retracted", c.retracted}};
  return j;
}

json coverage_json(const CoverageMap& cov) {
  json j;
  j["frame"] = "net";
  j["arc_cells"] = cov.arc_cells();
  j["depth_cells"] = cov.depth_cells();
  j["cell_arc_m"] = cov.cell_arc_m();
  j["cell_depth_m"] = cov.cell_depth_m();
  j["perimeter_m"] = cov.net().perimeter_m();
  j["top_depth_m"] = cov.net().top_depth_m();
  j["bottom_depth_m"] = cov.net().bottom_depth_m();
  j["band"] = {{"top_m", cov.band_top_m()}, {"bottom_m", cov.band_bottom_m()}};
  j["resolve_threshold_m"] = cov.params().resolve_threshold_m;
  j["frames"] = cov.frames();
  j["band_cells"] = cov.band_cells();
  j["band_cells_seen"] = cov.band_cells_seen();
  j["band_seen_fraction"] = cov.band_seen_fraction();
  json rows = json::array();  // finest resolvable mesh per cell (m), null = never covered; rows = depth
  for (int r = 0; r < cov.depth_cells(); ++r) {
    json row = json::array();
    for (int c = 0; c < cov.arc_cells(); ++c) {
      const double v = cov.finest_m(r, c);
      row.push_back(std::isfinite(v) ? json(std::round(v * 1e5) / 1e5) : json(nullptr));
    }
    rows.push_back(row);
  }
  j["finest_resolvable_m"] = rows;
  const auto gaps = cov.gaps();
  json g = json::array();
  for (const CoverageGap& gap : gaps)
    g.push_back({{"cells", gap.cells},
                 {"arc_start_m", r4(gap.arc_start_m)},
                 {"arc_length_m", r4(gap.arc_length_m)},
                 {"depth_min_m", r4(gap.depth_min_m)},
                 {"depth_max_m", r4(gap.depth_max_m)},
                 {"area_m2", r4(gap.area_m2)},
                 {"panels", gap.panels}});
  j["gaps"] = g;
  json w = json::array();
  for (const RevisitWaypoint& wp : cov.revisit_waypoints(gaps))
    w.push_back({{"gap", wp.gap},
                 {"arc_m", r4(wp.arc_m)},
                 {"depth_m", r4(wp.depth_m)},
                 {"p_W_m", {r4(wp.p_W_m.x()), r4(wp.p_W_m.y()), r4(wp.p_W_m.z())}},
                 {"yaw_rad", r4(wp.yaw_rad)}});
  j["revisit_waypoints"] = w;
  return j;
}

json findings_geojson(const FindingMapper& mapper) {
  json fc;
  fc["type"] = "FeatureCollection";
  // Not WGS84: a local, projected net-frame CRS, x = arc length (m) from vertex 0, y = depth (m, down).
  fc["crs"] = {{"type", "name"}, {"properties", {{"name", "netpen:net-frame"}, {"x", "arc_m"}, {"y", "depth_m"}}}};
  json features = json::array();
  for (const Finding& f : mapper.findings()) {
    if (!f.confirmed) continue;
    json props = finding_json(f, "");
    props.erase("crop");
    features.push_back({{"type", "Feature"},
                        {"id", f.id},
                        {"geometry", {{"type", "Point"}, {"coordinates", {r4(f.arc_m), r4(f.depth_m)}}}},
                        {"properties", props}});
  }
  fc["features"] = features;
  return fc;
}

json inspection_summary_json(const FindingMapper& mapper) {
  json j;
  int by_kind[3] = {0, 0, 0};
  int n = 0;
  for (const Finding& f : mapper.findings())
    if (f.confirmed) {
      ++n;
      ++by_kind[static_cast<int>(f.kind)];
    }
  j["findings"] = n;
  j["findings_by_kind"] = {{"hole", by_kind[0]}, {"torn_twine", by_kind[1]}, {"fouling", by_kind[2]}};
  j["band_seen_fraction"] = mapper.coverage().band_seen_fraction();
  j["gaps"] = mapper.coverage().gaps().size();
  const MapperCounters& c = mapper.counters();
  j["frames"] = c.frames;
  j["detections"] = c.detections;
  j["placed"] = c.placed;
  j["candidates_expired"] = c.candidates_expired;
  j["confirm_held_by_rate"] = c.confirm_held_by_rate;
  j["retracted"] = c.retracted;
  return j;
}

void write_inspection_outputs(const std::filesystem::path& dir, const FindingMapper& mapper) {
  std::vector<std::string> crops;
  for (const Finding& f : mapper.findings()) {
    if (!f.confirmed) continue;
    if (f.crop.pixels.empty()) {
      crops.emplace_back();
      continue;
    }
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", f.crop.pixels, png))
      throw std::runtime_error((dir / crop_file_name(f)).string() + ": PNG encoding failed");
    std::filesystem::create_directories(dir / "crops");
    io::write_file_atomic(dir / crop_file_name(f), std::string(png.begin(), png.end()));
    crops.push_back(crop_file_name(f));
  }
  io::write_file_atomic(dir / "findings.json", findings_json(mapper, crops).dump(2) + "\n");
  io::write_file_atomic(dir / "coverage.json", coverage_json(mapper.coverage()).dump(1) + "\n");
  io::write_file_atomic(dir / "findings.geojson", findings_geojson(mapper).dump(2) + "\n");
}

}  // namespace netpen::findings
