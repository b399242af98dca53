#pragma once
// The simulated camera: renders the truth world (sim/world.hpp) as the configured camera sees it.
//
// The scene is planar, so nothing is ray traced per pixel against the whole world:
//  * every pixel's ray (through the distortion model, from CameraModel's batch undistortion) is
//    precomputed once, at pixel centres and at pixel corners;
//  * each plane (a net panel, a tag) is a homography of those rays, evaluated only inside the
//    primitive's pixel bounding box; 1/depth comes out of the same homography for free;
//  * tags: the family's exact bit pattern (libapriltag's apriltag_to_image, white border included).
//    A pixel whose four corners fall in one bit cell takes that cell's value; only pixels an edge
//    crosses are supersampled (a rank-1 lattice, `antialias_samples` points), which makes edges
//    sub-pixel correct;
//  * net panels: the square mesh is box-filtered analytically over each pixel's footprint, so it
//    neither aliases far away nor loses its twine up close; panel outlines are anti-aliased the same way;
//  * the tank (walls, floor, the surface from below) or the seabed / open water is smooth, so it is
//    ray cast on a 4x coarser grid and upsampled with cv::resize (from inside the tank, a float slab
//    exit: each ray leaves through the nearest of the three faces it heads for);
//  * primitives are composited back to front (premultiplied coverage), in an order found from
//    pairwise plane-side tests, so the see-through net and tags on either side of it occlude right;
//  * optics use lookup tables over range: Beer-Lambert attenuation, lamp inverse-square falloff with
//    a Gaussian beam, veiling-light backscatter; then forward scatter (range-weighted Gaussian),
//    defocus (Gaussian), motion blur (a line kernel from the optical flow at the image centre over the
//    exposure; folded into the defocus Gaussian's separable pass when it runs along a pixel row or
//    column), vignetting, shot + read noise, quantisation to 8 bits. Each pixel's noise is its own
//    normal draw: a keyed counter-based hash of (frame seed, pixel index) through a 4096-cell
//    piecewise-linear inverse normal CDF (exact quantiles inside +-3.5 sigma, bounded at +-3.9 sigma,
//    unit variance), so frames are independent, never shifted copies of one another.
// The per-pixel work runs in branch-free row kernels that GCC vectorises (SSE2, and an AVX2 clone
// picked at load time on x86-64 GCC builds; both give the same bytes).
// Deterministic: the same pose, velocities and frame_seed give the same bytes.
//
// Limits: motion blur uses one kernel for the whole image (the flow at the image centre); forward
// scatter and lamp light ignore the surface's incidence angle; the tank is drawn from inside (from
// outside its walls are drawn as seen through).
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/sim/sensors/camera_sim_params.hpp"
#include "netpen/sim/world.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::sim {

// Linear scene radiance before the optics of the lens and the sensor (see CameraRenderer).
struct SceneBuffers {
  cv::Mat radiance;            // CV_32F, relative radiance
  cv::Mat scatter_weight;      // CV_32F, forward-scatter blend weight (empty when that effect is off)
  double centre_range_m = 0;   // range along the central pixel's ray (for motion blur)
  int primitives_drawn = 0;    // net panels and tags that touched at least one pixel
};

class CameraRenderer {
 public:
  // Throws std::invalid_argument for invalid params or a world whose tags are not in the family.
  CameraRenderer(const WorldSpec& world, vision::CameraModel camera, CameraSimParams params);
  ~CameraRenderer();
  CameraRenderer(CameraRenderer&&) noexcept;
  CameraRenderer& operator=(CameraRenderer&&) noexcept;

  // One frame from the true camera pose in world NED (camera frame: OpenCV x right, y down, z forward)
  // and the camera's velocity (m/s) and angular rate (rad/s) in the camera frame, for motion blur.
  // Throws std::invalid_argument for a non-finite input. Reuses frame buffers held by the renderer, so
  // one renderer must not render from two threads at once.
  ImageU8 render(const Pose3& X_WC, const Eigen::Vector3d& v_C_m_s, const Eigen::Vector3d& w_C_rad_s,
                 std::uint64_t frame_seed) const;

  // The two stages of render(), exposed for benchmarks and tests.
  void render_scene(const Pose3& X_WC, SceneBuffers* out) const;
  ImageU8 apply_sensor(SceneBuffers& scene, const Pose3& X_WC, const Eigen::Vector3d& v_C_m_s,
                       const Eigen::Vector3d& w_C_rad_s, std::uint64_t frame_seed) const;

  // Motion blur length (px) over the exposure for a point at `range_m` on the central ray.
  double motion_blur_px(const Eigen::Vector3d& v_C_m_s, const Eigen::Vector3d& w_C_rad_s, double range_m) const;

  const vision::CameraModel& camera() const { return camera_; }
  const CameraSimParams& params() const { return params_; }

 private:
  struct Impl;
  vision::CameraModel camera_;
  CameraSimParams params_;
  std::unique_ptr<Impl> impl_;
};

// ImageU8 <-> cv::Mat (a copy each way).
cv::Mat to_mat(const ImageU8& image);
ImageU8 to_image(const cv::Mat& gray_u8);

}  // namespace netpen::sim
