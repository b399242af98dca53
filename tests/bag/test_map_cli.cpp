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
  std::map<int, Eigen::Matrix3d> want_R;
  for (const auto& t : ref) {
    const auto p = t.second["position"].as<std::vector<double>>();
    const auto q = t.second["quaternion_xyzw"].as<std::vector<double>>();
    want[t.first.as<int>()] = {p[0], p[1], p[2]};
    want_R[t.first.as<int>()] = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  }
  ASSERT_EQ(want.size(), 4u);
  ASSERT_EQ(map.tag_count(), 4u) << r.out;
  // Distances between centres, and each tag's orientation seen from another tag (R_TaTb = R_WTa^T R_WTb):
  // both free of the gauge and of the world frame (NED or ENU); the second catches a mirrored corner order,
  // which leaves the centres where they are.
  double worst = 0, worst_deg = 0;
  for (const auto& [a, pa] : want) {
    for (const auto& [b, pb] : want) {
      if (b <= a) continue;
      ASSERT_TRUE(map.find(a) && map.find(b));
      const double got = (map.find(a)->X_WT.translation() - map.find(b)->X_WT.translation()).norm();
      worst = std::max(worst, std::abs(got - (pa - pb).norm()));
      const Eigen::Matrix3d R_got = map.find(a)->X_WT.linear().transpose() * map.find(b)->X_WT.linear();
      const Eigen::Matrix3d R_want = want_R[a].transpose() * want_R[b];
      worst_deg = std::max(worst_deg, Eigen::AngleAxisd(R_want.transpose() * R_got).angle() * 180.0 / 3.14159265358979323846);
    }
  }
  EXPECT_LT(worst_deg, 1.0) << r.out;  // a mirrored corner order gives 31 deg here
  std::printf("largest relative-orientation difference to TagSLAM: %.3f deg\n", worst_deg);
  // TagSLAM and netpen agree to about a millimetre on this case (issue 16); 5 mm is far below what a
  // wrong corner order or a wrong camera would give.
  EXPECT_LT(worst, 0.005) << r.out;
  std::printf("largest tag-distance difference to TagSLAM: %.2f mm\n", 1e3 * worst);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace netpen::bag
