#pragma once
// The single definition of a tag's frame and corner order, shared by the detector, the renderer,
// the map builder and the localizer.
//
// Tag frame: origin at the tag centre, x to the right and y up as the tag is printed (the image that
// libapriltag's apriltag_to_image() makes, viewed upright), z out of the printed face toward a viewer.
// `size_m` is the edge of the black square (libapriltag's tag size: the outer black border, not the
// white margin).
// Corner i, in this order (the order OpenCV's SOLVEPNP_IPPE_SQUARE expects):
//   0: (-s/2, +s/2)  top-left     1: (+s/2, +s/2)  top-right
//   2: (+s/2, -s/2)  bottom-right 3: (-s/2, -s/2)  bottom-left
// The detector maps libapriltag's corner order onto this one.
#include <array>

#include <Eigen/Core>

namespace netpen {

inline Eigen::Vector3d tag_corner_in_tag(int i, double size_m) {
  const double h = 0.5 * size_m;
  static constexpr std::array<std::array<double, 2>, 4> kSigns{{{-1, 1}, {1, 1}, {1, -1}, {-1, -1}}};
  return {kSigns[i][0] * h, kSigns[i][1] * h, 0.0};
}

}  // namespace netpen
