#include "netpen/sim/sensors/internal/scene.hpp"

#include <cstddef>
#include <utility>

#include "netpen/sim/sensors/internal/net_damage_kernel.hpp"
#include "netpen/sim/sensors/internal/scene_kernels.hpp"

namespace netpen::sim::internal {

namespace {

// The pixel box of each damage item of a net panel's view: its padded (s, t) box through the lens
// (9 points), widened by 2 + box_margin_px and clipped to the view's box; the view's box when a point
// does not project. Items whose box misses the view are culled: they cost nothing further.
struct DamageBox {
  int x0, y0, x1, y1;
};

std::vector<DamageBox> damage_boxes(const View& v, const std::vector<PanelDamage>& items, const Pose3& X_CW,
                                    const vision::CameraModel& camera, int box_margin_px) {
  std::vector<DamageBox> boxes;
  if (items.empty()) return boxes;
  const Primitive& prim = *v.prim;
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(9 * items.size());
  for (const PanelDamage& d : items) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double s = d.s0 + 0.5 * a * (d.s1 - d.s0), t = d.t0 + 0.5 * b * (d.t1 - d.t0);
        pts.push_back(X_CW * (prim.p_WP + s * prim.es_W + t * prim.et_W));
      }
  }
  std::vector<Eigen::Vector2d> px;
  camera.project(pts, &px);
  const int m = 2 + box_margin_px;
  for (std::size_t k = 0; k < items.size(); ++k) {
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    bool bad = false;
    for (std::size_t i = 9 * k; i < 9 * k + 9; ++i) {
      if (pts[i].z() < kNearPlaneM || !px[i].allFinite()) {
        bad = true;
        break;
      }
      x0 = std::min(x0, px[i].x());
      x1 = std::max(x1, px[i].x());
      y0 = std::min(y0, px[i].y());
      y1 = std::max(y1, px[i].y());
    }
    DamageBox b{v.x0, v.y0, v.x1, v.y1};
    if (!bad) {
      b.x0 = std::max(v.x0, static_cast<int>(std::floor(x0)) - m);
      b.x1 = std::min(v.x1, static_cast<int>(std::ceil(x1)) + m);
      b.y0 = std::max(v.y0, static_cast<int>(std::floor(y0)) - m);
      b.y1 = std::min(v.y1, static_cast<int>(std::ceil(y1)) + m);
    }
    if (b.x0 <= b.x1 && b.y0 <= b.y1) boxes.push_back(b);
  }
  return boxes;
}

}  // namespace

Scene::Scene(const WorldSpec& world, const CameraSimParams& params)
    : aa_weights_(antialias_weights(params.antialias_samples)),
      prims_(build_primitives(world, params.tag_family)),
      background_(world, params),
      tag_white_(static_cast<float>(params.tag_white)),
      tag_black_(static_cast<float>(params.tag_black)),
      tag_back_(static_cast<float>(params.tag_back)) {}

