#pragma once
// The net frame: a point of a net curtain as (panel, arc length along the net, depth), the
// coordinates a farm operator uses ("panel 3, 12.4 m along the net from the seam at vertex 0,
// 5 m down").
//
// The net is a closed polygon in W's horizontal plane (NetSpec, core/geometry.hpp) extruded between
// its top and bottom depths. Panel i is the edge from vertex i to vertex i+1 (mod n) in the order
// the polygon is stored. Arc length s runs from vertex 0 along that order, s in [0, perimeter).
// Depth is W's z (NED, positive down). The offset is the signed horizontal distance from the
// panel's line, positive on the polygon's interior side, whichever way the polygon winds.
//
// Truth (sim/) and belief (onboard) each build their own NetFrame from their own net: the world's
// net and the mission's net. A finding's error is measured between the two frames' coordinates.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/geometry.hpp"

namespace netpen {

// What a piece of net damage is. Holes are missing mesh (one opening up to a tear of many); a torn
// twine is one broken twine whose two meshes open into one; fouling is growth on the twine.
enum class NetDamageKind { kHole, kTornTwine, kFouling };

inline const char* to_string(NetDamageKind kind) {
  switch (kind) {
    case NetDamageKind::kHole: return "hole";
    case NetDamageKind::kTornTwine: return "torn_twine";
    case NetDamageKind::kFouling: return "fouling";
  }
  return "unknown";
}

inline std::optional<NetDamageKind> parse_net_damage_kind(std::string_view text) {
  if (text == "hole") return NetDamageKind::kHole;
  if (text == "torn_twine") return NetDamageKind::kTornTwine;
  if (text == "fouling") return NetDamageKind::kFouling;
  return std::nullopt;
}

struct NetPoint {
  int panel = -1;          // polygon edge index
  double arc_m = 0.0;      // along the net from vertex 0, [0, perimeter)
  double along_m = 0.0;    // along this panel from its first vertex, [0, panel length]
  double depth_m = 0.0;    // W z
  double offset_m = 0.0;   // horizontal distance from the panel's line, + toward the interior
};

struct NetRayHit {
  double t = 0.0;              // ray parameter: p = origin + t * direction
  Eigen::Vector3d p_W_m;       // the hit point
  NetPoint at;                 // its net coordinates (offset 0)
  double cos_incidence = 0.0;  // |cos| of the angle between the ray and the panel normal
};

class NetFrame {
 public:
  // Throws std::invalid_argument for fewer than 3 vertices, a non-finite vertex, a zero-length
  // panel, a zero area or top_depth_m >= bottom_depth_m.
  NetFrame(const Polygon2& polygon_W_m, double top_depth_m, double bottom_depth_m)
      : polygon_(polygon_W_m), top_(top_depth_m), bottom_(bottom_depth_m) {
    const std::size_t n = polygon_.size();
    if (n < 3) throw std::invalid_argument("net frame: the polygon needs at least 3 vertices");
    if (!(std::isfinite(top_) && std::isfinite(bottom_) && top_ < bottom_))
      throw std::invalid_argument("net frame: top depth must be finite and above (less than) the bottom depth");
    double twice_area = 0.0;
    start_arc_.resize(n);
    length_.resize(n);
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d& a = polygon_[i];
      const Eigen::Vector2d& b = polygon_[(i + 1) % n];
      if (!a.allFinite()) throw std::invalid_argument("net frame: vertex " + std::to_string(i) + " is not finite");
      const double len = (b - a).norm();
      if (!(len > 0.0)) throw std::invalid_argument("net frame: panel " + std::to_string(i) + " has zero length");
      start_arc_[i] = s;
      length_[i] = len;
      s += len;
      twice_area += a.x() * b.y() - b.x() * a.y();
    }
    if (!(std::abs(twice_area) > 0.0)) throw std::invalid_argument("net frame: the polygon has zero area");
    perimeter_ = s;
    interior_left_ = twice_area > 0.0;
  }

  std::size_t panel_count() const { return polygon_.size(); }
  double perimeter_m() const { return perimeter_; }
  double top_depth_m() const { return top_; }
  double bottom_depth_m() const { return bottom_; }
  double panel_length_m(std::size_t panel) const { return length_.at(panel); }
  double panel_start_arc_m(std::size_t panel) const { return start_arc_.at(panel); }
  const Polygon2& polygon() const { return polygon_; }

  // Unit tangent of a panel (direction of increasing arc length) and its unit normal pointing
  // into the polygon's interior (both horizontal).
  Eigen::Vector2d tangent(std::size_t panel) const {
    const std::size_t n = polygon_.size();
    return (polygon_[(panel + 1) % n] - polygon_[panel]) / length_.at(panel);
  }
  Eigen::Vector2d inward_normal(std::size_t panel) const {
    const Eigen::Vector2d d = tangent(panel);
    const Eigen::Vector2d left(-d.y(), d.x());
    return interior_left_ ? left : Eigen::Vector2d(-left);
  }

