#pragma once
// Even-odd (crossing-number) test of a point in a closed polygon, convex or not, in any plane
// coordinates (the world's horizontal plane, image pixels, ...). Points on an edge may fall either way.
#include <cstddef>
#include <span>

#include <Eigen/Core>

namespace netpen {

inline bool point_in_polygon(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

}  // namespace netpen
