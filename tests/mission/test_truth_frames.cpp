// truth_frames.csv (evaluation only, beside a survey recording): write -> read returns the poses,
// and a damaged file is an error naming the file and line.
#include <filesystem>
#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/mission/survey.hpp"

namespace netpen::mission {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::filesystem::path& p) {
  try {
    read_truth_frames(p);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(TruthFrames, RoundTripAndDamagedFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "netpen_test_truth_frames";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  SurveyResult r;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 50; ++i) {
    DetectionFrame f;
    f.capture_stamp = from_seconds(0.05 * i);
    r.recording.frames.push_back(f);
    r.truth_X_WB.push_back(make_pose(rotation_from_rpy(0.1 * u(rng), 0.1 * u(rng), u(rng)),
                                      Eigen::Vector3d(u(rng), u(rng), u(rng))));
  }
  const auto path = dir / "truth_frames.csv";
  write_truth_frames(path, r);
  const std::vector<Pose3> back = read_truth_frames(path);
  ASSERT_EQ(back.size(), r.truth_X_WB.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    // %.17g round-trips the numbers; the rotation goes through a quaternion.
    EXPECT_EQ(back[i].translation(), r.truth_X_WB[i].translation());
    EXPECT_LT((back[i].linear() - r.truth_X_WB[i].linear()).norm(), 1e-14);
  }
  const std::string good = io::read_file(path);
  const std::string header = good.substr(0, good.find('\n') + 1);
  io::write_file_atomic(path, header + "0,0,1,2,3,0,0,0,1\n2,5,1,2,3,0,0,0,1\n");
  EXPECT_THAT(error_of(path), HasSubstr("truth_frames.csv:3: frame 2"));
  io::write_file_atomic(path, header + "0,0,1,2,3,0,0,0,2\n");
  EXPECT_THAT(error_of(path), HasSubstr("truth_frames.csv:2: quaternion is not unit"));
  io::write_file_atomic(path, header + "0,0,1,2\n");
  EXPECT_THAT(error_of(path), HasSubstr("truth_frames.csv:2"));
  io::write_file_atomic(path, "a,b\n1,2\n");
  EXPECT_THAT(error_of(path), HasSubstr("truth_frames.csv:1: expected the header"));
  EXPECT_THAT(error_of(dir / "missing.csv"), HasSubstr("missing.csv"));
}

}  // namespace
}  // namespace netpen::mission