  // Wraps any arc length into [0, perimeter).
  double wrap_arc_m(double arc_m) const {
    double s = std::fmod(arc_m, perimeter_);
    if (s < 0.0) s += perimeter_;
    return s >= perimeter_ ? 0.0 : s;
  }
  // The signed shortest difference a - b along the closed net, in [-perimeter/2, perimeter/2).
  double arc_difference_m(double a_m, double b_m) const {
    double d = wrap_arc_m(a_m - b_m);
    if (d >= 0.5 * perimeter_) d -= perimeter_;
    return d;
  }

  // The panel holding an arc length and the distance along it.
  NetPoint at_arc(double arc_m, double depth_m) const {
    const double s = wrap_arc_m(arc_m);
    std::size_t i = 0;
    while (i + 1 < start_arc_.size() && start_arc_[i + 1] <= s) ++i;
    NetPoint p;
    p.panel = static_cast<int>(i);
    p.arc_m = s;
    p.along_m = std::min(s - start_arc_[i], length_[i]);
    p.depth_m = depth_m;
    p.offset_m = 0.0;
    return p;
  }

  // The point of the net curtain at an arc length and depth (depth is not clamped to the net).
  Eigen::Vector3d point_W_m(double arc_m, double depth_m) const {
    const NetPoint p = at_arc(arc_m, depth_m);
    const Eigen::Vector2d xy = polygon_[static_cast<std::size_t>(p.panel)] + p.along_m * tangent(p.panel);
    return {xy.x(), xy.y(), depth_m};
  }

  // The net coordinates of the closest point of the polygon (horizontally) to p_W_m; its offset is
  // the signed distance from that panel, + inside. Ties go to the lower panel index.
  NetPoint project(const Eigen::Vector3d& p_W_m) const {
    const Eigen::Vector2d q = p_W_m.head<2>();
    NetPoint best;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < polygon_.size(); ++i) {
      const Eigen::Vector2d d = tangent(i);
      const double u = std::clamp((q - polygon_[i]).dot(d), 0.0, length_[i]);
      const Eigen::Vector2d c = polygon_[i] + u * d;
      const double d2 = (q - c).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best.panel = static_cast<int>(i);
        best.along_m = u;
        best.arc_m = wrap_arc_m(start_arc_[i] + u);
        best.offset_m = (q - polygon_[i]).dot(inward_normal(i));
      }
    }
    best.depth_m = p_W_m.z();
    return best;
  }

  // The first crossing (t > t_min) of a ray with the net curtain between its depths; nullopt if
  // the ray misses it. direction_W need not be unit (t scales with it).
  std::optional<NetRayHit> intersect_ray(const Eigen::Vector3d& origin_W_m, const Eigen::Vector3d& direction_W,
                                         double t_min = 0.0) const {
    std::optional<NetRayHit> best;
    const Eigen::Vector2d o = origin_W_m.head<2>();
    const Eigen::Vector2d r = direction_W.head<2>();
    for (std::size_t i = 0; i < polygon_.size(); ++i) {
      const Eigen::Vector2d a = polygon_[i];
      const Eigen::Vector2d e = polygon_[(i + 1) % polygon_.size()] - a;
      const double den = r.x() * e.y() - r.y() * e.x();  // cross(r, e)
      if (den == 0.0) continue;                            // parallel to the panel
      const Eigen::Vector2d w = a - o;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den;  // cross(w, e) / cross(r, e)
      const double u = (w.x() * r.y() - w.y() * r.x()) / den;  // cross(w, r) / cross(r, e)
      if (!(t > t_min) || u < 0.0 || u > 1.0) continue;
      const Eigen::Vector3d p = origin_W_m + t * direction_W;
      if (p.z() < top_ || p.z() > bottom_) continue;
      if (best && best->t <= t) continue;
      NetRayHit hit;
      hit.t = t;
      hit.p_W_m = p;
      hit.at.panel = static_cast<int>(i);
      hit.at.along_m = u * length_[i];
      hit.at.arc_m = wrap_arc_m(start_arc_[i] + hit.at.along_m);
      hit.at.depth_m = p.z();
      hit.at.offset_m = 0.0;
      const Eigen::Vector2d nrm = inward_normal(i);
      const double dn = direction_W.norm();
      hit.cos_incidence = dn > 0.0 ? std::abs(nrm.dot(r)) / dn : 0.0;
      best = hit;
    }
    return best;
  }

 private:
  Polygon2 polygon_;
  double top_ = 0.0;
  double bottom_ = 0.0;
  std::vector<double> start_arc_;
  std::vector<double> length_;
  double perimeter_ = 0.0;
  bool interior_left_ = true;
};

}  // namespace netpen
