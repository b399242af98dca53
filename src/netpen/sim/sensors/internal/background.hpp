#pragma once
// Stage 1 of the renderer, the scene's background: the tank (walls, floor, the surface from below) or,
// at sea, the seabed and the surface, behind every primitive.
//
// Contract: the background is smooth, so it is ray cast on the RayGrid's coarse grid (4 px), shaded
// by the Medium, and upsampled with cv::resize (bilinear) to the full image (render). From strictly
// inside the tank (1e-4 m from every face) each ray leaves through the nearest of the three faces it
// heads for, a float slab exit (tank_exit_row); otherwise a per-face test in double (cast), which
// also gives the central ray's range. Walls, floor and seabed have albedo
// a (1 + texture_contrast tex(u, v)), tex a seeded two-octave noise tile of 256^2 texels of 2 cm,
// wrapping, zero mean, in [-1, 1]; the surface is uniform. Faces are tested x, y, z, near side before
// far, and the first of equal ranges wins in both paths.
#include <cmath>
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "netpen/core/pose.hpp"
#include "netpen/sim/sensors/camera_sim_params.hpp"
#include "netpen/sim/sensors/internal/lens_rays.hpp"
#include "netpen/sim/sensors/internal/medium.hpp"
#include "netpen/sim/sensors/internal/row_kernel.hpp"
#include "netpen/sim/world.hpp"

namespace netpen::sim::internal {

inline constexpr double kTextureTexelM = 0.02;
inline constexpr int kTextureSize = 256;

class Background {
 public:
  Background(const WorldSpec& world, const CameraSimParams& params);

  // The background at full resolution: radiance (CV_32F, W x H) and, when the medium has forward
  // scatter, its weight (else `weight` is released), for the camera at X_WC.
  void render(const Pose3& X_WC, const RayGrid& rays, const Medium& medium, cv::Mat* radiance,
              cv::Mat* weight) const;

  // Nearest background hit along the world ray (p_WC, d_W) (d_W need not be unit): range along the ray
  // in metres (kFarRange if none) and the albedo there (0 if none).
  float cast(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& d_W, float* albedo) const;

  // The texture, bilinear, at (u, v) metres; tex_f is the same in float (the slab exit's path).
  float tex(double u_m, double v_m) const {
    const double fu = u_m / kTextureTexelM, fv = v_m / kTextureTexelM;
    const double iu = std::floor(fu), iv = std::floor(fv);
    const float au = static_cast<float>(fu - iu), av = static_cast<float>(fv - iv);
    const int m = kTextureSize - 1;
    const int u0 = static_cast<int>(static_cast<long long>(iu) & m);
    const int v0 = static_cast<int>(static_cast<long long>(iv) & m);
    const int u1 = (u0 + 1) & m, v1 = (v0 + 1) & m;
    const float* r0 = texture_.ptr<float>(v0);
    const float* r1 = texture_.ptr<float>(v1);
    return (1 - av) * ((1 - au) * r0[u0] + au * r0[u1]) + av * ((1 - au) * r1[u0] + au * r1[u1]);
  }
  float tex_f(float u_m, float v_m) const {
    const float fu = u_m * (1.0f / static_cast<float>(kTextureTexelM));
    const float fv = v_m * (1.0f / static_cast<float>(kTextureTexelM));
    const float iu = fast_floor(fu), iv = fast_floor(fv);
    const float au = fu - iu, av = fv - iv;
    const int m = kTextureSize - 1;
    const int u0 = static_cast<int>(iu) & m, v0 = static_cast<int>(iv) & m;
    const int u1 = (u0 + 1) & m, v1 = (v0 + 1) & m;
    const float* r0 = texture_.ptr<float>(v0);
    const float* r1 = texture_.ptr<float>(v1);
    return (1 - av) * ((1 - au) * r0[u0] + au * r0[u1]) + av * ((1 - au) * r1[u0] + au * r1[u1]);
  }
  const cv::Mat& texture() const { return texture_; }

 private:
  std::optional<TankSpec> tank_;
  double seabed_depth_m_ = 0;
  double wall_ = 0, floor_ = 0, seabed_ = 0, surface_ = 0, texture_contrast_ = 0;
  cv::Mat texture_;  // CV_32F kTextureSize^2
};

// Background rays from a camera strictly inside the tank: every ray leaves through exactly one face,
// the nearest of the three it heads for (a slab exit). Rays d = R (x, y, 1) in world NED from c; the
// tank spans [0, size] on each axis. Out: range along the ray, the face (axis 0..2, x2, +1 for the far
// side), and the hit point.
struct SlabIn {
  float R[9], c[3], size[3];
};
void tank_exit_row(const SlabIn& q, const float* x, const float* y, int n, float* range, float* face, float* hx,
                   float* hy, float* hz);

}  // namespace netpen::sim::internal
