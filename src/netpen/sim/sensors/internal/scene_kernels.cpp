#include "netpen/sim/sensors/internal/scene_kernels.hpp"

#include <cmath>
#include <numeric>

namespace netpen::sim::internal {

std::array<std::vector<float>, 4> antialias_weights(int n) {
  std::array<std::vector<float>, 4> w;
  int g = std::max(1, static_cast<int>(std::lround(n / 1.6180339887)));
  while (std::gcd(g, n) != 1) ++g;
  for (int k = 0; k < n; ++k) {
    const float ox = (k + 0.5f) / n;
    const float oy = n == 1 ? 0.5f : ((k * g) % n + 0.5f) / n;
    w[0].push_back((1 - ox) * (1 - oy));
    w[1].push_back(ox * (1 - oy));
    w[2].push_back((1 - ox) * oy);
    w[3].push_back(ox * oy);
  }
  return w;
}

NETPEN_VECTOR_CLONES int plane_coords_row(const View& v, const float* __restrict kx, const float* __restrict ky, int n,
                                          float limit, float s1, float t1, float* __restrict u, float* __restrict t,
                                          float* __restrict ok) {
  const float a0 = v.hu[0], a1 = v.hu[1], a2 = v.hu[2];
  const float b0 = v.hv[0], b1 = v.hv[1], b2 = v.hv[2];
  const float n0 = v.hn[0], n1 = v.hn[1], n2 = v.hn[2], k = v.k;
  int outside = 0;  // an integer sum so that the test vectorises
  for (int i = 0; i < n; ++i) {
    const float x = kx[i], y = ky[i];
    const float den = n0 * x + n1 * y + n2;
    const float inv = 1.0f / den;
    const float uu = std::min(std::max((a0 * x + a1 * y + a2) * inv, -limit), limit);
    const float tt = std::min(std::max((b0 * x + b1 * y + b2) * inv, -limit), limit);
    const bool good = den * k > 0;
    const float us = good ? uu : 0.0f, ts = good ? tt : 0.0f;
    u[i] = us;
    t[i] = ts;
    ok[i] = good ? 1.0f : 0.0f;
    const bool in = good & (us > 0) & (us < s1) & (ts > 0) & (ts < t1);
    outside += in ? 0 : 1;
  }
  return outside;
}

NETPEN_VECTOR_CLONES void range_row(const View& v, const float* __restrict x, const float* __restrict y,
                                    const float* __restrict norm, int n, float scale, int bins, float* __restrict r,
                                    int* __restrict bin) {
  const float n0 = v.hn[0], n1 = v.hn[1], n2 = v.hn[2], k = v.k, last = static_cast<float>(bins - 1);
  for (int i = 0; i < n; ++i) {
    const float den = n0 * x[i] + n1 * y[i] + n2;
    const float z = k / den;
    const float rr = z * norm[i];
    const bool front = z > 0;
    const float f = front ? std::min(rr * scale, last) : 0.0f;
    r[i] = rr;
    bin[i] = front ? static_cast<int>(f) : -1;
  }
}

NETPEN_VECTOR_CLONES void net_alpha_row_interior(const float* __restrict u0, const float* __restrict t0,
                                                 const float* __restrict u1, const float* __restrict t1, int n,
                                                 const NetShape& q, float* __restrict alpha) {
  const float p = q.p, inv_p = q.inv_p, w = q.w, eps = 1e-6f * q.p;
  // twine_coverage with truncation for floor (valid for a, b >= 0).
  const auto cover = [=](float a, float b) {
    const float d = b - a;
    const float inv_d = 1.0f / std::max(d, 1e-30f);
    const float nn = static_cast<float>(static_cast<int>(a * inv_p));
    a -= nn * p;
    b -= nn * p;
    const float fa = std::min(a, w);
    const float m = static_cast<float>(static_cast<int>(b * inv_p));
    const float fb = m * w + std::min(b - m * p, w);
    const float point = (a < w) ? 1.0f : 0.0f;
    return d < eps ? point : (fb - fa) * inv_d;
  };
  for (int i = 0; i < n; ++i) {
    const float smin = std::min(std::min(u0[i], u0[i + 1]), std::min(u1[i], u1[i + 1]));
    const float smax = std::max(std::max(u0[i], u0[i + 1]), std::max(u1[i], u1[i + 1]));
    const float tmin = std::min(std::min(t0[i], t0[i + 1]), std::min(t1[i], t1[i + 1]));
    const float tmax = std::max(std::max(t0[i], t0[i + 1]), std::max(t1[i], t1[i + 1]));
    const float cs = cover(smin, smax);
    const float ct = cover(tmin, tmax);
    alpha[i] = 1 - (1 - cs) * (1 - ct);
  }
}

NETPEN_VECTOR_CLONES void net_alpha_row(const float* __restrict u0, const float* __restrict t0,
                                        const float* __restrict ok0, const float* __restrict u1,
                                        const float* __restrict t1, const float* __restrict ok1, int n,
                                        const NetShape& q, float* __restrict alpha) {
  for (int i = 0; i < n; ++i) {
    const float smin = std::min(std::min(u0[i], u0[i + 1]), std::min(u1[i], u1[i + 1]));
    const float smax = std::max(std::max(u0[i], u0[i + 1]), std::max(u1[i], u1[i + 1]));
    const float tmin = std::min(std::min(t0[i], t0[i + 1]), std::min(t1[i], t1[i + 1]));
    const float tmax = std::max(std::max(t0[i], t0[i + 1]), std::max(t1[i], t1[i + 1]));
    const float ok = ok0[i] * ok0[i + 1] * ok1[i] * ok1[i + 1];
    // One division per axis, shared by the outline and the mesh.
    const float inv_ds = 1.0f / std::max(smax - smin, 1e-30f), inv_dt = 1.0f / std::max(tmax - tmin, 1e-30f);
    const float ext = clamp_extent(0, q.s1, smin, smax, inv_ds) * clamp_extent(0, q.t1, tmin, tmax, inv_dt);
    const float cs = twine_coverage(smin, smax, q.p, q.inv_p, q.w, inv_ds);
    const float ct = twine_coverage(tmin, tmax, q.p, q.inv_p, q.w, inv_dt);
    const float a = ext * (1 - (1 - cs) * (1 - ct));
    const bool inside = (ok > 0.5f) & (smax > 0) & (smin < q.s1) & (tmax > 0) & (tmin < q.t1) & (ext > 0);
    alpha[i] = inside ? a : 0.0f;
  }
}

NETPEN_VECTOR_CLONES void tag_row(const TagRow& q, const float* __restrict u0, const float* __restrict t0,
                                  const float* __restrict ok0, const float* __restrict u1,
                                  const float* __restrict t1, const float* __restrict ok1,
                                  const float* __restrict x0, const float* __restrict y0,
                                  const float* __restrict x1, const float* __restrict y1, int n,
                                  float* __restrict a_prem, float* __restrict alpha) {
  const View& v = *q.v;
  const float total = static_cast<float>(q.nt);
  const int nt = q.nt;
  const float* __restrict cells = q.cells;
  const float* __restrict w00 = q.w[0];
  const float* __restrict w10 = q.w[1];
  const float* __restrict w01 = q.w[2];
  const float* __restrict w11 = q.w[3];
  const int ns = q.samples, cell_mask = q.cell_mask;
  // Loop invariants in locals, so that GCC sees they do not alias the outputs.
  const float hn0 = v.hn[0], hn1 = v.hn[1], hn2 = v.hn[2], hu0 = v.hu[0], hu1 = v.hu[1], hu2 = v.hu[2];
  const float hv0 = v.hv[0], hv1 = v.hv[1], hv2 = v.hv[2], k = v.k;
  const float inv_n = 1.0f / static_cast<float>(q.samples);
  for (int i = 0; i < n; ++i) {
    a_prem[i] = 0;
    alpha[i] = 0;
    const bool all_ok = ok0[i] > 0 && ok0[i + 1] > 0 && ok1[i] > 0 && ok1[i + 1] > 0;
    if (all_ok) {
      const float umin = std::min(std::min(u0[i], u0[i + 1]), std::min(u1[i], u1[i + 1]));
      const float umax = std::max(std::max(u0[i], u0[i + 1]), std::max(u1[i], u1[i + 1]));
      const float vmin = std::min(std::min(t0[i], t0[i + 1]), std::min(t1[i], t1[i + 1]));
      const float vmax = std::max(std::max(t0[i], t0[i + 1]), std::max(t1[i], t1[i + 1]));
      if (umax < 0 || vmax < 0 || umin >= total || vmin >= total) continue;  // outside the tag
      const bool inside = umin >= 0 && vmin >= 0 && umax < total && vmax < total;
      if (inside && v.front) {
        // Inside the tag: a footprint over cells that all have one value needs no sampling (the cell
        // edges it crosses separate equal bits).
        const int cu0 = static_cast<int>(umin), cu1 = static_cast<int>(umax);
        const int cv0 = static_cast<int>(vmin), cv1 = static_cast<int>(vmax);
        const float a = cells[cv0 * nt + cu0];
        bool uniform;
        if (cu1 - cu0 <= 1 && cv1 - cv0 <= 1) {  // the usual case (cells larger than pixels): no loop
          uniform = (cells[cv0 * nt + cu1] == a) & (cells[cv1 * nt + cu0] == a) & (cells[cv1 * nt + cu1] == a);
        } else {
          uniform = true;
          for (int cv = cv0; cv <= cv1 && uniform; ++cv)
            for (int cu = cu0; cu <= cu1; ++cu) uniform = uniform && cells[cv * nt + cu] == a;
        }
        if (uniform) {
          a_prem[i] = a > 0 ? q.white : q.black;
          alpha[i] = 1;
          continue;
        }
      } else if (inside && fast_floor(umin) == fast_floor(umax) && fast_floor(vmin) == fast_floor(vmax)) {
        a_prem[i] = q.back;  // the back plate
        alpha[i] = 1;
        continue;
      }
    } else if (!(ok0[i] > 0 || ok0[i + 1] > 0 || ok1[i] > 0 || ok1[i + 1] > 0)) {
      continue;
    }
    // An edge crosses this pixel: supersample its rays (bilinear in the four corner rays). Coverage and
    // cell index of each sample go to small arrays in a branch-free loop, then are counted in integers:
    // both loops vectorise (a float sum would not without reassociation, and GCC 12 vectorises neither
    // a lookup indexed straight from float conversions nor float-compare masks that select ints).
    const float x00 = x0[i], x10 = x0[i + 1], x01 = x1[i], x11 = x1[i + 1];
    const float y00 = y0[i], y10 = y0[i + 1], y01 = y1[i], y11 = y1[i + 1];
    float cov_s[kMaxAntialiasSamples];
    int cell_s[kMaxAntialiasSamples];
    for (int s = 0; s < ns; ++s) {
      const float x = w00[s] * x00 + w10[s] * x10 + w01[s] * x01 + w11[s] * x11;
      const float y = w00[s] * y00 + w10[s] * y10 + w01[s] * y01 + w11[s] * y11;
      const float den = hn0 * x + hn1 * y + hn2;
      const float u = (hu0 * x + hu1 * y + hu2) / den;
      const float w = (hv0 * x + hv1 * y + hv2) / den;
      const bool cov = (den * k > 0) & (u >= 0) & (u < total) & (w >= 0) & (w < total);
      // Clamped before the conversion so that rays off the tag stay defined.
      cell_s[s] = static_cast<int>(cov ? w : 0.0f) * nt + static_cast<int>(cov ? u : 0.0f);
      cov_s[s] = cov ? 1.0f : 0.0f;
    }
    // The mask is a no-op (the table is padded to a power of two); it bounds the index, which GCC
    // needs to vectorise the lookup.
    int hits_i = 0, whites_i = 0;
    for (int s = 0; s < ns; ++s) {
      hits_i += static_cast<int>(cov_s[s]);
      whites_i += static_cast<int>(cov_s[s] * cells[cell_s[s] & cell_mask]);
    }
    const float hits = static_cast<float>(hits_i), whites = static_cast<float>(whites_i);
    const float albedo_sum = v.front ? whites * q.white + (hits - whites) * q.black : hits * q.back;
    a_prem[i] = albedo_sum * inv_n;
    alpha[i] = hits * inv_n;
  }
}

}  // namespace netpen::sim::internal
