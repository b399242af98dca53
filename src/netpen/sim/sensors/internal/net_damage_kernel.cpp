#include "netpen/sim/sensors/internal/net_damage_kernel.hpp"

#include <algorithm>
#include <cmath>

namespace netpen::sim::internal {

std::vector<std::vector<PanelDamage>> panel_damage(const WorldSpec& world) {
  const auto& poly = world.net.polygon_W_m;
  const std::size_t n = poly.size();
  std::vector<std::vector<PanelDamage>> out(n >= 3 ? n : (n == 2 ? 1 : 0));
  if (world.net_damage.empty() || n < 3) return out;
  const NetFrame frame(poly, world.net.top_depth_m, world.net.bottom_depth_m);
  const double p = world.net_appearance.mesh_size_m;
  for (const NetDamage& d : world.net_damage) {
    const NetPoint at = frame.at_arc(d.arc_m, d.depth_m);
    PanelDamage b;
    b.kind = d.kind;
    b.t = static_cast<float>(d.depth_m - world.net.top_depth_m);
    b.r = static_cast<float>(0.5 * d.size_m);
    b.ds = static_cast<float>(std::cos(d.angle_rad));
    b.dt = static_cast<float>(-std::sin(d.angle_rad));
    b.density = static_cast<float>(d.kind == NetDamageKind::kFouling ? d.density : 1.0);
    const double reach = 0.5 * d.size_m + p;
    b.t0 = static_cast<float>(b.t - reach);
    b.t1 = static_cast<float>(b.t + reach);
    // The panel of the centre and its neighbours, each in its own s.
    const int c = at.panel;
    for (int k = -1; k <= 1; ++k) {
      const std::size_t i = static_cast<std::size_t>((c + k + static_cast<int>(n)) % static_cast<int>(n));
      double s = at.along_m;
      if (k == 1) s -= frame.panel_length_m(static_cast<std::size_t>(c));
      if (k == -1) s += frame.panel_length_m(i);
      if (s + reach < 0.0 || s - reach > frame.panel_length_m(i)) continue;
      PanelDamage e = b;
      e.s = static_cast<float>(s);
      e.s0 = static_cast<float>(s - reach);
      e.s1 = static_cast<float>(s + reach);
      out[i].push_back(e);
    }
  }
  return out;
}

namespace {

// Length of [a0, a1) ∩ [b0, b1).
inline float overlap(float a0, float a1, float b0, float b1) { return std::max(0.0f, std::min(a1, b1) - std::max(a0, b0)); }

bool segment_removed(const PanelDamage* items, int n, float ms, float mt, bool vertical, float p) {
  for (int i = 0; i < n; ++i) {
    const PanelDamage& d = items[i];
    if (d.kind == NetDamageKind::kFouling) continue;
    const float es = ms - d.s, et = mt - d.t;
    if (d.kind == NetDamageKind::kHole) {
      if (es * es + et * et < d.r * d.r) return true;
      continue;
    }
    const float along = es * d.ds + et * d.dt;
    const float across = -es * d.dt + et * d.ds;
    // A vertical segment (constant s) runs across a line whose direction is mostly along s.
    const bool crosses = vertical ? std::abs(d.ds) >= std::abs(d.dt) : std::abs(d.dt) > std::abs(d.ds);
    if (crosses && std::abs(along) < std::max(d.r, 0.5f * p) && std::abs(across) < 0.5f * p) return true;
  }
  return false;
}

bool knot_removed(const PanelDamage* items, int n, float ks, float kt) {
  for (int i = 0; i < n; ++i) {
    const PanelDamage& d = items[i];
    if (d.kind != NetDamageKind::kHole) continue;
    const float es = ks - d.s, et = kt - d.t;
    if (es * es + et * et < d.r * d.r) return true;
  }
  return false;
}

}  // namespace

float damaged_net_pixel(const NetShape& q, const DamageLook& look, const PanelDamage* items, int n, float s0, float s1,
                        float t0, float t1, float ext, float* prem) {
  const float p = q.p;
  const float sc = 0.5f * (s0 + s1), tc = 0.5f * (t0 + t1);
  // Fouling density at the footprint's centre.
  float dens = 0;
  for (int i = 0; i < n; ++i) {
    const PanelDamage& d = items[i];
    if (d.kind != NetDamageKind::kFouling || !(d.r > 0)) continue;
    const float x = std::hypot(sc - d.s, tc - d.t) / d.r;
    const float fade = x < 0.7f ? 1.0f : std::max(0.0f, (1.0f - x) / 0.3f);
    dens = std::max(dens, d.density * fade);
  }
  const float w = std::min(p, std::max(q.w, p * (1.0f - std::sqrt(std::max(0.0f, 1.0f - dens)))));
  const float albedo = look.albedo + (look.fouling_albedo - look.albedo) * std::min(1.0f, 2.0f * dens);
  const float ds = std::max(s1 - s0, 1e-6f * p), dt = std::max(t1 - t0, 1e-6f * p);
  const float point_s = s1 - s0 < 1e-6f * p ? 1.0f : 0.0f, point_t = t1 - t0 < 1e-6f * p ? 1.0f : 0.0f;
  const float S1 = point_s > 0 ? s0 + ds : s1, T1 = point_t > 0 ? t0 + dt : t1;  // a point: a tiny box
  const float cs = twine_coverage(s0, S1, p, q.inv_p, w, 1.0f / (S1 - s0));
  const float ct = twine_coverage(t0, T1, p, q.inv_p, w, 1.0f / (T1 - t0));
  float alpha = 1 - (1 - cs) * (1 - ct);
  // Subtract the removed segments and knots that the footprint overlaps (bounded: a footprint of
  // more than 8 meshes a side is drawn undamaged, the damage being far below a pixel there).
  const int k0 = static_cast<int>(std::floor(s0 / p)) - 1, k1 = static_cast<int>(std::floor(S1 / p));
  const int j0 = static_cast<int>(std::floor(t0 / p)) - 1, j1 = static_cast<int>(std::floor(T1 / p));
  if (k1 - k0 <= 9 && j1 - j0 <= 9) {
    float removed = 0;
    const float inv_area = 1.0f / ((S1 - s0) * (T1 - t0));
    for (int j = j0; j <= j1; ++j) {
      for (int k = k0; k <= k1; ++k) {
        const float ks = k * p, kt = j * p;
        // Vertical segment below knot (k, j): s in [ks, ks + w), t in [kt + w, kt + p).
        const float ov = overlap(ks, ks + w, s0, S1) * overlap(kt + w, kt + p, t0, T1);
        if (ov > 0 && segment_removed(items, n, ks + 0.5f * w, kt + 0.5f * (w + p), true, p)) removed += ov;
        // Horizontal segment right of knot (k, j): s in [ks + w, ks + p), t in [kt, kt + w).
        const float oh = overlap(ks + w, ks + p, s0, S1) * overlap(kt, kt + w, t0, T1);
        if (oh > 0 && segment_removed(items, n, ks + 0.5f * (w + p), kt + 0.5f * w, false, p)) removed += oh;
        const float ok = overlap(ks, ks + w, s0, S1) * overlap(kt, kt + w, t0, T1);
        if (ok > 0 && knot_removed(items, n, ks + 0.5f * w, kt + 0.5f * w)) removed += ok;
      }
    }
    alpha = std::max(0.0f, alpha - removed * inv_area);
  }
  alpha *= ext;
  *prem = alpha * albedo;
  return alpha;
}

}  // namespace netpen::sim::internal
