#pragma once
// Stage 1 of the renderer, the scene's coverage: the row kernels that find how much of each pixel a
// view covers, with what albedo, and at what range.
//
// Contract: a row of n pixels is given by the plane coordinates at its n + 1 pixel-corner rays in
// the corner row above (u0, t0, ok0) and below (u1, t1, ok1) (plane_coords_row); a pixel's
// footprint is taken as the axis-aligned box of its four corners in plane coordinates.
//  * net_alpha_row: the square mesh box-filtered over the footprint in s and t, coverage
//    1 - (1 - c_s)(1 - c_t) of twine bands [0, w) every p, times the outline's coverage; 0 where a
//    corner misses the plane. net_alpha_row_interior gives the same values for a row whose every
//    corner is strictly inside the panel in front of the camera.
//  * tag_row: a pixel whose corners fall in one cell, or in cells of one value, takes that value
//    (white / black on the front, the plate on the back); a pixel an edge crosses is supersampled at
//    the antialias lattice points (bilinear in its four corner rays), coverage = hits / samples.
//  * range_row: range along each pixel-centre ray to the view's plane and its lookup-table bin
//    (Medium's), bin -1 where the plane is not in front of the camera.
// All are branch-free over the row (tag_row's edge pixels aside) and write only their outputs.
#include <algorithm>
#include <array>
#include <vector>

#include "netpen/sim/sensors/internal/row_kernel.hpp"
#include "netpen/sim/sensors/internal/scene_views.hpp"

namespace netpen::sim::internal {

inline constexpr int kMaxAntialiasSamples = 256;  // validate() bounds camera_sim.antialias_samples

// Antialiasing sample points: a rank-1 lattice of n points in the unit pixel square,
// x = (k + 0.5) / n, y = frac((k g + 0.5) / n) with g the integer nearest n / golden ratio made
// coprime to n (so every sample has its own row and column and even axis-aligned edges resolve to
// 1 / n px); n = 1 is the pixel centre. Stored as the bilinear weights of the corners 00, 10, 01, 11.
std::array<std::vector<float>, 4> antialias_weights(int n);

// Plane coordinates at one row of n pixel-corner rays (x, y, 1): u = hu.d / hn.d, t = hv.d / hn.d,
// and ok = 1 where the ray meets the plane in front of the camera (den * k > 0), else 0. Where it
// does not, u = t = 0; elsewhere they are clamped to +-limit so later float-to-int conversions stay
// defined (limit is far outside every primitive, so no drawn pixel changes). Returns how many of the
// corners are not strictly inside the extent (0, s1) x (0, t1) in front of the camera.
int plane_coords_row(const View& v, const float* kx, const float* ky, int n, float limit, float s1, float t1, float* u,
                     float* t, float* ok);

struct NetShape {
  float s1, t1;       // panel extent (m)
  float p, inv_p, w;  // mesh period and twine width (m)
};

// Fraction of [a, b] covered by twine bands [0, w) repeating every p (inv_p = 1 / p; inv_d =
// 1 / (b - a)): the box filter of the mesh over a pixel footprint, in closed form (the integral of the
// band indicator, differenced). Shifting a into [0, p) first keeps it exact in float far from the
// panel origin. A point sample when b - a is below 1e-6 p.
inline float twine_coverage(float a, float b, float p, float inv_p, float w, float inv_d) {
  const float d = b - a;
  const float n = fast_floor(a * inv_p);
  a -= n * p;
  b -= n * p;
  const float fa = std::min(a, w);
  const float m = fast_floor(b * inv_p);
  const float fb = m * w + std::min(b - m * p, w);
  const float point = (a < w) ? 1.0f : 0.0f;
  return d < 1e-6f * p ? point : (fb - fa) * inv_d;
}

// Fraction of [a, b] inside [lo, hi]; inv_d = 1 / (b - a). A point when b - a is below 1e-9; exactly 1
// when [a, b] lies inside.
inline float clamp_extent(float lo, float hi, float a, float b, float inv_d) {
  const float c = std::min(b, hi) - std::max(a, lo);
  const float r = c > 0 ? c * inv_d : 0.0f;
  const bool in_lo = a >= lo, in_hi = b <= hi;
  const float point = (in_lo & (a <= hi)) ? 1.0f : 0.0f;  // & not &&: no branch
  return b - a < 1e-9f ? point : ((in_lo & in_hi) ? 1.0f : r);
}

void net_alpha_row(const float* u0, const float* t0, const float* ok0, const float* u1, const float* t1,
                   const float* ok1, int n, const NetShape& q, float* alpha);
void net_alpha_row_interior(const float* u0, const float* t0, const float* u1, const float* t1, int n,
                            const NetShape& q, float* alpha);

struct TagRow {
  const View* v;
  const float* cells;  // 1 = white, 0 = black; padded to cell_mask + 1 entries
  int nt;              // cells across
  int cell_mask;
  float white, black, back;
  const float* w[4];  // sample weights of the corners 00, 10, 01, 11
  int samples;
};

// Premultiplied albedo and coverage of each of the n pixels, from the plane coordinates (in cells) at
// the corner rows and the corner rays themselves (x0, y0 above, x1, y1 below; n + 1 each).
void tag_row(const TagRow& q, const float* u0, const float* t0, const float* ok0, const float* u1, const float* t1,
             const float* ok1, const float* x0, const float* y0, const float* x1, const float* y1, int n,
             float* a_prem, float* alpha);

// Range along each of n pixel-centre rays (x, y, 1) (norm = |(x, y, 1)|) to the view's plane and its
// bin (bins per metre `scale`, clamped to the last of `bins`), or bin -1 where the plane is not in
// front of the camera.
void range_row(const View& v, const float* x, const float* y, const float* norm, int n, float scale, int bins,
               float* r, int* bin);

}  // namespace netpen::sim::internal