void Scene::render(const Pose3& X_WC, const vision::CameraModel& camera, const RayGrid& rays, const Medium& medium,
                   SceneBuffers* out, int box_margin_px) const {
  const int W = rays.W, H = rays.H;
  const Pose3 X_CW = X_WC.inverse();

  out->primitives_drawn = 0;
  background_.render(X_WC, rays, medium, &out->radiance, &out->scatter_weight);
  {
    const Eigen::Matrix3d R_WC = X_WC.linear();
    const Eigen::Vector3d p_WC = X_WC.translation();
    const std::size_t ci = rays.centre_index();
    float albedo = 0;
    out->centre_range_m = background_.cast(p_WC, R_WC * Eigen::Vector3d(rays.cx[ci], rays.cy[ci], 1.0), &albedo);
  }
  float* rad = out->radiance.ptr<float>();
  float* wgt = medium.forward_scatter() ? out->scatter_weight.ptr<float>() : nullptr;

  const std::vector<View> views = project_views(prims_, X_CW, camera, rays, box_margin_px);
  const std::vector<std::size_t> order = painter_order(views);

  // Row by row: plane coordinates at the corner rows above and below the pixel row (rows of the
  // (W+1) x (H+1) corner-ray grid), the top one carried over from the previous row.
  const int centre_x = W / 2, centre_y = H / 2;
  std::vector<float> corner_buf(static_cast<std::size_t>(6) * (W + 1));
  std::vector<float> alpha_row(static_cast<std::size_t>(W)), prem_row(static_cast<std::size_t>(W)),
      range_buf(static_cast<std::size_t>(W));
  std::vector<int> bin_buf(static_cast<std::size_t>(W));
  const float* lut = medium.lut();
  const float* lamp_ang = medium.lamp_centre().data();
  const float bins_per_m = medium.bins_per_m();
  const TagImages& tags = prims_.tags;
  const NetLook& net = prims_.net;
  for (std::size_t oi : order) {
    const View& v = views[oi];
    const int bw = v.x1 - v.x0 + 1, bh = v.y1 - v.y0 + 1;
    const int gw = bw + 1;
    float* ua = corner_buf.data();
    float* ta = ua + (W + 1);
    float* oka = ta + (W + 1);
    float* ub = oka + (W + 1);
    float* tb = ub + (W + 1);
    float* okb = tb + (W + 1);
    const float limit = v.prim->is_tag ? 1e6f : 1e8f * net.mesh_m;
    const float s1 = static_cast<float>(v.prim->s1), t1 = static_cast<float>(v.prim->t1);
    const auto corner_row = [&](int row, float* u, float* t, float* ok) {
      const std::size_t at = static_cast<std::size_t>(row) * (W + 1) + v.x0;
      return plane_coords_row(v, &rays.kx[at], &rays.ky[at], gw, limit, s1, t1, u, t, ok);
    };
    bool touched = false;
    // The range along the central ray, for motion blur: the nearest surface that mostly covers it.
    const auto centre_range = [&](int y, const float* alpha) {
      if (y == centre_y && centre_x >= v.x0 && centre_x <= v.x1 && alpha[centre_x - v.x0] > 0.5f &&
          bin_buf[centre_x - v.x0] >= 0) {
        out->centre_range_m = range_buf[centre_x - v.x0];
      }
    };
    int outside_a = corner_row(v.y0, ua, ta, oka);
    if (v.prim->is_tag) {
      const TagRow q{&v,
                     tags.cells[v.prim->tag].data(),
                     tags.cells_across,
                     tags.cell_mask,
                     tag_white_,
                     tag_black_,
                     tag_back_,
                     {aa_weights_[0].data(), aa_weights_[1].data(), aa_weights_[2].data(), aa_weights_[3].data()},
                     static_cast<int>(aa_weights_[0].size())};
      float* alpha = alpha_row.data();
      float* a_prem = prem_row.data();
      for (int j = 0; j < bh; ++j) {
        corner_row(v.y0 + j + 1, ub, tb, okb);
        const std::size_t k0 = static_cast<std::size_t>(v.y0 + j) * (W + 1) + v.x0, k1 = k0 + W + 1;
        tag_row(q, ua, ta, oka, ub, tb, okb, &rays.kx[k0], &rays.ky[k0], &rays.kx[k1], &rays.ky[k1], bw, a_prem,
                alpha);
        const int y = v.y0 + j;
        const std::size_t row0 = static_cast<std::size_t>(y) * W + v.x0;
        range_row(v, &rays.cx[row0], &rays.cy[row0], &rays.cnorm[row0], bw, bins_per_m, Medium::kLutSize,
                  range_buf.data(), bin_buf.data());
        touched |= composite_row(a_prem, alpha, range_buf.data(), bin_buf.data(), lamp_ang + row0, lut, bw,
                                 rad + row0, wgt ? wgt + row0 : nullptr);
        centre_range(y, alpha);
        std::swap(ua, ub);
        std::swap(ta, tb);
        std::swap(oka, okb);
      }
    } else {
      const NetShape shape{static_cast<float>(v.prim->s1), static_cast<float>(v.prim->t1), net.mesh_m,
                           1.0f / net.mesh_m, net.twine_m};
      const float alb = net.albedo;
      float* alpha = alpha_row.data();
      float* prem = prem_row.data();
      const std::vector<PanelDamage>& damage = prims_.damage.empty() || v.prim->panel < 0
                                                   ? no_damage_
                                                   : prims_.damage[static_cast<std::size_t>(v.prim->panel)];
      const std::vector<DamageBox> boxes = damage_boxes(v, damage, X_CW, camera, box_margin_px);
      const DamageLook look{net.albedo, net.fouling_albedo};
      for (int j = 0; j < bh; ++j) {
        const int outside_b = corner_row(v.y0 + j + 1, ub, tb, okb);
        // Rows that the panel's outline and the horizon do not cross take the short kernel.
        const bool interior = outside_a + outside_b == 0;
        outside_a = outside_b;
        if (interior) {
          net_alpha_row_interior(ua, ta, ub, tb, bw, shape, alpha);
        } else {
          net_alpha_row(ua, ta, oka, ub, tb, okb, bw, shape, alpha);
        }
        const int y = v.y0 + j;
        const std::size_t row0 = static_cast<std::size_t>(y) * W + v.x0;
        range_row(v, &rays.cx[row0], &rays.cy[row0], &rays.cnorm[row0], bw, bins_per_m, Medium::kLutSize,
                  range_buf.data(), bin_buf.data());
        for (int i = 0; i < bw; ++i) prem[i] = alpha[i] * alb;
        for (const DamageBox& b : boxes) {
          if (y < b.y0 || y > b.y1) continue;
          for (int x = b.x0; x <= b.x1; ++x) {
            const int i = x - v.x0;
            if (oka[i] * oka[i + 1] * okb[i] * okb[i + 1] < 0.5f) continue;
            const float smin = std::min(std::min(ua[i], ua[i + 1]), std::min(ub[i], ub[i + 1]));
            const float smax = std::max(std::max(ua[i], ua[i + 1]), std::max(ub[i], ub[i + 1]));
            const float tmin = std::min(std::min(ta[i], ta[i + 1]), std::min(tb[i], tb[i + 1]));
            const float tmax = std::max(std::max(ta[i], ta[i + 1]), std::max(tb[i], tb[i + 1]));
            const float ext = clamp_extent(0, shape.s1, smin, smax, 1.0f / std::max(smax - smin, 1e-30f)) *
                              clamp_extent(0, shape.t1, tmin, tmax, 1.0f / std::max(tmax - tmin, 1e-30f));
            if (!(ext > 0)) continue;
            alpha[i] = damaged_net_pixel(shape, look, damage.data(), static_cast<int>(damage.size()), smin, smax, tmin,
                                         tmax, ext, &prem[i]);
          }
        }
        touched |= composite_row(prem, alpha, range_buf.data(), bin_buf.data(), lamp_ang + row0, lut, bw, rad + row0,
                                 wgt ? wgt + row0 : nullptr);
        centre_range(y, alpha);
        std::swap(ua, ub);
        std::swap(ta, tb);
        std::swap(oka, okb);
      }
    }
    if (touched) ++out->primitives_drawn;
  }
}

}  // namespace netpen::sim::internal
