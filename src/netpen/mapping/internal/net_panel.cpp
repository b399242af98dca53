#include "netpen/mapping/internal/net_panel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace netpen::mapping::internal {

bool nearest_net_panel(const Polygon2& polygon, const Eigen::Vector2d& p, Eigen::Vector2d* n, double* d,
                       double* distance_m) {
  if (polygon.size() < 2) return false;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    if (!(len2 > 0.0)) continue;
    const double s = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
    const double dist = (a + s * ab - p).norm();
    if (dist < best) {
      best = dist;
      *n = Eigen::Vector2d(-ab.y(), ab.x()) / std::sqrt(len2);
      *d = n->dot(a);
    }
  }
  if (!std::isfinite(best)) return false;
  *distance_m = best;
  return true;
}

}  // namespace netpen::mapping::internal
