// The parameter file (strict, file:line: key) and the output documents (fields, net-frame GeoJSON).
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common.hpp"
#include "netpen/findings/output.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::findings {
namespace {

TEST(FindingsParams, TheDefaultsFileHoldsTheDefaults) {
  const FindingsParams p = load_findings_params(std::filesystem::path(NETPEN_CONFIG_DIR) / "inspect/findings.yaml");
  const FindingsParams d;
  EXPECT_EQ(p.placement.pixel_sigma_px, d.placement.pixel_sigma_px);
  EXPECT_EQ(p.placement.max_range_m, d.placement.max_range_m);
  EXPECT_EQ(p.merging.gate_mahalanobis, d.merging.gate_mahalanobis);
  EXPECT_EQ(p.merging.confirm_sightings, d.merging.confirm_sightings);
  EXPECT_EQ(p.merging.confirm_window_s, d.merging.confirm_window_s);
  EXPECT_EQ(p.merging.candidate_timeout_s, d.merging.candidate_timeout_s);
  EXPECT_EQ(p.coverage.cell_size_m, d.coverage.cell_size_m);
  EXPECT_EQ(p.coverage.pixels_per_mesh, d.coverage.pixels_per_mesh);
  EXPECT_EQ(p.coverage.resolve_threshold_m, d.coverage.resolve_threshold_m);
  EXPECT_EQ(p.coverage.band_margin_m, d.coverage.band_margin_m);
}

void expect_error(const std::string& text, const std::string& needle) {
  try {
    parse_findings_params(io::YamlNode::parse_string(text, "f.yaml"));
    ADD_FAILURE() << "accepted: " << text;
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(FindingsParams, BadValuesNameFileLineAndKey) {
  expect_error("merging:\n  confirm_sightings: 0\n", "f.yaml:2: merging.confirm_sightings");
  expect_error("coverage:\n  cell_size_m: .nan\n", "f.yaml:2: coverage.cell_size_m");
  expect_error("coverage:\n  cel_size_m: 0.2\n", "coverage.cel_size_m");
  expect_error("placment: {}\n", "placment");
  expect_error("merging:\n  crop_min_side_px: 200\n  crop_max_side_px: 100\n", "merging.crop_min_side_px");
}

TEST(FindingsOutput, DocumentsCarryEveryConfirmedFinding) {
  const NetFrame net = test::square_net();
  const auto cam = test::pinhole();
  FindingsParams params;
  params.merging.confirm_sightings = 2;
  FindingMapper m(params, cam, net, 2.0, 4.0);
  const Pose3 X = test::facing_panel0(5.0, 1.5, 3.0);
  CameraPoseEstimate pose;
  pose.X_WC = X;
  pose.covariance = Matrix6d::Identity() * 1e-4;
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(128));
  for (int k = 0; k < 3; ++k) {
    inspect::FrameInspection in;
    in.stamp = k * 100'000'000;
    in.net_resolved = true;
    inspect::ImageDetection d;
    d.centroid_px = test::pixel_of(cam, X, net.point_W_m(5.3, 3.1));
    d.score = 0.7;
    in.detections.push_back(d);
    in.fouling_rows = 1;
    in.fouling_cols = 1;
    in.fouling_fraction = {0.25f};
    m.add_frame(in, pose, image);
  }
  const auto j = findings_json(m, {"crops/finding-001.png"});
  ASSERT_EQ(j["findings"].size(), 1u);
  const auto& f = j["findings"][0];
  EXPECT_EQ(f["id"], 1);
  EXPECT_EQ(f["kind"], "hole");
  EXPECT_EQ(f["panel"], 0);
  EXPECT_NEAR(f["arc_m"].get<double>(), 5.3, 1e-4);
  EXPECT_NEAR(f["depth_m"].get<double>(), 3.1, 1e-4);
  EXPECT_EQ(f["sightings"], 3);
  EXPECT_EQ(f["crop"], "crops/finding-001.png");
  EXPECT_NEAR(f["last_seen_s"].get<double>(), 0.2, 1e-9);
  EXPECT_NEAR(j["fouling_per_panel"][0]["fraction"].get<double>(), 0.25, 1e-4);
  EXPECT_TRUE(j["fouling_per_panel"][1]["fraction"].is_null());
  const auto g = findings_geojson(m);
  EXPECT_EQ(g["type"], "FeatureCollection");
  EXPECT_EQ(g["features"][0]["geometry"]["coordinates"][0], f["arc_m"]);
  EXPECT_EQ(g["features"][0]["geometry"]["coordinates"][1], f["depth_m"]);
  const auto c = coverage_json(m.coverage());
  EXPECT_EQ(c["finest_resolvable_m"].size(), static_cast<std::size_t>(m.coverage().depth_cells()));
  EXPECT_EQ(c["band_seen_fraction"].get<double>(), m.coverage().band_seen_fraction());

  const auto dir = std::filesystem::temp_directory_path() / ("findings_out_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_inspection_outputs(dir, m);
  EXPECT_TRUE(std::filesystem::exists(dir / "crops/finding-001.png"));
  const auto back = nlohmann::json::parse(io::read_file(dir / "findings.json"));
  EXPECT_EQ(back["findings"][0]["crop"], "crops/finding-001.png");
  EXPECT_TRUE(std::filesystem::exists(dir / "coverage.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "findings.geojson"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace netpen::findings
