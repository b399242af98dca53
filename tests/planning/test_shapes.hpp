#pragma once
// Net shapes shared by the planning tests.
#include <cmath>

#include "netpen/core/angles.hpp"
#include "netpen/core/geometry.hpp"

namespace netpen::planning::test {

// The paper's tank, 2.59 x 1.70 m, net on the tank's outline.
inline Polygon2 tank_rectangle() { return {{0, 0}, {2.59, 0}, {2.59, 1.70}, {0, 1.70}}; }

// An L: a 10 x 10 square with the 5 x 5 quadrant x > 5, y > 5 removed; one reflex corner at (5, 5).
inline Polygon2 l_shape() { return {{0, 0}, {10, 0}, {10, 5}, {5, 5}, {5, 10}, {0, 10}}; }

// A five-pointed star, outer radius 10, inner radius 5: five reflex corners.
inline Polygon2 star() {
  Polygon2 p;
  for (int i = 0; i < 10; ++i) {
    const double r = (i % 2 == 0) ? 10.0 : 5.0;
    const double a = kPi / 2 + i * kPi / 5;
    p.emplace_back(20 + r * std::cos(a), 20 + r * std::sin(a));
  }
  return p;
}

}  // namespace netpen::planning::test
