#pragma once
// A synthetic net image for the inspector's tests, drawn independently of the renderer: a square
// mesh of twine bands (pitch, width in pixels) over a uniform background, with Gaussian noise, and
// the three kinds of damage drawn by hand: a torn twine (one segment between two knots cleared), a
// hole (every segment whose midpoint lies in a disc cleared) and fouling (the twine thickened to
// cover a fraction of each mesh inside a disc, darker).
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "netpen/core/msgs.hpp"

namespace netpen::inspect::testing {

struct SyntheticNet {
  int width = 640, height = 480;
  int pitch_px = 12;     // twine centre to centre
  int twine_px = 2;      // twine width
  int offset_px = 3;     // first twine's left/top edge
  double background = 170.0, twine = 90.0, noise_sigma = 2.0;
  std::uint32_t seed = 1;

  // Segment (i, j, horizontal): the twine from knot (i, j) to knot (i + 1, j) (horizontal) or to
  // (i, j + 1) (vertical); knot (i, j) covers x in [offset + i * pitch, + twine).
  cv::Mat draw(const std::vector<cv::Vec3i>& removed = {}, double foul_cx = -1, double foul_cy = -1,
               double foul_r = 0, double foul_cover = 0) const {
    cv::Mat m(height, width, CV_64F, cv::Scalar(background));
    for (int x = offset_px; x < width; x += pitch_px) cv::rectangle(m, cv::Rect(x, 0, twine_px, height), twine, cv::FILLED);
    for (int y = offset_px; y < height; y += pitch_px) cv::rectangle(m, cv::Rect(0, y, width, twine_px), twine, cv::FILLED);
    for (const auto& s : removed) {
      const int x0 = offset_px + s[0] * pitch_px, y0 = offset_px + s[1] * pitch_px;
      if (s[2] != 0)
        cv::rectangle(m, cv::Rect(x0 + twine_px, y0, pitch_px - twine_px, twine_px), background, cv::FILLED);
      else
        cv::rectangle(m, cv::Rect(x0, y0 + twine_px, twine_px, pitch_px - twine_px), background, cv::FILLED);
    }
    if (foul_r > 0) {
      // Each mesh inside the disc: its opening shrinks so that `foul_cover` of it is covered.
      const int open = pitch_px - twine_px;
      const int keep = static_cast<int>(std::lround(open * std::sqrt(1.0 - foul_cover)));
      for (int y = offset_px + twine_px; y < height; y += pitch_px)
        for (int x = offset_px + twine_px; x < width; x += pitch_px) {
          const double cx = x + 0.5 * open, cy = y + 0.5 * open;
          if (std::hypot(cx - foul_cx, cy - foul_cy) > foul_r) continue;
          cv::rectangle(m, cv::Rect(x - twine_px, y - twine_px, pitch_px + twine_px, pitch_px + twine_px), twine - 20, cv::FILLED);
          const int pad = (open - keep) / 2;
          if (keep > 0) cv::rectangle(m, cv::Rect(x + pad, y + pad, keep, keep), background, cv::FILLED);
        }
    }
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, noise_sigma);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) m.at<double>(y, x) += n(rng);
    cv::Mat u8;
    m.convertTo(u8, CV_8U);
    return u8;
  }
  // Centre of the mesh opening right of / below knot (i, j).
  cv::Point2d opening_centre(int i, int j) const {
    const double c = offset_px + twine_px + 0.5 * (pitch_px - twine_px);
    return {c + i * pitch_px - 0.5, c + j * pitch_px - 0.5};
  }
};

inline ImageU8 to_image(const cv::Mat& m) {
  ImageU8 im;
  im.width = m.cols;
  im.height = m.rows;
  im.pixels.assign(m.datastart, m.dataend);
  return im;
}

}  // namespace netpen::inspect::testing
