#include "netpen/sim/sensors/internal/background.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace netpen::sim::internal {

Background::Background(const WorldSpec& world, const CameraSimParams& p)
    : tank_(world.tank),
      seabed_depth_m_(world.seabed_depth_m),
      wall_(p.wall),
      floor_(p.floor),
      seabed_(p.seabed),
      surface_(p.surface),
      texture_contrast_(p.texture_contrast) {
  // Wall/floor texture: two octaves of blurred noise on a wrapping tile, fixed by the scenario seed.
  cv::RNG rng(static_cast<std::uint64_t>(p.seed) * 7919u + 17u);
  cv::Mat acc = cv::Mat::zeros(kTextureSize, kTextureSize, CV_32F);
  for (const double sigma : {1.5, 6.0}) {
    cv::Mat white(kTextureSize, kTextureSize, CV_32F);
    rng.fill(white, cv::RNG::NORMAL, 0.0, 1.0);
    const int pad = static_cast<int>(std::ceil(4 * sigma));
    cv::Mat padded, blurred;
    cv::copyMakeBorder(white, padded, pad, pad, pad, pad, cv::BORDER_WRAP);
    cv::GaussianBlur(padded, blurred, cv::Size(), sigma);
    cv::Mat core = blurred(cv::Rect(pad, pad, kTextureSize, kTextureSize));
    cv::Scalar mean, sd;
    cv::meanStdDev(core, mean, sd);
    acc += (core - mean[0]) / std::max(sd[0], 1e-12);
  }
  // Scale to about unit amplitude and keep reflectances in range.
  acc *= 0.35;
  cv::min(acc, 1.0, acc);
  cv::max(acc, -1.0, acc);
  texture_ = acc;
}

float Background::cast(const Eigen::Vector3d& c, const Eigen::Vector3d& d, float* albedo) const {
  double best = std::numeric_limits<double>::infinity();
  *albedo = 0;
  const double dn = d.norm();
  if (tank_) {
    const double size[3] = {tank_->length_m, tank_->width_m, tank_->depth_m};
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) continue;
      for (int side = 0; side < 2; ++side) {
        const double t = ((side ? size[a] : 0.0) - c[a]) / d[a];
        if (t <= 1e-9 || t >= best) continue;
        const Eigen::Vector3d q = c + t * d;
        const int b = (a + 1) % 3, e = (a + 2) % 3;
        const double tol = 1e-9;
        if (q[b] < -tol || q[b] > size[b] + tol || q[e] < -tol || q[e] > size[e] + tol) continue;
        best = t;
        if (a == 2 && side == 0) {
          *albedo = static_cast<float>(surface_);
        } else if (a == 2) {
          *albedo = static_cast<float>(floor_ * (1.0 + texture_contrast_ * tex(q.x(), q.y())));
        } else {
          const double along = (a == 0) ? q.y() : q.x() + 7.31;  // decorrelate walls
          *albedo = static_cast<float>(wall_ * (1.0 + texture_contrast_ * tex(along + 3.0 * side, q.z() + 1.7 * a)));
        }
      }
    }
  } else {
    if (seabed_depth_m_ > 0 && d.z() > 1e-12 && c.z() < seabed_depth_m_) {
      const double t = (seabed_depth_m_ - c.z()) / d.z();
      const Eigen::Vector3d q = c + t * d;
      best = t;
      *albedo = static_cast<float>(seabed_ * (1.0 + texture_contrast_ * tex(q.x(), q.y())));
    } else if (d.z() < -1e-12 && c.z() > 0) {
      best = -c.z() / d.z();
      *albedo = static_cast<float>(surface_);
    }
  }
  return std::isfinite(best) ? static_cast<float>(best * dn) : kFarRange;
}

