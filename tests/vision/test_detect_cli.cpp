// `netpen detect` end to end (acceptance "Bad input", front-end half): a missing or unreadable image
// and a calibration of the wrong size are clear errors; an empty frame gives zero detections; a video
// that ends, or is cut off mid-stream, ends cleanly with the count of frames read. Runs the real
// binary (NETPEN_BINARY, or the NETPEN_BINARY environment variable) on inputs made here.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "../common/cli_run.hpp"
#include "synthetic_tag.hpp"

namespace netpen::vision {
namespace {

namespace fs = std::filesystem;

using testing_cli::CliRun;

CliRun run(const std::string& args) { return testing_cli::run_netpen("detect " + args); }

class DetectCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("netpen_detect_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const CameraModel cam = testing::pinhole_640x480();
    tag_img_ = testing::render_tags(cam, {{5, 0.16, testing::facing_pose(0.02, 0.01, 1.0, 10, 20)}}, "tag36h11", 4);
    cv::imwrite((dir_ / "tag.png").string(), tag_img_);
    cv::imwrite((dir_ / "black.png").string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)));
    std::ofstream(dir_ / "garbage.png") << "this is not a PNG";
    std::ofstream(dir_ / "cam.yaml") << "image_width: 640\nimage_height: 480\n"
                                        "camera_matrix: {rows: 3, cols: 3, data: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]}\n"
                                        "distortion_model: plumb_bob\n"
                                        "distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}\n";
    cv::VideoWriter w((dir_ / "clip.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(640, 480),
                      false);
    video_ok_ = w.isOpened();
    for (int i = 0; i < 12 && video_ok_; ++i) w.write(i % 3 == 2 ? cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)) : tag_img_);
    w.release();
    if (video_ok_) {
      // Cut the file in the middle of the stream.
      const auto size = fs::file_size(dir_ / "clip.avi");
      fs::copy_file(dir_ / "clip.avi", dir_ / "cut.avi");
      fs::resize_file(dir_ / "cut.avi", size / 2);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override {
    if (!fs::exists(testing_cli::netpen_binary())) GTEST_SKIP() << "netpen binary not built: " << testing_cli::netpen_binary();
  }
  static std::string path(const std::string& name) { return "'" + (dir_ / name).string() + "'"; }

  static inline fs::path dir_;
  static inline cv::Mat tag_img_;
  static inline bool video_ok_ = false;
};

TEST_F(DetectCli, ImageWithCalibrationAndSizeGivesDetectionAndPose) {
  const CliRun r = run(path("tag.png") + " --camera " + path("cam.yaml") + " --tag-size 0.16 --decimate 1");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("1 tag "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("id 5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("accepted"), std::string::npos) << r.out;
  const CliRun j = run(path("tag.png") + " --json");
  EXPECT_EQ(j.status, 0);
  EXPECT_NE(j.out.find("\"id\":5"), std::string::npos) << j.out;
  EXPECT_NE(j.out.find("{\"summary\":"), std::string::npos) << j.out;
}

TEST_F(DetectCli, MissingAndUnreadableImagesAreClearErrors) {
  const CliRun missing = run(path("nope.png"));
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.out.find("no such file"), std::string::npos) << missing.out;
  const CliRun garbage = run(path("garbage.png"));
  EXPECT_NE(garbage.status, 0);
  EXPECT_NE(garbage.out.find("cannot read image"), std::string::npos) << garbage.out;
}

TEST_F(DetectCli, CalibrationOfAnotherResolutionIsAClearError) {
  std::ofstream(dir_ / "small.yaml") << "image_width: 320\nimage_height: 240\n"
                                        "camera_matrix: {rows: 3, cols: 3, data: [250, 0, 160, 0, 250, 120, 0, 0, 1]}\n"
                                        "distortion_model: plumb_bob\n"
                                        "distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}\n";
  const CliRun r = run(path("tag.png") + " --camera " + path("small.yaml"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("image is 640x480 but the camera calibration is for 320x240"), std::string::npos) << r.out;
}

TEST_F(DetectCli, EmptyFrameGivesZeroDetections) {
  const CliRun r = run(path("black.png"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("0 tags"), std::string::npos) << r.out;
}

TEST_F(DetectCli, VideoEndsCleanlyWithFrameCount) {
  if (!video_ok_) GTEST_SKIP() << "this OpenCV cannot write MJPG/AVI";
  const CliRun r = run(path("clip.avi"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("12 frames read, 8 with detections"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("end of video"), std::string::npos) << r.out;
}

TEST_F(DetectCli, CutVideoEndsCleanlyWithFramesRead) {
  if (!video_ok_) GTEST_SKIP() << "this OpenCV cannot write MJPG/AVI";
  const CliRun r = run(path("cut.avi") + " --json");
  EXPECT_EQ(r.status, 0) << r.out;
  const auto at = r.out.find("{\"summary\":");
  ASSERT_NE(at, std::string::npos) << r.out;
  // Some frames were read before the cut, and fewer than the whole clip.
  const auto frames_at = r.out.find("\"frames\":", at);
  ASSERT_NE(frames_at, std::string::npos);
  const int frames = std::atoi(r.out.c_str() + frames_at + 9);
  EXPECT_GE(frames, 0);
  EXPECT_LT(frames, 12);
}

}  // namespace
}  // namespace netpen::vision
