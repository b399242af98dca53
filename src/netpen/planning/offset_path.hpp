#pragma once
// The inward offset of the net polygon by the inspection stand-off, computed with Clipper 6.4
// (ClipperLib::ClipperOffset), and its decomposition into exact primitives.
//
// Clipper works on integers: coordinates are scaled by OffsetOptions::scale_per_m (default 1e6,
// i.e. 1 um per unit, which keeps nets of thousands of km inside Clipper's 62-bit range) and
// rounded, so every output vertex is within 0.71 um of the exact offset.
//
// Joins. Shrinking a polygon, Clipper treats the net's convex corners itself: the two offset edges
// are cut at their exact intersection (a sharp corner of the path, where the paper's vehicle stops
// and rotates). The join type only matters at the net's CONCAVE (reflex) corners, where the
// offset edges do not meet:
//   kRound (default): an arc of radius = stand-off about the net's corner vertex. Every point of
//     every straight segment and of the arc is exactly at the stand-off from the net.
//     Clipper emits the arc as chords (ArcTolerance = arc_tolerance_m); this code recognises the
//     chord run and replaces it with the exact circle arc.
//   kMiter: the offset edges are extended to their intersection (MiterLimit is set high enough
//     that Clipper never squares them off). The path keeps sharp corners everywhere, but within
//     one stand-off of each concave corner the straight segments are FARTHER than the stand-off
//     from the net (the corner vertex, not the edge, is nearest). Safe, but not exact.
// Orientation: the result has the net's orientation (positive signed area, see net_boundary.hpp);
// Clipper's own output orientation is normalised.
// A stand-off at which the offset is empty (larger than the inradius) or splits into several loops
// (a narrow waist) throws PlanningError with the largest usable stand-off.
#include <vector>

#include <Eigen/Core>

#include "netpen/planning/net_boundary.hpp"

namespace netpen::planning {

enum class ReflexJoin { kRound, kMiter };

struct OffsetOptions {
  ReflexJoin reflex_join = ReflexJoin::kRound;
  double arc_tolerance_m = 1e-4;  // Clipper's chord tolerance for round joins
  double scale_per_m = 1e6;       // Clipper integer units per metre
};

// One piece of the offset loop. Lines are parallel to a net edge at the stand-off; arcs go around
// a concave net corner at radius = stand-off.
struct PathPrimitive {
  enum class Kind { kLine, kArc };
  Kind kind = Kind::kLine;
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d end_m = Eigen::Vector2d::Zero();
  // Arcs: centre (the net's corner vertex), radius and signed sweep (+ = turning left in x-y).
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  double start_angle_rad = 0.0;
  double sweep_rad = 0.0;
  // Lines: the stored net edge this line faces (-1 if none found); arcs: the net vertex.
  int net_edge = -1;
  int net_vertex = -1;

  double length_m() const;
  Eigen::Vector2d point_at(double s_m) const;    // s in [0, length]
  Eigen::Vector2d tangent_at(double s_m) const;  // unit direction of travel
  // Unit horizontal direction from the path toward the net (where the vehicle's body x points).
  Eigen::Vector2d net_normal_at(double s_m) const;
};

struct OffsetPath {
  double standoff_m = 0.0;
  ReflexJoin reflex_join = ReflexJoin::kRound;
  Polygon2 clipper_vertices_m;             // Clipper's loop, metres, positive area
  std::vector<PathPrimitive> primitives;   // closed loop in the net's orientation
  double length_m() const;
  // The closed loop sampled every step_m along each primitive (primitive ends always included).
  std::vector<Eigen::Vector2d> sample(double step_m) const;
};

// Throws PlanningError if standoff_m is not positive and finite, the offset is empty (stand-off
// larger than the inradius), or it splits into several loops.
OffsetPath offset_inward(const NetBoundary& net, double standoff_m, const OffsetOptions& options = {});

// Number of loops Clipper returns for the inward offset (0 = collapsed). Used by the inradius and
// waist searches; exposed for tests and diagnostics.
int offset_loop_count(const NetBoundary& net, double standoff_m, const OffsetOptions& options = {});

}  // namespace netpen::planning
