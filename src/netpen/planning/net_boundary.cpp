#include "netpen/planning/net_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "netpen/core/polygon.hpp"
#include "netpen/io/world_io.hpp"

namespace netpen::planning {
namespace {

std::string fmt_point(const Eigen::Vector2d& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Closed-segment intersection test, including collinear overlap.
bool segments_intersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                        const Eigen::Vector2d& q2, double eps) {
  const double d1 = cross2(q2 - q1, p1 - q1);
  const double d2 = cross2(q2 - q1, p2 - q1);
  const double d3 = cross2(p2 - p1, q1 - p1);
  const double d4 = cross2(p2 - p1, q2 - p1);
  if (((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))) {
    return true;
  }
  // Touching or collinear cases: an endpoint lies on the other segment.
  auto on_segment = [eps](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
    return distance_to_segment(p, a, b) <= eps;
  };
  return on_segment(q1, q2, p1) || on_segment(q1, q2, p2) || on_segment(p1, p2, q1) || on_segment(p1, p2, q2);
}

void validate_depths(double top, double bottom) {
  if (!std::isfinite(top) || !std::isfinite(bottom) || top < 0.0 || bottom <= top) {
    std::ostringstream os;
    os << "net depth range must satisfy 0 <= top_depth_m < bottom_depth_m, got top " << top << ", bottom " << bottom;
    throw PlanningError(os.str());
  }
}

}  // namespace

double signed_area(const Polygon2& polygon) {
  double a = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    a += cross2(polygon[i], polygon[(i + 1) % polygon.size()]);
  }
  return 0.5 * a;
}

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double distance_to_polygon(const Polygon2& polygon, const Eigen::Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    d = std::min(d, distance_to_segment(p, polygon[i], polygon[(i + 1) % polygon.size()]));
  }
  return d;
}

bool point_in_polygon(const Polygon2& polygon, const Eigen::Vector2d& p) { return netpen::point_in_polygon(polygon, p); }

NetBoundary NetBoundary::from_polygon(const Polygon2& polygon_W_m, double top_depth_m, double bottom_depth_m) {
  validate_depths(top_depth_m, bottom_depth_m);
  const std::size_t n = polygon_W_m.size();
  if (n < 3) throw PlanningError("a net polygon needs at least 3 vertices, got " + std::to_string(n));
  double extent = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!polygon_W_m[i].allFinite()) throw PlanningError("net polygon vertex " + std::to_string(i) + " is not finite");
    extent = std::max(extent, polygon_W_m[i].cwiseAbs().maxCoeff());
  }
  // Geometric tolerance: well below anything a net drawing means, well above rounding.
  const double eps = 1e-9 * std::max(1.0, extent);
  for (std::size_t i = 0; i < n; ++i) {
    if ((polygon_W_m[i] - polygon_W_m[(i + 1) % n]).norm() <= eps) {
      throw PlanningError("net polygon vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % n) +
                          " coincide at " + fmt_point(polygon_W_m[i]) +
                          " (do not repeat the first vertex at the end; the closing edge is implied)");
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool neighbours = (j == i + 1) || (i == 0 && j == n - 1);
      const Eigen::Vector2d &a1 = polygon_W_m[i], &a2 = polygon_W_m[(i + 1) % n];
      const Eigen::Vector2d &b1 = polygon_W_m[j], &b2 = polygon_W_m[(j + 1) % n];
      bool bad = false;
      if (neighbours) {
        // Neighbours share one vertex; they are bad only if they fold back onto each other.
        const Eigen::Vector2d shared = (j == i + 1) ? a2 : a1;
        const Eigen::Vector2d other_a = (j == i + 1) ? a1 : a2;
        const Eigen::Vector2d other_b = (j == i + 1) ? b2 : b1;
        const Eigen::Vector2d u = other_a - shared, v = other_b - shared;
        bad = std::abs(cross2(u, v)) <= eps * (u.norm() + v.norm()) && u.dot(v) > 0.0;
      } else {
        bad = segments_intersect(a1, a2, b1, b2, eps);
      }
      if (bad) {
        throw PlanningError("net polygon is self-intersecting: edge " + std::to_string(i) + " " + fmt_point(a1) + "-" +
                            fmt_point(a2) + " meets edge " + std::to_string(j) + " " + fmt_point(b1) + "-" +
                            fmt_point(b2));
      }
    }
  }
  const double area = signed_area(polygon_W_m);
  if (std::abs(area) <= eps * extent) throw PlanningError("net polygon has zero area");

  NetBoundary nb;
  nb.top_depth_m_ = top_depth_m;
  nb.bottom_depth_m_ = bottom_depth_m;
  nb.polygon_ = polygon_W_m;
  nb.source_edge_.resize(n);
  for (std::size_t i = 0; i < n; ++i) nb.source_edge_[i] = static_cast<int>(i);
  if (area < 0.0) {
    // Reverse to positive area. Stored edge i joins reversed vertices i and i+1, which were the
    // user's vertices n-1-i and n-2-i, i.e. the user's edge (n-2-i) mod n.
    std::reverse(nb.polygon_.begin(), nb.polygon_.end());
    for (std::size_t i = 0; i < n; ++i) {
      nb.source_edge_[i] = static_cast<int>((2 * n - 2 - i) % n);
    }
  }
  return nb;
}

