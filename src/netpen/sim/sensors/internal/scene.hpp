#pragma once
// Stage 1 of the renderer, the scene: the linear radiance of the world seen from a camera pose,
// before the lens and the sensor (SceneBuffers).
//
// Contract: render() draws the background (background.hpp), then every primitive's view
// (scene_views.hpp) in painter's order, row by row: the corner rows' plane coordinates, the row's
// coverage and albedo (scene_kernels.hpp), its ranges, and the composite through the Medium
// (premultiplied coverage; an uncovered pixel is left exactly as it was). centre_range_m is the
// range along the central pixel's ray to the nearest surface that covers more than half of that
// pixel (the background if none); primitives_drawn counts the views that covered a pixel. The Scene
// holds only what construction fixed; every per-frame buffer is in `out` or local.
#include <array>
#include <vector>

#include "netpen/core/pose.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_sim_params.hpp"
#include "netpen/sim/sensors/internal/background.hpp"
#include "netpen/sim/sensors/internal/lens_rays.hpp"
#include "netpen/sim/sensors/internal/medium.hpp"
#include "netpen/sim/sensors/internal/scene_views.hpp"
#include "netpen/sim/world.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::sim::internal {

class Scene {
 public:
  // Throws std::invalid_argument as build_primitives does.
  Scene(const WorldSpec& world, const CameraSimParams& params);

  void render(const Pose3& X_WC, const vision::CameraModel& camera, const RayGrid& rays, const Medium& medium,
              SceneBuffers* out, int box_margin_px = 0) const;

  const ScenePrimitives& primitives() const { return prims_; }
  const Background& background() const { return background_; }

 private:
  std::array<std::vector<float>, 4> aa_weights_;
  ScenePrimitives prims_;
  Background background_;
  float tag_white_ = 0, tag_black_ = 0, tag_back_ = 0;
  std::vector<PanelDamage> no_damage_;
};

}  // namespace netpen::sim::internal
