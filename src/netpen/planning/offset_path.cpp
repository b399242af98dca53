#include "netpen/planning/offset_path.hpp"

#include <clipper.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "netpen/core/angles.hpp"

namespace netpen::planning {
namespace {

using ClipperLib::cInt;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

ClipperLib::Path to_clipper(const Polygon2& poly, double scale) {
  ClipperLib::Path path;
  path.reserve(poly.size());
  for (const auto& p : poly) {
    path.emplace_back(static_cast<cInt>(std::llround(p.x() * scale)), static_cast<cInt>(std::llround(p.y() * scale)));
  }
  return path;
}

Polygon2 from_clipper(const ClipperLib::Path& path, double scale) {
  Polygon2 poly;
  poly.reserve(path.size());
  for (const auto& p : path) poly.emplace_back(static_cast<double>(p.X) / scale, static_cast<double>(p.Y) / scale);
  return poly;
}

void validate_options(const OffsetOptions& o) {
  if (!(o.scale_per_m >= 1e2) || !std::isfinite(o.scale_per_m)) throw PlanningError("offset scale_per_m must be >= 100");
  if (!(o.arc_tolerance_m > 0.0) || !std::isfinite(o.arc_tolerance_m)) {
    throw PlanningError("offset arc_tolerance_m must be positive");
  }
}

// Runs ClipperOffset and drops numerical slivers (loops smaller than 1e-8 m^2, a 0.1 mm square)
// that can appear right at a collapse threshold.
ClipperLib::Paths run_offset(const NetBoundary& net, double standoff_m, const OffsetOptions& o) {
  validate_options(o);
  // MiterLimit is a multiple of delta; 100 means Clipper squares a reflex join only when the miter
  // would reach 100 stand-offs out, i.e. a concave corner sharper than about 1.1 deg.
  ClipperLib::ClipperOffset co(100.0, o.arc_tolerance_m * o.scale_per_m);
  const ClipperLib::JoinType jt = o.reflex_join == ReflexJoin::kRound ? ClipperLib::jtRound : ClipperLib::jtMiter;
  co.AddPath(to_clipper(net.polygon(), o.scale_per_m), jt, ClipperLib::etClosedPolygon);
  ClipperLib::Paths out;
  co.Execute(out, -standoff_m * o.scale_per_m);
  const double min_area = 1e-8 * o.scale_per_m * o.scale_per_m;
  ClipperLib::Paths kept;
  for (auto& p : out) {
    if (std::abs(ClipperLib::Area(p)) >= min_area) kept.push_back(std::move(p));
  }
  return kept;
}

// Largest d in (lo, hi) with `good(d)`, given good(lo) and !good(hi).
template <class F>
double bisect(double lo, double hi, double tol, F good) {
  while (hi - lo > tol) {
    const double mid = 0.5 * (lo + hi);
    (good(mid) ? lo : hi) = mid;
  }
  return lo;
}

double bbox_half_min_extent(const NetBoundary& net) {
  Eigen::Vector2d lo = net.vertex(0), hi = net.vertex(0);
  for (const auto& p : net.polygon()) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return 0.5 * (hi - lo).minCoeff();
}

}  // namespace

double PathPrimitive::length_m() const {
  return kind == Kind::kLine ? (end_m - start_m).norm() : std::abs(sweep_rad) * radius_m;
}

Eigen::Vector2d PathPrimitive::point_at(double s_m) const {
  if (kind == Kind::kLine) {
    const double L = length_m();
    return L > 0.0 ? Eigen::Vector2d(start_m + (end_m - start_m) * (s_m / L)) : start_m;
  }
  const double th = start_angle_rad + std::copysign(s_m / radius_m, sweep_rad);
  return centre_m + radius_m * Eigen::Vector2d(std::cos(th), std::sin(th));
}

Eigen::Vector2d PathPrimitive::tangent_at(double s_m) const {
  if (kind == Kind::kLine) return (end_m - start_m).normalized();
  const double th = start_angle_rad + std::copysign(s_m / radius_m, sweep_rad);
  return std::copysign(1.0, sweep_rad) * Eigen::Vector2d(-std::sin(th), std::cos(th));
}

Eigen::Vector2d PathPrimitive::net_normal_at(double s_m) const {
  if (kind == Kind::kLine) {
    const Eigen::Vector2d t = tangent_at(s_m);
    return {t.y(), -t.x()};  // right of travel on a positive-area loop = outward = toward the net
  }
  return (centre_m - point_at(s_m)).normalized();  // around a concave corner the net vertex is nearest
}

double OffsetPath::length_m() const {
  double L = 0.0;
  for (const auto& p : primitives) L += p.length_m();
  return L;
}

std::vector<Eigen::Vector2d> OffsetPath::sample(double step_m) const {
  std::vector<Eigen::Vector2d> pts;
  for (const auto& p : primitives) {
    const double L = p.length_m();
    const int n = std::max(1, static_cast<int>(std::ceil(L / step_m)));
    for (int i = 0; i < n; ++i) pts.push_back(p.point_at(L * i / n));
  }
  if (!primitives.empty()) pts.push_back(primitives.front().start_m);
  return pts;
}

int offset_loop_count(const NetBoundary& net, double standoff_m, const OffsetOptions& options) {
  return static_cast<int>(run_offset(net, standoff_m, options).size());
}

double NetBoundary::inradius_m(double tolerance_m) const {
  const double hi = bbox_half_min_extent(*this) * 1.001 + tolerance_m;
  OffsetOptions o;
  o.reflex_join = ReflexJoin::kRound;
  return bisect(0.0, hi, tolerance_m, [&](double d) { return d <= 0.0 || offset_loop_count(*this, d, o) >= 1; });
}

OffsetPath offset_inward(const NetBoundary& net, double standoff_m, const OffsetOptions& options) {
  if (!(standoff_m > 0.0) || !std::isfinite(standoff_m)) {
    throw PlanningError("stand-off must be positive and finite, got " + std::to_string(standoff_m));
  }
  const ClipperLib::Paths loops = run_offset(net, standoff_m, options);
  if (loops.empty()) {
    std::ostringstream os;
    os.setf(std::ios::fixed);
    os.precision(3);
    os << "stand-off " << standoff_m << " m is larger than the net polygon's inradius (" << net.inradius_m()
       << " m): the inward offset collapses to nothing";
    throw PlanningError(os.str());
  }
  if (loops.size() > 1) {
    const double ok = bisect(0.0, standoff_m, 1e-4, [&](double d) {
      return d <= 0.0 || offset_loop_count(net, d, options) == 1;
    });
    std::ostringstream os;
    os.setf(std::ios::fixed);
    os.precision(3);
    os << "the inward offset by stand-off " << standoff_m << " m splits into " << loops.size()
       << " separate loops (the net has a narrow waist); use a stand-off below about " << ok << " m";
    throw PlanningError(os.str());
  }

  OffsetPath out;
  out.standoff_m = standoff_m;
  out.reflex_join = options.reflex_join;
  Polygon2 q = from_clipper(loops.front(), options.scale_per_m);
  if (signed_area(q) < 0.0) std::reverse(q.begin(), q.end());
  out.clipper_vertices_m = q;
  const std::size_t m = q.size();
  const double d = standoff_m;
  const double tol = 5.0 / options.scale_per_m + 1e-9 * d;

  // 1. Classify every Clipper edge as a chord of a concave-corner arc or a straight piece.
  std::vector<int> arc_vertex(m, -1);  // net vertex the chord i -> i+1 circles, or -1
  if (options.reflex_join == ReflexJoin::kRound) {
    for (std::size_t v = 0; v < net.size(); ++v) {
      if (!net.is_reflex(v)) continue;
      const Eigen::Vector2d V = net.vertex(v);
      for (std::size_t i = 0; i < m; ++i) {
        if (std::abs((q[i] - V).norm() - d) < tol && std::abs((q[(i + 1) % m] - V).norm() - d) < tol) {
          arc_vertex[i] = static_cast<int>(v);
        }
      }
    }
  }
  // 2. Start at the beginning of a run so that no primitive wraps around the vertex list.
  std::size_t first = 0;
  for (std::size_t i = 0; i < m; ++i) {
    if (arc_vertex[i] != arc_vertex[(i + m - 1) % m] || arc_vertex[i] < 0) {
      first = i;
      break;
    }
  }
  std::vector<PathPrimitive> prims;
  for (std::size_t k = 0; k < m;) {
    const std::size_t i = (first + k) % m;
    PathPrimitive p;
    p.start_m = q[i];
    if (arc_vertex[i] >= 0) {
      const int v = arc_vertex[i];
      const Eigen::Vector2d V = net.vertex(static_cast<std::size_t>(v));
      p.kind = PathPrimitive::Kind::kArc;
      p.centre_m = V;
      p.radius_m = d;
      p.net_vertex = v;
      p.start_angle_rad = std::atan2(q[i].y() - V.y(), q[i].x() - V.x());
      double sweep = 0.0;
      std::size_t j = i;
      while (k < m && arc_vertex[(first + k) % m] == v) {
        j = (first + k) % m;
        const Eigen::Vector2d a = q[j] - V, b = q[(j + 1) % m] - V;
        sweep += std::atan2(cross2(a, b), a.dot(b));
        ++k;
      }
      p.sweep_rad = sweep;
      p.end_m = p.point_at(p.length_m());
      p.start_m = p.point_at(0.0);
    } else {
      p.kind = PathPrimitive::Kind::kLine;
      p.end_m = q[(i + 1) % m];
      ++k;
    }
    prims.push_back(p);
  }
  // 3. Merge consecutive collinear lines (Clipper may keep a vertex on a straight run).
  std::vector<PathPrimitive> merged;
  for (const auto& p : prims) {
    if (!merged.empty() && p.kind == PathPrimitive::Kind::kLine && merged.back().kind == PathPrimitive::Kind::kLine) {
      PathPrimitive& b = merged.back();
      const Eigen::Vector2d u = b.end_m - b.start_m, w = p.end_m - b.start_m;
      const double off = std::abs(cross2(w.normalized(), b.end_m - b.start_m));
      if (off < tol && u.dot(p.end_m - p.start_m) > 0.0) {
        b.end_m = p.end_m;
        continue;
      }
    }
    merged.push_back(p);
  }
  // Wrap-around merge of the last and first lines.
  if (merged.size() > 2 && merged.front().kind == PathPrimitive::Kind::kLine &&
      merged.back().kind == PathPrimitive::Kind::kLine) {
    PathPrimitive& b = merged.back();
    const Eigen::Vector2d w = merged.front().end_m - b.start_m;
    if (std::abs(cross2(w.normalized(), b.end_m - b.start_m)) < tol &&
        (b.end_m - b.start_m).dot(merged.front().end_m - merged.front().start_m) > 0.0) {
      merged.front().start_m = b.start_m;
      merged.pop_back();
    }
  }
  // 4. Snap line ends onto the exact arc ends (sub-micrometre moves) so the loop is continuous.
  const std::size_t np = merged.size();
  for (std::size_t i = 0; i < np; ++i) {
    PathPrimitive& cur = merged[i];
    PathPrimitive& next = merged[(i + 1) % np];
    if (next.kind == PathPrimitive::Kind::kArc) cur.end_m = next.start_m;
    else if (cur.kind == PathPrimitive::Kind::kArc) next.start_m = cur.end_m;
    else next.start_m = cur.end_m;
  }
  // 5. Which net edge each line faces: parallel, same direction, at the stand-off from its line.
  for (auto& p : merged) {
    if (p.kind != PathPrimitive::Kind::kLine) continue;
    const Eigen::Vector2d t = p.tangent_at(0.0);
    double best_overlap = -std::numeric_limits<double>::infinity();
    for (std::size_t e = 0; e < net.size(); ++e) {
      const Eigen::Vector2d a = net.vertex(e), b = net.vertex(e + 1);
      const Eigen::Vector2d te = (b - a).normalized();
      const Eigen::Vector2d n_in(-te.y(), te.x());
      if (t.dot(te) < 0.999) continue;
      if (std::abs((p.start_m - a).dot(n_in) - d) > 1e3 * tol || std::abs((p.end_m - a).dot(n_in) - d) > 1e3 * tol) {
        continue;
      }
      const double s0 = (p.start_m - a).dot(te), s1 = (p.end_m - a).dot(te);
      const double overlap = std::min(s1, (b - a).norm()) - std::max(s0, 0.0);
      if (overlap > best_overlap) {
        best_overlap = overlap;
        p.net_edge = static_cast<int>(e);
      }
    }
  }
  out.primitives = std::move(merged);
  return out;
}

}  // namespace netpen::planning
