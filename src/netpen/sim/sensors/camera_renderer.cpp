#include "netpen/sim/sensors/camera_renderer.hpp"

#include <cstring>
#include <stdexcept>
#include <utility>

#include "netpen/sim/sensors/internal/lens_rays.hpp"
#include "netpen/sim/sensors/internal/medium.hpp"
#include "netpen/sim/sensors/internal/optics.hpp"
#include "netpen/sim/sensors/internal/scene.hpp"
#include "netpen/sim/sensors/internal/sensor.hpp"

namespace netpen::sim {

// The four stages, fixed at construction, and the frame buffers kept between frames so that render()
// does not fault in fresh pages every frame (this makes render() non-reentrant on one renderer; the
// SIL renders from one thread).
struct CameraRenderer::Impl {
  Impl(const WorldSpec& world, const vision::CameraModel& camera, const CameraSimParams& params,
       const internal::LensRays& lens)
      : rays(lens),
        medium(params, lens),
        scene(world, params),
        optics(params, camera.intrinsics(),
               Eigen::Vector3d(rays.cx[rays.centre_index()], rays.cy[rays.centre_index()], 1.0)),
        sensor(params, lens) {}

  internal::RayGrid rays;
  internal::Medium medium;
  internal::Scene scene;
  internal::Optics optics;
  internal::Sensor sensor;
  SceneBuffers scene_scratch;
  cv::Mat blur_scratch, filter_scratch;
};

CameraRenderer::CameraRenderer(const WorldSpec& world, vision::CameraModel camera, CameraSimParams params)
    : camera_(std::move(camera)), params_(std::move(params)) {
  validate(params_);
  impl_ = std::make_unique<Impl>(world, camera_, params_, internal::undistorted_rays(camera_));
}

CameraRenderer::~CameraRenderer() = default;
CameraRenderer::CameraRenderer(CameraRenderer&&) noexcept = default;
CameraRenderer& CameraRenderer::operator=(CameraRenderer&&) noexcept = default;

void CameraRenderer::render_scene(const Pose3& X_WC, SceneBuffers* out) const {
  if (!X_WC.matrix().allFinite()) throw std::invalid_argument("CameraRenderer: non-finite camera pose");
  const Impl& m = *impl_;
  m.scene.render(X_WC, camera_, m.rays, m.medium, out);
}

double CameraRenderer::motion_blur_px(const Eigen::Vector3d& v_C_m_s, const Eigen::Vector3d& w_C_rad_s,
                                      double range_m) const {
  return impl_->optics.motion_blur_px(v_C_m_s, w_C_rad_s, range_m);
}

ImageU8 CameraRenderer::apply_sensor(SceneBuffers& scene, const Pose3& /*X_WC*/, const Eigen::Vector3d& v_C_m_s,
                                     const Eigen::Vector3d& w_C_rad_s, std::uint64_t frame_seed) const {
  Impl& m = *impl_;
  m.medium.apply_forward_scatter(scene.radiance, scene.scatter_weight, &m.blur_scratch);
  const internal::MotionKernel motion = m.optics.motion_kernel(v_C_m_s, w_C_rad_s, scene.centre_range_m);
  m.optics.apply(scene.radiance, motion, &m.filter_scratch);
  return m.sensor.expose(scene.radiance, frame_seed);
}

ImageU8 CameraRenderer::render(const Pose3& X_WC, const Eigen::Vector3d& v_C_m_s, const Eigen::Vector3d& w_C_rad_s,
                               std::uint64_t frame_seed) const {
  if (!v_C_m_s.allFinite() || !w_C_rad_s.allFinite()) {
    throw std::invalid_argument("CameraRenderer: non-finite camera velocity");
  }
  SceneBuffers& scene = impl_->scene_scratch;
  render_scene(X_WC, &scene);
  return apply_sensor(scene, X_WC, v_C_m_s, w_C_rad_s, frame_seed);
}

cv::Mat to_mat(const ImageU8& image) {
  cv::Mat m(image.height, image.width, CV_8U);
  if (!image.pixels.empty()) std::memcpy(m.data, image.pixels.data(), image.pixels.size());
  return m;
}

ImageU8 to_image(const cv::Mat& gray_u8) {
  if (gray_u8.type() != CV_8U) throw std::invalid_argument("to_image: expected an 8-bit single-channel image");
  ImageU8 img;
  img.width = gray_u8.cols;
  img.height = gray_u8.rows;
  img.pixels.resize(static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y) {
    std::memcpy(&img.pixels[static_cast<std::size_t>(y) * img.width], gray_u8.ptr(y), img.width);
  }
  return img;
}

}  // namespace netpen::sim
