// Degradation sweep of the camera simulation + AprilTag front end: distance (0.3-4 m), view angle and
// turbidity. For each cell, `frames` renders with different noise seeds and a small pose jitter;
// reports the detection rate of the tag and the error of its IPPE pose (vision::estimate_tag_pose,
// accepted poses only) against the truth. Writes the table between the sweep markers of
// docs/camera-sim.md and the plot docs/img/vision_sweep.png.
//   sweep_vision [--frames N] [--docs DIR]   (DIR defaults to the source tree's docs/)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "netpen/core/angles.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/plot.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/vision/tag_detector.hpp"
#include "netpen/vision/tag_pose.hpp"

namespace {

using namespace netpen;
using namespace netpen::sim;

struct Water {
  const char* name;
  WaterType type;
};

// The realistic sensor/optics of every cell; only the water changes between rows.
CameraSimParams params_for(WaterType type) {
  CameraSimParams p;
  p.water_type = type;
  p.attenuation_per_m = attenuation_for_water_type(type);
  p.backscatter = type == WaterType::kClear ? 0.0 : 0.35;
  p.ambient = 0.6;
  // Lamps stay below saturation at 0.3 m (with no auto-exposure, a brighter lamp clips the white
  // border and pulls the corners inward by up to ~1 px: real, but not what this sweep is about).
  p.lamp_power = 0.2;
  p.lamp_min_range_m = 0.5;
  p.lamp_beam_sigma_deg = 35;
  p.white_level_dn = 180;
  p.defocus_sigma_px = 0.5;
  p.forward_scatter_sigma_px = 2.0;
  p.forward_scatter_per_m = 0.25 * p.attenuation_per_m;
  p.exposure_s = 0.01;
  p.vignetting_exponent = 2.0;
  p.gain_e_per_dn = 4.0;
  p.read_noise_dn = 1.5;
  return p;
}

struct Cell {
  double detection_rate = 0;
  double median_pos_err_m = NAN;
  double median_rot_err_deg = NAN;
  int poses = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string fmt(double v, const char* f) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 12;
  std::filesystem::path docs = std::filesystem::path(NETPEN_CONFIG_DIR).parent_path() / "docs";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) {
      frames = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--docs") && i + 1 < argc) {
      docs = argv[++i];
    } else {
      std::fprintf(stderr, "usage: sweep_vision [--frames N] [--docs DIR]\n");
      return 2;
    }
  }
  cv::setNumThreads(1);
  const std::vector<Water> waters{{"clear", WaterType::kClear},
                                  {"coastal (c=0.3/m)", WaterType::kCoastal},
                                  {"harbour (c=0.8/m)", WaterType::kHarbour},
                                  {"turbid (c=2.0/m)", WaterType::kTurbid}};
  const std::vector<double> distances{0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0};
  const std::vector<double> angles_deg{0.0, 30.0, 60.0};
  const double tag_size = 0.1;

  // One tag on the north wall of the example tank, far enough from the walls for 4 m views.
  WorldSpec world = camera_test::example_world(tag_size, false);
  world.tank = TankSpec{6.0, 8.0, 3.0};
  world.seabed_depth_m = 3.0;
  world.tags.resize(1);
  world.tags[0].X_WT = camera_test::north_wall_tag(6.0, 4.0, 1.5);
  const Eigen::Vector3d c = world.tags[0].X_WT.translation();
  vision::CameraModel cam = camera_test::example_camera(true);
  try {
    cam = vision::load_camera_file(std::filesystem::path(NETPEN_CONFIG_DIR) / "cameras" / "sim-640x480.yaml");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sweep_vision: using the built-in camera (%s)\n", e.what());
  }
  const vision::TagDetector detector;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();

  std::vector<std::vector<std::vector<Cell>>> cells(waters.size(),
                                                    std::vector<std::vector<Cell>>(distances.size(),
                                                                                   std::vector<Cell>(angles_deg.size())));
  for (std::size_t wi = 0; wi < waters.size(); ++wi) {
    CameraSimParams p = params_for(waters[wi].type);
    p.seed = static_cast<int>(wi) + 1;
    const CameraRenderer renderer(world, cam, p);
    std::mt19937_64 jitter(1234 + wi);
    std::normal_distribution<double> n01(0.0, 1.0);
    for (std::size_t di = 0; di < distances.size(); ++di) {
      for (std::size_t ai = 0; ai < angles_deg.size(); ++ai) {
        int detected = 0;
        std::vector<double> pos_err, rot_err;
        for (int f = 0; f < frames; ++f) {
          const double a = deg_to_rad(angles_deg[ai] + 2.0 * n01(jitter));
          const double d = distances[di] * (1.0 + 0.02 * n01(jitter));
          const Eigen::Vector3d eye = c + d * Eigen::Vector3d(-std::cos(a), std::sin(a), 0.0);
          // Aim near the tag, not exactly at it, so the tag is not always at the principal point.
          const Eigen::Vector3d aim = c + 0.15 * d * Eigen::Vector3d(0.0, n01(jitter), 0.5 * n01(jitter));
          const Pose3 X_WC = camera_test::look_at(eye, aim);
          const ImageU8 img = renderer.render(X_WC, Eigen::Vector3d(0.05, 0.0, 0.0), zero, p.frame_seed(f));
          const auto obs = detector.detect(img, &cam);
          const auto it = std::find_if(obs.begin(), obs.end(), [](const TagObservation& o) { return o.id == 0; });
          if (it == obs.end()) continue;
          ++detected;
          const auto pose = vision::estimate_tag_pose(*it, tag_size, cam);
          if (!pose.accepted) continue;
          const Pose3 X_CT_true = X_WC.inverse() * world.tags[0].X_WT;
          pos_err.push_back((pose.X_CT().translation() - X_CT_true.translation()).norm());
          rot_err.push_back(
              rad_to_deg(Eigen::AngleAxisd(pose.X_CT().linear().transpose() * X_CT_true.linear()).angle()));
        }
        Cell& cell = cells[wi][di][ai];
        cell.detection_rate = static_cast<double>(detected) / frames;
        cell.median_pos_err_m = median(pos_err);
        cell.median_rot_err_deg = median(rot_err);
        cell.poses = static_cast<int>(pos_err.size());
      }
    }
    std::fprintf(stderr, "sweep_vision: %s done\n", waters[wi].name);
  }

  // Markdown table.
  std::ostringstream md;
  md << "<!-- sweep:begin (generated by bench/sweep_vision; do not edit by hand) -->\n";
  md << "Tag 0.1 m (tag36h11), camera `config/cameras/sim-640x480.yaml`, default detector (decimate 2), "
     << frames << " frames per cell (noise seed and a small pose jitter vary). Each cell: detection rate / "
     << "median position error of the accepted IPPE pose (mm) / median rotation error (deg); `-` = no accepted "
        "pose.\n\n";
  md << "| water | distance (m) |";
  for (double a : angles_deg) md << " " << a << " deg |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < angles_deg.size(); ++i) md << "---|";
  md << "\n";
  for (std::size_t wi = 0; wi < waters.size(); ++wi) {
    for (std::size_t di = 0; di < distances.size(); ++di) {
      md << "| " << waters[wi].name << " | " << distances[di] << " |";
      for (std::size_t ai = 0; ai < angles_deg.size(); ++ai) {
        const Cell& c = cells[wi][di][ai];
        md << " " << fmt(100.0 * c.detection_rate, "%.0f%%") << " / " << fmt(1000.0 * c.median_pos_err_m, "%.1f")
           << " / " << fmt(c.median_rot_err_deg, "%.1f") << " |";
      }
      md << "\n";
    }
  }
  md << "\n![vision sweep](img/vision_sweep.png)\n<!-- sweep:end -->\n";
  std::printf("%s", md.str().c_str());

  // Plots: detection rate and position error against distance, per water, at each angle.
  io::Plot rate, err;
  rate.title = "Detection rate (solid 0 deg, dashed 60 deg)";
  rate.xlabel = "distance (m)";
  rate.ylabel = "detection rate";
  rate.extra_commands = {"set yrange [0:1.05]", "set key outside right"};
  err.title = "Median position error of accepted poses, 0 deg";
  err.xlabel = "distance (m)";
  err.ylabel = "error (mm)";
  err.extra_commands = {"set logscale y", "set yrange [0.05:50]", "set key outside right"};
  for (std::size_t wi = 0; wi < waters.size(); ++wi) {
    for (std::size_t ai : {std::size_t{0}, angles_deg.size() - 1}) {
      io::PlotSeries s;
      s.title = std::string(waters[wi].name) + (ai == 0 ? "" : ", 60 deg");
      s.style = std::string("linespoints lw 2 lc ") + std::to_string(wi + 1) + (ai == 0 ? " dt 1" : " dt 2");
      for (std::size_t di = 0; di < distances.size(); ++di) s.rows.push_back({distances[di], cells[wi][di][ai].detection_rate});
      rate.series.push_back(s);
    }
    io::PlotSeries e;
    e.title = waters[wi].name;
    e.style = std::string("linespoints lw 2 lc ") + std::to_string(wi + 1);
    for (std::size_t di = 0; di < distances.size(); ++di) {
      if (std::isfinite(cells[wi][di][0].median_pos_err_m))
        e.rows.push_back({distances[di], 1000.0 * cells[wi][di][0].median_pos_err_m});
    }
    if (!e.rows.empty()) err.series.push_back(e);
  }
  std::filesystem::create_directories(docs / "img");
  std::string plot_error;
  if (!io::render_stacked_plots({rate, err}, docs / "img" / "vision_sweep.png", 1000, 900, &plot_error)) {
    std::fprintf(stderr, "sweep_vision: plot failed: %s\n", plot_error.c_str());
  }

  // Splice the table into docs/camera-sim.md between the markers (or append it).
  const std::filesystem::path doc_path = docs / "camera-sim.md";
  std::string doc;
  if (std::filesystem::exists(doc_path)) doc = io::read_file(doc_path);
  const auto b = doc.find("<!-- sweep:begin");
  const auto e = doc.find("<!-- sweep:end -->");
  if (b != std::string::npos && e != std::string::npos && e > b) {
    std::size_t rest = e + std::strlen("<!-- sweep:end -->");
    if (rest < doc.size() && doc[rest] == '\n') ++rest;
    doc = doc.substr(0, b) + md.str() + doc.substr(rest);
  } else {
    doc += "\n## Degradation sweep\n\n" + md.str();
  }
  io::write_file_atomic(doc_path, doc);
  std::fprintf(stderr, "sweep_vision: wrote %s and %s\n", doc_path.c_str(), (docs / "img" / "vision_sweep.png").c_str());
  return 0;
}
