#pragma once
// Stage 1 of the renderer, the scene's geometry: the world's planar primitives (net panels, tags),
// their per-frame views (where in the image each one can be) and the order they are drawn in.
//
// Contract:
//  * build_primitives: one Primitive per tag (s = tag x, t = tag y, extent the tag image's, white
//    border included, so the tag's black square is `size_m`) and per net polygon edge (s along the
//    edge, t down from top_depth_m); tag bit patterns from libapriltag's apriltag_to_image. Throws
//    std::invalid_argument for an unknown family, a tag id not in it, a non-positive tag size, or a
//    non-positive mesh size / negative twine or reflectance.
//  * project_views: for camera pose X_CW (world to camera), each primitive not edge-on and with at
//    least three vertices left after clipping to z_C >= kNearPlaneM becomes a View: the homography
//    rows taking a normalised ray d = (x, y, 1) to plane coordinates u = hu.d / hn.d, v = hv.d / hn.d
//    (tags in cells from the top-left of the tag image, nets in metres), depth z = k / hn.d, and an
//    inclusive pixel box that contains every pixel whose footprint the clipped polygon touches (the
//    polygon's normalised bounds, clamped to the lens's field of view plus 2 %, through the pinhole,
//    or through CameraModel::project on 13 points per side when the lens distorts; the whole image if
//    a bound point does not project). Views whose box misses the image are dropped (culled).
//  * painter_order: A is drawn before B when A lies entirely behind B's plane as the camera sees it
//    (tags win ties with the net they are mounted on); among views free to draw, the farthest first;
//    on a cycle, the farthest left.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/pose.hpp"
#include "netpen/sim/sensors/internal/lens_rays.hpp"
#include "netpen/sim/sensors/internal/net_damage_types.hpp"
#include "netpen/sim/world.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::sim::internal {

inline constexpr double kNearPlaneM = 0.01;  // primitives are clipped to z_C >= this

// A planar primitive in W: origin p_WP, unit axes es_W (s), et_W (t), normal n_W = es x et for a net
// panel, the tag's z for a tag; extent [s0, s1] x [t0, t1]; corners in W.
struct Primitive {
  bool is_tag = false;
  int tag = -1;    // index into TagImages::cells
  int panel = -1;  // net panels: the polygon edge (index into ScenePrimitives::damage)
  Eigen::Vector3d p_WP, es_W, et_W, n_W;
  double s0 = 0, s1 = 0, t0 = 0, t1 = 0;
  std::array<Eigen::Vector3d, 4> corners_W;
};

struct TagImages {
  int cells_across = 0;  // cells across the tag image, white border included
  int cell_mask = 0;     // each pattern is zero-padded to cell_mask + 1 (a power of two) entries
  std::vector<std::vector<float>> cells;  // per tag: 1 = white cell, row-major from the top
};

struct NetLook {
  float mesh_m = 0, twine_m = 0, albedo = 0, fouling_albedo = 0;
};

struct ScenePrimitives {
  std::vector<Primitive> prims;  // tags first, then net panels
  TagImages tags;
  NetLook net;
  std::vector<std::vector<PanelDamage>> damage;  // per net panel (net_damage_kernel.hpp)
};

ScenePrimitives build_primitives(const WorldSpec& world, const std::string& tag_family);

// Per-frame view of a primitive (see the contract above).
struct View {
  const Primitive* prim = nullptr;
  float hu[3], hv[3], hn[3];
  float k = 0;
  bool front = true;  // the camera sees the face the plane normal points out of
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // pixel box, inclusive, inside the image
  std::vector<Eigen::Vector3d> poly_C;    // clipped polygon in C
  double distance = 0;                    // of the clipped polygon's vertex mean from the camera
};

// Sutherland-Hodgman clip of a polygon in C to z >= kNearPlaneM.
std::vector<Eigen::Vector3d> clip_near(const std::vector<Eigen::Vector3d>& poly_C);

// box_margin_px widens every primitive's pixel box (a camera whose rays are not exactly `camera`'s,
// e.g. behind a flat port, by the most they differ).
std::vector<View> project_views(const ScenePrimitives& scene, const Pose3& X_CW, const vision::CameraModel& camera,
                                const RayGrid& rays, int box_margin_px = 0);

std::vector<std::size_t> painter_order(const std::vector<View>& views);

}  // namespace netpen::sim::internal