NETPEN_VECTOR_CLONES void tank_exit_row(const SlabIn& q, const float* __restrict x, const float* __restrict y, int n,
                                        float* __restrict range, float* __restrict face, float* __restrict hx,
                                        float* __restrict hy, float* __restrict hz) {
  const float inf = std::numeric_limits<float>::infinity();
  // Loop invariants in locals, so that GCC sees they do not alias the outputs.
  const float R0 = q.R[0], R1 = q.R[1], R2 = q.R[2], R3 = q.R[3], R4 = q.R[4], R5 = q.R[5], R6 = q.R[6],
              R7 = q.R[7], R8 = q.R[8];
  const float c0 = q.c[0], c1 = q.c[1], c2 = q.c[2], L0 = q.size[0], L1 = q.size[1], L2 = q.size[2];
  for (int i = 0; i < n; ++i) {
    const float d0 = R0 * x[i] + R1 * y[i] + R2;
    const float d1 = R3 * x[i] + R4 * y[i] + R5;
    const float d2 = R6 * x[i] + R7 * y[i] + R8;
    const float t0 = std::abs(d0) < 1e-12f ? inf : ((d0 > 0 ? L0 : 0.0f) - c0) / d0;
    const float t1 = std::abs(d1) < 1e-12f ? inf : ((d1 > 0 ? L1 : 0.0f) - c1) / d1;
    const float t2 = std::abs(d2) < 1e-12f ? inf : ((d2 > 0 ? L2 : 0.0f) - c2) / d2;
    // The first of equal minima wins, as in Background::cast's face order.
    const bool a0 = (t0 <= t1) & (t0 <= t2), a1 = !a0 & (t1 <= t2);
    const float t = a0 ? t0 : (a1 ? t1 : t2);
    const float dd = a0 ? d0 : (a1 ? d1 : d2);
    // The face as a float: GCC 12 does not vectorise a float-compare mask that selects ints.
    face[i] = (a0 ? 0.0f : (a1 ? 2.0f : 4.0f)) + (dd > 0 ? 1.0f : 0.0f);
    range[i] = t * std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    hx[i] = c0 + t * d0;
    hy[i] = c1 + t * d1;
    hz[i] = c2 + t * d2;
  }
}

void Background::render(const Pose3& X_WC, const RayGrid& rays, const Medium& medium, cv::Mat* radiance,
                        cv::Mat* weight) const {
  const Eigen::Matrix3d R_WC = X_WC.linear();
  const Eigen::Vector3d p_WC = X_WC.translation();
  const int cw = rays.cw, ch = rays.ch;
  cv::Mat crad(ch, cw, CV_32F), cwgt(ch, cw, CV_32F);
  float* cr = crad.ptr<float>();
  float* cg = cwgt.ptr<float>();
  const std::vector<float>& lamp = medium.lamp_coarse();
  constexpr double kInsideM = 1e-4;
  const bool inside = tank_ && p_WC.x() > kInsideM && p_WC.x() < tank_->length_m - kInsideM && p_WC.y() > kInsideM &&
                      p_WC.y() < tank_->width_m - kInsideM && p_WC.z() > kInsideM &&
                      p_WC.z() < tank_->depth_m - kInsideM;
  if (inside) {
    // In float, a grid row at a time: the slab exit vectorised, then the face's albedo and shading.
    SlabIn q;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) q.R[3 * r + c] = static_cast<float>(R_WC(r, c));
      q.c[r] = static_cast<float>(p_WC[r]);
    }
    q.size[0] = static_cast<float>(tank_->length_m);
    q.size[1] = static_cast<float>(tank_->width_m);
    q.size[2] = static_cast<float>(tank_->depth_m);
    const float wall = static_cast<float>(wall_), floor = static_cast<float>(floor_);
    const float surface = static_cast<float>(surface_), contrast = static_cast<float>(texture_contrast_);
    std::vector<float> range(cw), hx(cw), hy(cw), hz(cw);
    std::vector<float> face(cw);
    for (int j = 0; j < ch; ++j) {
      const std::size_t at = static_cast<std::size_t>(j) * cw;
      tank_exit_row(q, &rays.bx[at], &rays.by[at], cw, range.data(), face.data(), hx.data(), hy.data(), hz.data());
      for (int i = 0; i < cw; ++i) {
        float albedo;
        const int f = static_cast<int>(face[i]);
        switch (f) {
          case 4:  // the surface, from below
            albedo = surface;
            break;
          case 5:
            albedo = floor * (1.0f + contrast * tex_f(hx[i], hy[i]));
            break;
          default: {  // walls; the offsets decorrelate their textures
            const int a = f >> 1, side = f & 1;
            const float along = a == 0 ? hy[i] : hx[i] + 7.31f;
            albedo = wall * (1.0f + contrast * tex_f(along + 3.0f * side, hz[i] + 1.7f * a));
          }
        }
        medium.shade(albedo, range[i], lamp[at + i], &cr[at + i], &cg[at + i]);
      }
    }
  } else {
    for (std::size_t i = 0; i < rays.bx.size(); ++i) {
      const Eigen::Vector3d d_W = R_WC * Eigen::Vector3d(rays.bx[i], rays.by[i], 1.0);
      float albedo = 0;
      const float r = cast(p_WC, d_W, &albedo);
      medium.shade(albedo, r, lamp[i], &cr[i], &cg[i]);
    }
  }
  cv::resize(crad, *radiance, cv::Size(rays.W, rays.H), 0, 0, cv::INTER_LINEAR);
  if (medium.forward_scatter()) {
    cv::resize(cwgt, *weight, cv::Size(rays.W, rays.H), 0, 0, cv::INTER_LINEAR);
  } else {
    weight->release();
  }
}

}  // namespace netpen::sim::internal
