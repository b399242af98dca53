// `netpen map --bag`: TagSLAM's test_1 detections bag (its real MIT-detector detections) mapped through
// the bag seam, against TagSLAM's own result (reference_tags.yaml): the distances between tag centres
// do not depend on the gauge, so they compare without any alignment.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <map>

#include "../common/cli_run.hpp"
#include "bag_test_util.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/mapping/recording.hpp"
#include "netpen/mapping/tag_map.hpp"

namespace netpen::bag {
namespace {

using namespace testing;

TEST(MapFromBag, TagslamTest1MatchesTagslamsTagDistances) {
  if (!fs::exists(tagslam_dir())) GTEST_SKIP() << tagslam_dir() << " is absent";
  const fs::path dir = temp_dir("map");
  const fs::path bag = tagslam_bag("test_1", dir);
  // test_1/cameras.yaml (Kalibr with TagSLAM's keys) as a netpen camera file.
  const YAML::Node k = YAML::LoadFile((tagslam_dir() / "test_1" / "cameras.yaml").string())["cam0"];
  vision::CameraIntrinsics in;
  in.width_px = k["resolution"][0].as<int>(), in.height_px = k["resolution"][1].as<int>();
  in.fx = k["intrinsics"][0].as<double>(), in.fy = k["intrinsics"][1].as<double>();
  in.cx = k["intrinsics"][2].as<double>(), in.cy = k["intrinsics"][3].as<double>();
  ASSERT_EQ(k["distortion_model"].as<std::string>(), "equidistant");
  in.model = vision::DistortionModel::kEquidistant;
  in.distortion = k["distortion_coeffs"].as<std::vector<double>>();
  io::write_file_atomic(dir / "cam0.yaml", mapping::format_camera_yaml(vision::CameraModel(in), "cam0"));

  const auto r = testing_cli::run_netpen("map --bag " + bag.string() + " --detections-topic /pg_16061245/tags --camera " +
                                         (dir / "cam0.yaml").string() + " --tag-size 0.225 --out " + (dir / "map.yaml").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("269 detection frames from 1 topic(s)"), std::string::npos) << r.out;
  const mapping::TagMap map = mapping::load_tag_map(dir / "map.yaml");
  const YAML::Node ref = YAML::LoadFile((tagslam_dir() / "test_1" / "reference_tags.yaml").string());
  std::map<int, Eigen::Vector3d> want;
  for (const auto& t : ref) {
    const auto p = t.second["position"].as<std::vector<double>>();
    want[t.first.as<int>()] = {p[0], p[1], p[2]};
  }
  ASSERT_EQ(want.size(), 4u);
  ASSERT_EQ(map.tag_count(), 4u) << r.out;
  double worst = 0;
  for (const auto& [a, pa] : want) {
    for (const auto& [b, pb] : want) {
      if (b <= a) continue;
      ASSERT_TRUE(map.find(a) && map.find(b));
      const double got = (map.find(a)->X_WT.translation() - map.find(b)->X_WT.translation()).norm();
      worst = std::max(worst, std::abs(got - (pa - pb).norm()));
    }
  }
  // TagSLAM and netpen agree to about a millimetre on this case (issue 16); 5 mm is far below what a
  // wrong corner order or a wrong camera would give.
  EXPECT_LT(worst, 0.005) << r.out;
  std::printf("largest tag-distance difference to TagSLAM: %.2f mm\n", 1e3 * worst);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace netpen::bag
