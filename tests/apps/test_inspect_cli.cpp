// `netpen inspect` end to end (the real binary): a folder with rendered net frames, one of them with
// a hole, an unreadable file and a flat frame; the JSON Lines, the summary and the annotated PNG.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../common/cli_run.hpp"
#include "../inspect/synthetic_net.hpp"

namespace {

namespace fs = std::filesystem;
using netpen::testing_cli::run_netpen;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("netpen_inspect_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(InspectCli, FolderGivesOneLinePerFrameSkipsUnreadableAndAnnotates) {
  const fs::path in = fresh_dir("in"), out = fresh_dir("out");
  netpen::inspect::testing::SyntheticNet net;
  cv::imwrite((in / "a_clean.png").string(), net.draw());
  cv::imwrite((in / "b_torn.png").string(), net.draw({{20, 15, 0}}));
  cv::imwrite((in / "c_flat.png").string(), cv::Mat(480, 640, CV_8U, cv::Scalar(100)));
  std::ofstream((in / "d_broken.png").string()) << "not a png";
  const auto r = run_netpen("inspect '" + in.string() + "' --out '" + out.string() + "' --annotate");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("d_broken.png: cannot read image"), std::string::npos) << r.out;
  std::ifstream jl(out / "detections.jsonl");
  std::string line;
  std::vector<nlohmann::json> frames;
  while (std::getline(jl, line)) frames.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0]["source"], "a_clean.png");
  EXPECT_TRUE(frames[0]["net_resolved"].get<bool>());
  EXPECT_TRUE(frames[0]["detections"].empty());
  ASSERT_EQ(frames[1]["detections"].size(), 1u);
  EXPECT_EQ(frames[1]["detections"][0]["kind"], "torn_twine");
  EXPECT_GT(frames[1]["detections"][0]["outline_px"].size(), 3u);
  EXPECT_TRUE(frames[2]["rejected"].get<bool>());
  const auto sum = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  EXPECT_EQ(sum["frames"], 3);
  EXPECT_EQ(sum["frames_rejected"], 1);
  EXPECT_EQ(sum["unreadable"], 1);
  EXPECT_EQ(sum["detections"]["torn_twine"], 1);
  EXPECT_EQ(sum["annotated"], 1);
  EXPECT_TRUE(fs::exists(out / "annotated" / "000001.png"));
  fs::remove_all(in);
  fs::remove_all(out);
}

TEST(InspectCli, ErrorsAPersonCanActOn) {
  const fs::path out = fresh_dir("err");
  auto r = run_netpen("inspect /no/such/folder --out '" + out.string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("/no/such/folder: no such file or directory"), std::string::npos) << r.out;
  const fs::path in = fresh_dir("empty");
  r = run_netpen("inspect '" + in.string() + "' --out '" + out.string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("no images in this folder"), std::string::npos) << r.out;
  r = run_netpen("inspect '" + in.string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--out DIR is required"), std::string::npos) << r.out;
  std::ofstream((in / "bad.yaml").string()) << "inspector:\n  hole_min_ratio: 0.5\n";
  r = run_netpen("inspect '" + in.string() + "' --out '" + out.string() + "' --config '" + (in / "bad.yaml").string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("bad.yaml:2: inspector.hole_min_ratio"), std::string::npos) << r.out;
  r = run_netpen("inspect --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--annotate"), std::string::npos);
  fs::remove_all(in);
  fs::remove_all(out);
}

}  // namespace
