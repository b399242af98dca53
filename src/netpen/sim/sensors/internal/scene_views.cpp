#include "netpen/sim/sensors/internal/scene_views.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <utility>

#include "netpen/core/tag_geometry.hpp"
#include "netpen/sim/sensors/internal/net_damage_kernel.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

namespace netpen::sim::internal {
namespace {

struct Family {
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

Family family_functions(const std::string& name) {
  if (name == "tag36h11") return {tag36h11_create, tag36h11_destroy};
  if (name == "tag25h9") return {tag25h9_create, tag25h9_destroy};
  if (name == "tag16h5") return {tag16h5_create, tag16h5_destroy};
  if (name == "tagStandard41h12") return {tagStandard41h12_create, tagStandard41h12_destroy};
  if (name == "tagStandard52h13") return {tagStandard52h13_create, tagStandard52h13_destroy};
  if (name == "tagCircle21h7") return {tagCircle21h7_create, tagCircle21h7_destroy};
  if (name == "tagCircle49h12") return {tagCircle49h12_create, tagCircle49h12_destroy};
  if (name == "tagCustom48h12") return {tagCustom48h12_create, tagCustom48h12_destroy};
  throw std::invalid_argument("camera_sim.tag_family: unknown family '" + name + "'");
}

}  // namespace

ScenePrimitives build_primitives(const WorldSpec& world, const std::string& tag_family) {
  ScenePrimitives out;
  // Tags: the family's images, cell by cell.
  {
    const Family f = family_functions(tag_family);
    const std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> family(f.create(), f.destroy);
    TagImages& tags = out.tags;
    tags.cells_across = family->total_width;
    const int nt = tags.cells_across;
    const double cells_per_size = static_cast<double>(family->total_width) / family->width_at_border;
    for (const auto& t : world.tags) {
      if (t.id < 0 || static_cast<std::uint32_t>(t.id) >= family->ncodes) {
        throw std::invalid_argument("world tag id " + std::to_string(t.id) + " is not in " + tag_family);
      }
      if (!(t.size_m > 0) || !std::isfinite(t.size_m)) throw std::invalid_argument("world tag size must be positive");
      image_u8_t* img = apriltag_to_image(family.get(), t.id);
      tags.cell_mask = static_cast<int>(std::bit_ceil(static_cast<unsigned>(nt * nt))) - 1;
      std::vector<float> cells(static_cast<std::size_t>(tags.cell_mask) + 1, 0.0f);
      for (int r = 0; r < nt; ++r)
        for (int c = 0; c < nt; ++c) cells[r * nt + c] = img->buf[r * img->stride + c] > 127 ? 1.0f : 0.0f;
      image_u8_destroy(img);
      tags.cells.push_back(std::move(cells));
      const Pose3& X_WT = t.X_WT;
      Primitive p;
      p.is_tag = true;
      p.tag = static_cast<int>(tags.cells.size()) - 1;
      p.p_WP = X_WT.translation();
      p.es_W = X_WT.linear().col(0);
      p.et_W = X_WT.linear().col(1);
      p.n_W = X_WT.linear().col(2);
      const double h = 0.5 * t.size_m * cells_per_size;
      p.s0 = -h;
      p.s1 = h;
      p.t0 = -h;
      p.t1 = h;
      for (int i = 0; i < 4; ++i) p.corners_W[i] = X_WT * tag_corner_in_tag(i, 2 * h);
      out.prims.push_back(p);
    }
  }

  // Net panels: one per polygon edge, s along the edge, t down from the top depth.
  const auto& net = world.net;
  if (net.polygon_W_m.size() >= 2 && net.bottom_depth_m > net.top_depth_m) {
    const std::size_t n = net.polygon_W_m.size();
    const std::size_t edges = n == 2 ? 1 : n;
    for (std::size_t i = 0; i < edges; ++i) {
      const Eigen::Vector2d a = net.polygon_W_m[i], b = net.polygon_W_m[(i + 1) % n];
      const double len = (b - a).norm();
      if (len < 1e-9) continue;
      Primitive p;
      p.p_WP = Eigen::Vector3d(a.x(), a.y(), net.top_depth_m);
      p.es_W = Eigen::Vector3d((b - a).x() / len, (b - a).y() / len, 0);
      p.et_W = Eigen::Vector3d::UnitZ();
      p.n_W = p.es_W.cross(p.et_W);
      p.s1 = len;
      p.t1 = net.bottom_depth_m - net.top_depth_m;
      p.corners_W = {p.p_WP, p.p_WP + len * p.es_W, p.p_WP + len * p.es_W + p.t1 * p.et_W, p.p_WP + p.t1 * p.et_W};
      p.panel = static_cast<int>(i);
      out.prims.push_back(p);
    }
  }
  out.net.mesh_m = static_cast<float>(world.net_appearance.mesh_size_m);
  out.net.twine_m =
      static_cast<float>(std::min(world.net_appearance.twine_diameter_m, world.net_appearance.mesh_size_m));
  out.net.albedo = static_cast<float>(world.net_appearance.reflectance);
  out.net.fouling_albedo = static_cast<float>(world.net_appearance.fouling_reflectance);
  out.damage = panel_damage(world);
  if (!(out.net.mesh_m > 0) || !(out.net.twine_m >= 0) || !(out.net.albedo >= 0)) {
    throw std::invalid_argument("world net appearance: mesh size must be positive, twine and reflectance >= 0");
  }
  return out;
}

std::vector<Eigen::Vector3d> clip_near(const std::vector<Eigen::Vector3d>& poly) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d& a = poly[i];
    const Eigen::Vector3d& b = poly[(i + 1) % poly.size()];
    const bool ina = a.z() >= kNearPlaneM, inb = b.z() >= kNearPlaneM;
    if (ina) out.push_back(a);
    if (ina != inb) {
      const double t = (kNearPlaneM - a.z()) / (b.z() - a.z());
      out.push_back(a + t * (b - a));
    }
  }
  return out;
}

