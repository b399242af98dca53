#pragma once
// Per-image evaluation of inspect::NetInspector on frames from the camera renderer (truth side):
// views of damaged net at a given range, straight on, in a world file's water; the truth damage
// projected into each image through the TRUE camera (the renderer's model and pose); recall by
// damage size and false detections per image. Used by test_inspect_renders.cpp (assertions) and
// printed as the figure in docs/inspection.md ("Detection on images").
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include "netpen/core/net_frame.hpp"
#include "netpen/core/polygon.hpp"
#include "netpen/inspect/net_inspector.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sim_world.hpp"

namespace netpen::inspect::testing {

struct EvalCase {
  std::string world = "sea-cage";  // config/worlds/NAME.yaml: camera, camera_sim (water), net
  double range_m = 2.0;
  double size_m = 0.1;             // one hole of this size at the image centre (0 = no damage)
  NetDamageKind kind = NetDamageKind::kHole;
  int views = 10;                  // views along the net (each its own arc, depth and frame seed)
  std::string water;               // "" = the world's; else clear | coastal | harbour
  std::string dump_dir;            // write the frames as PNG when non-empty
  bool mask_tags = true;           // the tags' true outlines as InspectHint::masked_px (what the
                                   // onboard tag detector would give)
};

struct EvalResult {
  int views = 0, resolved = 0, found = 0, false_detections = 0, kind_right = 0;
  double worst_ms = 0;
};

inline Pose3 eval_look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return make_pose(R, eye);
}


inline EvalResult run_eval(const EvalCase& c, const NetInspectorParams& params = {}) {
  sim::SimWorld sw = sim::load_sim_world(c.world);
  sim::CameraSimParams cp = sw.camera_sim;
  if (c.water == "clear") {
    cp.water_type = sim::WaterType::kClear;
    cp.attenuation_per_m = sim::attenuation_for_water_type(cp.water_type);
  } else if (c.water == "coastal") {
    cp.water_type = sim::WaterType::kCoastal;
    cp.attenuation_per_m = sim::attenuation_for_water_type(cp.water_type);
    cp.backscatter = 0.08;
  } else if (c.water == "harbour") {
    cp.water_type = sim::WaterType::kHarbour;
    cp.attenuation_per_m = sim::attenuation_for_water_type(cp.water_type);
    cp.backscatter = 0.15;
  }
  const NetFrame frame(sw.world.net.polygon_W_m, sw.world.net.top_depth_m, sw.world.net.bottom_depth_m);
  const vision::CameraModel& cam = sw.cameras.front();
  EvalResult out;
  NetInspector insp(params);
  const double net_h = frame.bottom_depth_m() - frame.top_depth_m();
  for (int v = 0; v < c.views; ++v) {
    // Views spread along the net; centred on a panel's middle third, at mid-depth of the net's
    // band (the tank) or between 1.5 and 8 m (the sea cage), away from the tag rows where possible.
    const std::size_t panel = static_cast<std::size_t>(v) % frame.panel_count();
    const double along = frame.panel_length_m(panel) * (0.4 + 0.2 * ((v * 7) % 10) / 10.0);
    const double arc = frame.panel_start_arc_m(panel) + along;
    const double depth = net_h < 3.0 ? frame.top_depth_m() + 0.5 * net_h : 3.0 + 0.45 * (v % 10);
    sim::WorldSpec world = sw.world;
    world.net_damage.clear();
    if (c.size_m > 0.0) {
      sim::NetDamage d;
      d.id = 1;
      d.kind = c.kind;
      d.arc_m = arc;
      d.depth_m = depth;
      d.size_m = c.size_m;
      d.angle_rad = 0.3 * v;
      d.density = c.kind == NetDamageKind::kFouling ? 0.8 : 1.0;
      world.net_damage.push_back(d);
    }
    const sim::CameraRenderer renderer(world, cam, cp);
    const Eigen::Vector3d p = frame.point_W_m(arc, depth);
    const Eigen::Vector2d nrm = frame.inward_normal(panel);
    const Eigen::Vector3d eye = p + c.range_m * Eigen::Vector3d(nrm.x(), nrm.y(), 0.0);
    // A few degrees off head-on, as a vehicle holds station.
    const Eigen::Vector3d target = p + Eigen::Vector3d(0.05 * c.range_m * std::sin(v), 0.0, 0.03 * c.range_m);
    const Pose3 X_WC = eval_look_at(eye, target);
    const ImageU8 im = renderer.render(X_WC, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), cp.frame_seed(v));
    InspectHint hint;
    hint.mesh_pitch_px = cam.intrinsics().fx * sw.world.net_appearance.mesh_size_m / c.range_m;
    const Pose3 X_CW = X_WC.inverse();
    if (c.mask_tags) {
      for (const auto& t : sw.world.tags) {
        std::vector<Eigen::Vector2d> poly;
        const double h = 0.5 * t.size_m * 1.25 + 0.01;  // the printed border and a margin
        for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
          Eigen::Vector2d px;
          if (cam.project(X_CW * (t.X_WT * Eigen::Vector3d(a * h, b * h, 0.0)), &px)) poly.push_back(px);
        }
        if (poly.size() == 4) hint.masked_px.push_back(poly);
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    const FrameInspection f = insp.inspect(im, v, hint);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    out.worst_ms = std::max(out.worst_ms, ms);
    ++out.views;
    out.resolved += f.net_resolved ? 1 : 0;
    // Truth outline in the image: the damage's disc (radius size / 2 + half a mesh) through the true camera.
    std::vector<Eigen::Vector2d> truth;
    if (c.size_m > 0.0) {
      const Eigen::Vector2d tan = frame.tangent(panel);
      const double r = 0.5 * c.size_m + 0.5 * sw.world.net_appearance.mesh_size_m;
      for (int k = 0; k < 24; ++k) {
        const double a = 2.0 * M_PI * k / 24;
        const Eigen::Vector3d q = p + r * std::cos(a) * Eigen::Vector3d(tan.x(), tan.y(), 0.0) +
                                  r * std::sin(a) * Eigen::Vector3d::UnitZ();
        Eigen::Vector2d px;
        if (cam.project(X_CW * q, &px)) truth.push_back(px);
      }
    }
    Eigen::Vector2d truth_centre = Eigen::Vector2d::Zero();
    for (const auto& q : truth) truth_centre += q;
    if (!truth.empty()) truth_centre /= static_cast<double>(truth.size());
    // A detection is on the truth when its centroid lies in the truth's outline or the truth's
    // centre lies in the detection's outline; any other detection is false.
    bool hit = false;
    for (const auto& d : f.detections) {
      const bool on_truth = truth.size() >= 3 && (point_in_polygon(truth, d.centroid_px) ||
                                                  (d.outline_px.size() >= 3 && point_in_polygon(d.outline_px, truth_centre)));
      if (on_truth) {
        if (!hit && d.kind == c.kind) ++out.kind_right;
        hit = true;
      } else {
        ++out.false_detections;
      }
    }
    out.found += hit ? 1 : 0;
    if (!c.dump_dir.empty()) {
      char name[256];
      std::snprintf(name, sizeof name, "%s/%s_%s_r%.1f_s%.3f_v%d.png", c.dump_dir.c_str(), c.world.c_str(),
                    c.water.empty() ? "own" : c.water.c_str(), c.range_m, c.size_m, v);
      cv::imwrite(name, sim::to_mat(im));
    }
  }
  return out;
}

}  // namespace netpen::inspect::testing
