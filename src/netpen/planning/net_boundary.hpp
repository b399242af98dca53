#pragma once
// NetBoundary: the net as the planner knows it, a simple closed polygon in the horizontal plane of
// the world frame W (NED: x north, y east) plus the depth range the net curtain spans.
//
// Orientation convention used everywhere in planning: the polygon is stored with POSITIVE signed
// (shoelace) area in (x, y) coordinates. With that order the interior lies to the left of each edge
// direction d, left meaning d rotated by +90 deg in (x, y): n_in = (-d_y, d_x). (Seen from above
// with north up and east right this order looks clockwise, because NED's xy is a left-handed view;
// the sign rule above is what the code relies on.) Input of either orientation is accepted and
// reversed if needed; `source_edge(i)` maps a stored edge back to the index the user gave.
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/geometry.hpp"

namespace netpen::planning {

// Any planning input that cannot be planned (bad geometry, impossible parameters).
class PlanningError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How to turn a set of net-mounted tag positions into a polygon (see from_tag_positions).
enum class TagOrdering {
  kAngleAroundCentroid,  // keep every tag as a vertex, ordered by bearing from the centroid
  kConvexHull,           // keep only the convex hull of the tags
};

class NetBoundary {
 public:
  // Validates: >= 3 finite vertices, no repeated consecutive vertex, non-zero area, no two edges
  // crossing or touching except neighbours at their shared vertex, 0 <= top < bottom.
  // Throws PlanningError naming the offending edges / values.
  static NetBoundary from_polygon(const Polygon2& polygon_W_m, double top_depth_m, double bottom_depth_m);
  static NetBoundary from_net_spec(const NetSpec& spec);
  // A circular cage polygonised with the fewest vertices whose chord sagitta R(1 - cos(pi/n)) is at
  // most max_chord_error_m (io::polygonise_circle); vertices lie on the circle.
  static NetBoundary from_circle(const Eigen::Vector2d& centre_W_m, double radius_m, double max_chord_error_m,
                                 double top_depth_m, double bottom_depth_m);
  // Tags mounted on the net are points of the net: their horizontal positions become the polygon.
  // kAngleAroundCentroid assumes the net is star-shaped about the tags' centroid (true of every
  // cage and convex tank net); it keeps concave corners. kConvexHull drops concave detail but
  // tolerates a tag set that is not star-shaped. Tags closer than merge_distance_m (horizontally)
  // are merged into their mean. Throws if fewer than 3 distinct positions remain.
  static NetBoundary from_tag_positions(const std::vector<Eigen::Vector3d>& p_WT_m, double top_depth_m,
                                        double bottom_depth_m,
                                        TagOrdering ordering = TagOrdering::kAngleAroundCentroid,
                                        double merge_distance_m = 0.05);

  const Polygon2& polygon() const { return polygon_; }
  std::size_t size() const { return polygon_.size(); }
  const Eigen::Vector2d& vertex(std::size_t i) const { return polygon_[i % polygon_.size()]; }
  // Edge i runs from vertex(i) to vertex(i + 1).
  int source_edge(std::size_t i) const { return source_edge_[i]; }
  // Stored edge index for an edge index in the user's numbering; -1 if out of range.
  int edge_from_source(int source_index) const;
  double top_depth_m() const { return top_depth_m_; }
  double bottom_depth_m() const { return bottom_depth_m_; }

  double area_m2() const;
  double perimeter_m() const;
  Eigen::Vector2d centroid_m() const;  // area centroid
  bool contains(const Eigen::Vector2d& p_W_m) const;
  // Horizontal distance to the polygon's edges: positive inside, negative outside.
  double signed_distance_m(const Eigen::Vector2d& p_W_m) const;
  // True if the interior angle at vertex i exceeds 180 deg (a concave corner of the net).
  bool is_reflex(std::size_t i) const;
  // The radius of the largest inscribed circle, to offset_tolerance_m: the largest stand-off for
  // which the inward offset is non-empty. Computed by bisection on the Clipper offset.
  double inradius_m(double tolerance_m = 1e-4) const;

 private:
  NetBoundary() = default;
  Polygon2 polygon_;
  std::vector<int> source_edge_;
  double top_depth_m_ = 0.0;
  double bottom_depth_m_ = 0.0;
};

// Shoelace signed area in (x, y).
double signed_area(const Polygon2& polygon);
// Distance from p to segment [a, b].
double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b);
// Unsigned distance from p to the closed polygon's edges.
double distance_to_polygon(const Polygon2& polygon, const Eigen::Vector2d& p);
// Even-odd point-in-polygon test.
bool point_in_polygon(const Polygon2& polygon, const Eigen::Vector2d& p);

}  // namespace netpen::planning