std::vector<View> project_views(const ScenePrimitives& scene, const Pose3& X_CW, const vision::CameraModel& camera,
                                const RayGrid& rays, int box_margin_px) {
  const int W = rays.W, H = rays.H;
  std::vector<View> views;
  std::vector<Eigen::Vector3d> bound_pts;
  std::vector<std::pair<std::size_t, std::size_t>> bound_ranges;  // into bound_pts, per view
  const auto& K = camera.intrinsics();
  const bool distorted = K.model != vision::DistortionModel::kNone &&
                         std::any_of(K.distortion.begin(), K.distortion.end(), [](double v) { return v != 0.0; });
  for (const auto& prim : scene.prims) {
    View v;
    v.prim = &prim;
    const Eigen::Vector3d O = X_CW * prim.p_WP;
    const Eigen::Vector3d a = X_CW.linear() * prim.es_W;
    const Eigen::Vector3d b = X_CW.linear() * prim.et_W;
    const Eigen::Vector3d n = X_CW.linear() * prim.n_W;
    const double k = n.dot(O);
    if (std::abs(k) < 1e-9) continue;  // edge-on
    v.front = k < 0;
    std::vector<Eigen::Vector3d> poly;
    for (const auto& c : prim.corners_W) poly.push_back(X_CW * c);
    v.poly_C = clip_near(poly);
    if (v.poly_C.size() < 3) continue;
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& q : v.poly_C) {
      xmin = std::min(xmin, q.x() / q.z());
      xmax = std::max(xmax, q.x() / q.z());
      ymin = std::min(ymin, q.y() / q.z());
      ymax = std::max(ymax, q.y() / q.z());
      centroid += q;
    }
    v.distance = (centroid / static_cast<double>(v.poly_C.size())).norm();
    const double mx = 0.02 * (rays.xn_max - rays.xn_min), my = 0.02 * (rays.yn_max - rays.yn_min);
    xmin = std::max(xmin, rays.xn_min - mx);
    xmax = std::min(xmax, rays.xn_max + mx);
    ymin = std::max(ymin, rays.yn_min - my);
    ymax = std::min(ymax, rays.yn_max + my);
    if (xmin > xmax || ymin > ymax) continue;
    // Homography rows: s = (k a - (a.O) n).d / n.d, likewise t; tags are expressed in cells from the
    // top-left of the tag image, nets in metres.
    Eigen::Vector3d hs = k * a - a.dot(O) * n;
    Eigen::Vector3d ht = k * b - b.dot(O) * n;
    Eigen::Vector3d hu = hs, hv = ht;
    if (prim.is_tag) {
      const double cell = (prim.s1 - prim.s0) / scene.tags.cells_across;
      hu = (hs - prim.s0 * n) / cell;  // (s - s0) / cell
      hv = (prim.t1 * n - ht) / cell;  // (t1 - t) / cell
    }
    for (int i = 0; i < 3; ++i) {
      v.hu[i] = static_cast<float>(hu[i]);
      v.hv[i] = static_cast<float>(hv[i]);
      v.hn[i] = static_cast<float>(n[i]);
    }
    v.k = static_cast<float>(k);
    if (!distorted) {
      v.x0 = static_cast<int>(std::floor(K.fx * xmin + K.cx)) - 1;
      v.x1 = static_cast<int>(std::ceil(K.fx * xmax + K.cx)) + 1;
      v.y0 = static_cast<int>(std::floor(K.fy * ymin + K.cy)) - 1;
      v.y1 = static_cast<int>(std::ceil(K.fy * ymax + K.cy)) + 1;
    } else {
      const std::size_t start = bound_pts.size();
      constexpr int kPerSide = 12;
      for (int i = 0; i <= kPerSide; ++i) {
        const double f = static_cast<double>(i) / kPerSide;
        const double x = xmin + f * (xmax - xmin), y = ymin + f * (ymax - ymin);
        bound_pts.emplace_back(x, ymin, 1.0);
        bound_pts.emplace_back(x, ymax, 1.0);
        bound_pts.emplace_back(xmin, y, 1.0);
        bound_pts.emplace_back(xmax, y, 1.0);
      }
      bound_ranges.emplace_back(start, bound_pts.size());
    }
    views.push_back(std::move(v));
  }
  if (distorted && !views.empty()) {
    std::vector<Eigen::Vector2d> px;
    camera.project(bound_pts, &px);
    for (std::size_t vi = 0; vi < views.size(); ++vi) {
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      bool any_bad = false;
      for (std::size_t i = bound_ranges[vi].first; i < bound_ranges[vi].second; ++i) {
        if (!px[i].allFinite()) {
          any_bad = true;
          continue;
        }
        x0 = std::min(x0, px[i].x());
        x1 = std::max(x1, px[i].x());
        y0 = std::min(y0, px[i].y());
        y1 = std::max(y1, px[i].y());
      }
      View& v = views[vi];
      if (any_bad) {
        v.x0 = 0, v.y0 = 0, v.x1 = W - 1, v.y1 = H - 1;
      } else {
        v.x0 = static_cast<int>(std::floor(x0)) - 2;
        v.x1 = static_cast<int>(std::ceil(x1)) + 2;
        v.y0 = static_cast<int>(std::floor(y0)) - 2;
        v.y1 = static_cast<int>(std::ceil(y1)) + 2;
      }
    }
  }
  for (auto& v : views) {
    v.x0 -= box_margin_px, v.y0 -= box_margin_px, v.x1 += box_margin_px, v.y1 += box_margin_px;
    v.x0 = std::max(v.x0, 0);
    v.y0 = std::max(v.y0, 0);
    v.x1 = std::min(v.x1, W - 1);
    v.y1 = std::min(v.y1, H - 1);
  }
  std::erase_if(views, [](const View& v) { return v.x0 > v.x1 || v.y0 > v.y1; });
  return views;
}