NetBoundary NetBoundary::from_net_spec(const NetSpec& spec) {
  return from_polygon(spec.polygon_W_m, spec.top_depth_m, spec.bottom_depth_m);
}

NetBoundary NetBoundary::from_circle(const Eigen::Vector2d& centre_W_m, double radius_m, double max_chord_error_m,
                                     double top_depth_m, double bottom_depth_m) {
  if (!centre_W_m.allFinite() || !(radius_m > 0.0) || !std::isfinite(radius_m)) {
    throw PlanningError("circular net needs a finite centre and a positive radius");
  }
  if (!(max_chord_error_m > 0.0) || !(max_chord_error_m < radius_m)) {
    throw PlanningError("circular net: max_chord_error_m must be in (0, radius_m)");
  }
  return from_polygon(io::polygonise_circle(centre_W_m, radius_m, max_chord_error_m), top_depth_m, bottom_depth_m);
}

NetBoundary NetBoundary::from_tag_positions(const std::vector<Eigen::Vector3d>& p_WT_m, double top_depth_m,
                                            double bottom_depth_m, TagOrdering ordering, double merge_distance_m) {
  // Merge tags that share a net location (several tags on one post, noise in a built map).
  std::vector<Eigen::Vector2d> pts;
  std::vector<int> counts;
  for (const auto& p : p_WT_m) {
    if (!p.allFinite()) throw PlanningError("tag position is not finite");
    const Eigen::Vector2d q = p.head<2>();
    bool merged = false;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if ((pts[k] - q).norm() < merge_distance_m) {
        pts[k] = (pts[k] * counts[k] + q) / (counts[k] + 1);
        ++counts[k];
        merged = true;
        break;
      }
    }
    if (!merged) {
      pts.push_back(q);
      counts.push_back(1);
    }
  }
  if (pts.size() < 3) {
    throw PlanningError("need at least 3 distinct net tag positions to derive a net polygon, got " +
                        std::to_string(pts.size()));
  }
  Polygon2 poly;
  if (ordering == TagOrdering::kAngleAroundCentroid) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& q : pts) c += q;
    c /= static_cast<double>(pts.size());
    poly = pts;
    std::sort(poly.begin(), poly.end(), [&c](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return std::atan2(a.y() - c.y(), a.x() - c.x()) < std::atan2(b.y() - c.y(), b.x() - c.x());
    });
    // Drop vertices that lie on the line through their neighbours (several tags on one straight
    // panel): they carry no shape and would make zero-length corner turns.
    Polygon2 reduced;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto& prev = poly[(i + poly.size() - 1) % poly.size()];
      const auto& next = poly[(i + 1) % poly.size()];
      const Eigen::Vector2d u = poly[i] - prev, v = next - poly[i];
      if (std::abs(cross2(u, v)) > 1e-6 * u.norm() * v.norm()) reduced.push_back(poly[i]);
    }
    poly = reduced;
  } else {
    // Andrew's monotone chain (Eigen and Clipper offer no hull; this is the textbook algorithm).
    std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
    });
    std::vector<Eigen::Vector2d> hull(2 * pts.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      while (k >= 2 && cross2(hull[k - 1] - hull[k - 2], pts[i] - hull[k - 2]) <= 0.0) --k;
      hull[k++] = pts[i];
    }
    for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
      while (k >= t && cross2(hull[k - 1] - hull[k - 2], pts[i - 1] - hull[k - 2]) <= 0.0) --k;
      hull[k++] = pts[i - 1];
    }
    hull.resize(k - 1);
    poly = hull;
  }
  if (poly.size() < 3) throw PlanningError("net tag positions are collinear; cannot derive a net polygon");
  return from_polygon(poly, top_depth_m, bottom_depth_m);
}

int NetBoundary::edge_from_source(int source_index) const {
  for (std::size_t i = 0; i < source_edge_.size(); ++i) {
    if (source_edge_[i] == source_index) return static_cast<int>(i);
  }
  return -1;
}

double NetBoundary::area_m2() const { return signed_area(polygon_); }

double NetBoundary::perimeter_m() const {
  double p = 0.0;
  for (std::size_t i = 0; i < polygon_.size(); ++i) p += (vertex(i + 1) - vertex(i)).norm();
  return p;
}

Eigen::Vector2d NetBoundary::centroid_m() const {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < polygon_.size(); ++i) {
    const double w = cross2(vertex(i), vertex(i + 1));
    c += w * (vertex(i) + vertex(i + 1));
  }
  return c / (6.0 * area_m2());
}

bool NetBoundary::contains(const Eigen::Vector2d& p_W_m) const { return point_in_polygon(polygon_, p_W_m); }

double NetBoundary::signed_distance_m(const Eigen::Vector2d& p_W_m) const {
  const double d = distance_to_polygon(polygon_, p_W_m);
  return contains(p_W_m) ? d : -d;
}

bool NetBoundary::is_reflex(std::size_t i) const {
  const std::size_t n = polygon_.size();
  const Eigen::Vector2d u = vertex(i) - vertex(i + n - 1);
  const Eigen::Vector2d v = vertex(i + 1) - vertex(i);
  return cross2(u, v) < 0.0;  // turning right on a positive-area polygon
}

}  // namespace netpen::planning
