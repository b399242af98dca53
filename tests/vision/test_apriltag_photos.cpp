// Acceptance "Real photos": netpen's detector on libapriltag's own real test photos (tag36h11) must
// reproduce the expected corners in each .txt within 0.01 px. The .txt format is libapriltag's
// test format ("id, (x y), (x y), (x y), (x y)" in libapriltag's corner order and pixel convention),
// made with quad_decimate 1 and refine_edges false. The photos live outside the repository, in
// NETPEN_SHARED_DIR/testdata/apriltag-photos; the test skips when they are absent.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "netpen/vision/tag_detector.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/common/pjpeg.h>
#include <apriltag/tag36h11.h>
}

namespace netpen::vision {
namespace {

namespace fs = std::filesystem;

struct Expected {
  int line = 0;
  int id = -1;
  std::array<Eigen::Vector2d, 4> p{};  // libapriltag order and convention
};

std::vector<Expected> read_expected(const fs::path& txt) {
  std::vector<Expected> out;
  std::ifstream in(txt);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    Expected e;
    e.line = n;
    double v[8];
    if (std::sscanf(line.c_str(), "%d, (%lf %lf), (%lf %lf), (%lf %lf), (%lf %lf)", &e.id, &v[0], &v[1], &v[2], &v[3],
                    &v[4], &v[5], &v[6], &v[7]) != 9) {
      ADD_FAILURE() << txt << ":" << n << ": cannot parse '" << line << "'";
      continue;
    }
    for (int k = 0; k < 4; ++k) e.p[k] = Eigen::Vector2d(v[2 * k], v[2 * k + 1]);
    out.push_back(e);
  }
  return out;
}

// netpen corner k is libapriltag's p[3 - k], shifted to pixel centres at integers.
std::array<Eigen::Vector2d, 4> to_apriltag_convention(const TagObservation& o) {
  std::array<Eigen::Vector2d, 4> p{};
  for (int k = 0; k < 4; ++k) p[3 - k] = o.corners_px[k] + Eigen::Vector2d::Constant(kApriltagToOpenCvPx);
  return p;
}

double max_corner_error(const std::array<Eigen::Vector2d, 4>& a, const std::array<Eigen::Vector2d, 4>& b) {
  double m = 0.0;
  for (int k = 0; k < 4; ++k) m = std::max(m, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return m;
}

// Measured deviations of Debian's libapriltag 3.3.0 from the reference files. The reference was made
// by another libapriltag version: the same photo through libapriltag 3.3 alone, decoded by its own
// JPEG decoder exactly as upstream's test_detection.c does (LibapriltagAloneShowsTheSameDeviation
// below), gives the same 0.106 px on this line and matches the other 11 lines to the file's 4
// decimals. Upstream's own test only requires 0.1 px per coordinate, and the reference file has been
// regenerated in upstream's history. Listed here (file, line, measured max error) so that the rest of
// the file is still held to 0.01 px and any new deviation fails. See docs/vision-frontend.md.
struct KnownDeviation {
  const char* file;
  int line;
  double max_px;
};
constexpr KnownDeviation kKnownDeviations[] = {{"33369213973_9d9bb4cc96_c.txt", 3, 0.11}};

const fs::path kPhotoDir = fs::path(NETPEN_SHARED_DIR) / "testdata" / "apriltag-photos";

TagDetectorParams reference_params() {
  TagDetectorParams params;
  params.family = "tag36h11";
  params.decimate = 1.0;
  params.refine_edges = false;
  params.min_area_px = 0.0;
  params.min_margin = 0.0;
  params.max_hamming = 2;  // libapriltag's default, as the reference used
  return params;
}

// The grey image libapriltag's own test decodes (pjpeg: the JPEG's luma plane, its own IDCT).
// OpenCV's IMREAD_GRAYSCALE also returns the luma plane (no RGB -> grey formula is involved) but
// through libjpeg-turbo's IDCT: the two differ by +-1 grey level on ~2 % of this photo's pixels,
// which moves corners by up to 0.0011 px. IMREAD_COLOR + cvtColor would go through RGB and move one
// tag by 0.045 px, so `netpen detect` and this test read JPEGs as grey.
ImageU8 load_like_libapriltag_test(const fs::path& jpg) {
  int err = 0;
  pjpeg_t* pj = pjpeg_create_from_file(jpg.c_str(), 0, &err);
  if (!pj) return {};
  image_u8_t* im = pjpeg_to_u8_baseline(pj);
  ImageU8 out{im->width, im->height, std::vector<std::uint8_t>(static_cast<std::size_t>(im->width) * im->height)};
  for (int y = 0; y < im->height; ++y) {
    std::copy_n(im->buf + static_cast<std::ptrdiff_t>(y) * im->stride, im->width,
                out.pixels.begin() + static_cast<std::ptrdiff_t>(y) * im->width);
  }
  image_u8_destroy(im);
  pjpeg_destroy(pj);
  return out;
}

TEST(AprilTagPhotos, CornersMatchReferenceWithinOneHundredthPixel) {
  const fs::path dir = kPhotoDir;
  if (!fs::is_directory(dir)) GTEST_SKIP() << "real AprilTag photos not found at " << dir << "; skipping";
  const TagDetector detector(reference_params());
  int files = 0, tags = 0, strict = 0;
  double worst_strict = 0.0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".txt") continue;
    fs::path jpg = entry.path();
    jpg.replace_extension(".jpg");
    ASSERT_TRUE(fs::exists(jpg)) << jpg;
    const cv::Mat img = cv::imread(jpg.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << jpg;
    const auto got = detector.detect(img);
    const auto want = read_expected(entry.path());
    ++files;
    EXPECT_EQ(got.size(), want.size()) << jpg;
    for (const auto& w : want) {
      double best = 1e9;
      for (const auto& g : got) {
        if (g.id == w.id) best = std::min(best, max_corner_error(to_apriltag_convention(g), w.p));
      }
      double tol = 0.01;
      bool known = false;
      for (const auto& k : kKnownDeviations) {
        if (entry.path().filename() == k.file && w.line == k.line) tol = k.max_px, known = true;
      }
      EXPECT_LE(best, tol) << entry.path().filename() << ":" << w.line << " id " << w.id;
      ++tags;
      if (!known) {
        ++strict;
        worst_strict = std::max(worst_strict, best);
      } else {
        std::printf("known libapriltag 3.3 deviation at %s:%d: %.4f px\n", entry.path().filename().c_str(), w.line, best);
      }
    }
  }
  ASSERT_GT(files, 0) << "no .txt files in " << dir;
  std::printf("real photos: %d files, %d tags; %d held to 0.01 px, worst %.4f px\n", files, tags, strict, worst_strict);
}

// The evidence for kKnownDeviations: libapriltag 3.3 called directly, as upstream's test does (its
// JPEG decoder, apriltag_detector_create() defaults but quad_decimate 1 and refine_edges off), and
// netpen's TagDetector on the same pixels give identical corners, and both deviate from the
// reference exactly on the listed lines.
TEST(AprilTagPhotos, LibapriltagAloneShowsTheSameDeviation) {
  const fs::path dir = kPhotoDir;
  if (!fs::is_directory(dir)) GTEST_SKIP() << "real AprilTag photos not found at " << dir << "; skipping";
  const TagDetector detector(reference_params());
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".txt") continue;
    fs::path jpg = entry.path();
    jpg.replace_extension(".jpg");
    const ImageU8 img = load_like_libapriltag_test(jpg);
    ASSERT_GT(img.width, 0) << jpg;
    apriltag_detector_t* td = apriltag_detector_create();
    apriltag_family_t* tf = tag36h11_create();
    apriltag_detector_add_family(td, tf);
    td->quad_decimate = 1;
    td->refine_edges = false;
    td->nthreads = 1;
    image_u8_t im{img.width, img.height, img.width, const_cast<std::uint8_t*>(img.pixels.data())};
    zarray_t* dets = apriltag_detector_detect(td, &im);
    std::vector<std::array<Eigen::Vector2d, 4>> raw;
    for (int i = 0; i < zarray_size(dets); ++i) {
      apriltag_detection_t* d = nullptr;
      zarray_get(dets, i, &d);
      std::array<Eigen::Vector2d, 4> p{};
      for (int k = 0; k < 4; ++k) p[k] = Eigen::Vector2d(d->p[k][0], d->p[k][1]);
      raw.push_back(p);
    }
    apriltag_detections_destroy(dets);
    apriltag_detector_destroy(td);
    tag36h11_destroy(tf);
    const auto ours = detector.detect(img);
    ASSERT_EQ(ours.size(), raw.size());
    // netpen == libapriltag alone, to rounding.
    for (const auto& o : ours) {
      double best = 1e9;
      for (const auto& r : raw) best = std::min(best, max_corner_error(to_apriltag_convention(o), r));
      EXPECT_LE(best, 1e-9);
    }
    // libapriltag alone against the reference: 4-decimal rounding except on the listed lines.
    for (const auto& w : read_expected(entry.path())) {
      double best = 1e9;
      for (const auto& r : raw) best = std::min(best, max_corner_error(r, w.p));
      bool known = false;
      for (const auto& k : kKnownDeviations) known |= entry.path().filename() == k.file && w.line == k.line;
      if (known) {
        EXPECT_GT(best, 0.05) << "libapriltag now reproduces " << entry.path().filename() << ":" << w.line
                              << "; remove it from kKnownDeviations";
      } else {
        EXPECT_LE(best, 0.5e-4 + 1e-9) << entry.path().filename() << ":" << w.line;
      }
    }
  }
}

}  // namespace
}  // namespace netpen::vision