std::vector<std::size_t> painter_order(const std::vector<View>& views) {
  const std::size_t nv = views.size();
  auto behind = [&](const View& a, const View& b) {
    // b's plane in C: n.x = k; the camera (origin) is on the side sign(-k).
    const Eigen::Vector3d n(b.hn[0], b.hn[1], b.hn[2]);
    const double cam_side = -b.k;
    for (const auto& q : a.poly_C) {
      const double s = (n.dot(q) - b.k) * (cam_side > 0 ? 1.0 : -1.0);
      if (s > 1e-6) return false;  // a vertex on the camera's side of b
    }
    return true;
  };
  std::vector<int> indeg(nv, 0);
  std::vector<std::vector<std::size_t>> after(nv);  // after[i]: views that must be drawn after i
  for (std::size_t i = 0; i < nv; ++i) {
    for (std::size_t j = i + 1; j < nv; ++j) {
      const View &a = views[i], &b = views[j];
      // Only overlapping boxes can conflict.
      if (a.x1 < b.x0 || b.x1 < a.x0 || a.y1 < b.y0 || b.y1 < a.y0) continue;
      const bool ab = behind(a, b), ba = behind(b, a);
      std::size_t first = nv, second = nv;
      if (ab && !ba) {
        first = i, second = j;
      } else if (ba && !ab) {
        first = j, second = i;
      } else if (ab && ba) {  // coplanar: tags over the net they are mounted on
        if (a.prim->is_tag != b.prim->is_tag) {
          first = a.prim->is_tag ? j : i;
          second = a.prim->is_tag ? i : j;
        }
      }
      if (first != nv) {
        after[first].push_back(second);
        ++indeg[second];
      }
    }
  }
  std::vector<std::size_t> order;
  std::vector<bool> done(nv, false);
  while (order.size() < nv) {
    // Among the views free to draw, the farthest first; on a cycle, the farthest left.
    std::size_t pick = nv;
    for (std::size_t i = 0; i < nv; ++i) {
      if (done[i] || indeg[i] > 0) continue;
      if (pick == nv || views[i].distance > views[pick].distance) pick = i;
    }
    if (pick == nv) {
      for (std::size_t i = 0; i < nv; ++i)
        if (!done[i] && (pick == nv || views[i].distance > views[pick].distance)) pick = i;
    }
    done[pick] = true;
    order.push_back(pick);
    for (std::size_t j : after[pick]) --indeg[j];
  }
  return order;
}

}  // namespace netpen::sim::internal
