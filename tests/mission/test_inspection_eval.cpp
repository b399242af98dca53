// The inspection's evaluation against truth: findings placed on a believed net that is shifted from
// the world's are matched to the world's damage in the world's net frame.
#include <gtest/gtest.h>

#include "netpen/mission/inspection_eval.hpp"

namespace netpen::mission {
namespace {

// A camera 1.5 m inside panel 0 of a square net, looking at it; detections where the net points are.
void see(findings::FindingMapper& m, const NetFrame& net, const vision::CameraModel& cam, double x, Time t,
         const std::vector<std::pair<Eigen::Vector2d, NetDamageKind>>& points) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  findings::CameraPoseEstimate pose;
  pose.X_WC = make_pose(R, Eigen::Vector3d(x, 1.5, 3.0));
  pose.covariance = Matrix6d::Identity() * 1e-6;
  inspect::FrameInspection in;
  in.stamp = t;
  in.net_resolved = true;
  for (const auto& [ad, kind] : points) {
    Eigen::Vector2d px;
    if (!cam.project(pose.X_WC.inverse() * net.point_W_m(ad.x(), ad.y()), &px) || !cam.in_image(px)) continue;
    inspect::ImageDetection d;
    d.kind = kind;
    d.centroid_px = px;
    d.score = 0.5;
    in.detections.push_back(d);
  }
  m.add_frame(in, pose, cv::Mat());
}

TEST(InspectionEval, MatchesInTheWorldsNetFrame) {
  // Believed net: the world's shifted 0.2 m along +x (so believed arc = world arc - 0.2 on panel 0).
  const NetFrame world({{0.0, 0.0}, {10.0, 0.0}, {10.0, 10.0}, {0.0, 10.0}}, 0.0, 8.0);
  const NetFrame believed({{0.2, 0.0}, {10.2, 0.0}, {10.2, 10.0}, {0.2, 10.0}}, 0.0, 8.0);
  vision::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 400.0;
  k.cx = 319.5;
  k.cy = 239.5;
  const vision::CameraModel cam(k);
  findings::FindingsParams params;
  findings::FindingMapper m(params, cam, believed, 2.0, 4.0);
  // Points given in the believed frame: a hole at believed arc 4.8 (= world point x 5.0), a torn
  // twine at 6.0 (x 6.2), fouling at 7.0 (x 7.2) and a false hole at 2.0 (x 2.2).
  for (int i = 0; i < 40; ++i)
    see(m, believed, cam, 1.5 + 0.17 * i, Time{i} * 100'000'000,
        {{{4.8, 3.1}, NetDamageKind::kHole},
         {{6.0, 2.5}, NetDamageKind::kTornTwine},
         {{7.0, 3.5}, NetDamageKind::kFouling},
         {{2.0, 3.0}, NetDamageKind::kHole}});
  std::vector<sim::NetDamage> truth(5);
  truth[0] = {1, NetDamageKind::kHole, 5.05, 3.1, 0.12, 0.0, 1.0};        // 5 cm from the finding along the net
  truth[1] = {2, NetDamageKind::kTornTwine, 6.2, 2.45, 0.05, 0.0, 1.0};   // 5 cm in depth
  truth[2] = {3, NetDamageKind::kFouling, 7.2, 3.5, 0.5, 0.0, 0.6};
  truth[3] = {4, NetDamageKind::kHole, 9.0, 3.0, 0.03, 0.0, 1.0};         // never seen: missed
  truth[4] = {5, NetDamageKind::kFouling, 2.2, 3.0, 0.3, 0.0, 0.6};       // a fouling patch where a hole was found: no match
  const InspectionEvalParams ep;
  const InspectionEval ev = evaluate_inspection(m, world, truth, ep);
  ASSERT_EQ(ev.findings, 4);
  EXPECT_EQ(ev.false_findings, 1);
  ASSERT_EQ(ev.matches.size(), 5u);
  EXPECT_GE(ev.matches[0].finding_id, 1);
  EXPECT_NEAR(ev.matches[0].arc_error_m, -0.05, 1e-3);
  EXPECT_NEAR(ev.matches[0].depth_error_m, 0.0, 1e-3);
  EXPECT_NEAR(ev.matches[1].arc_error_m, 0.0, 1e-3);
  EXPECT_NEAR(ev.matches[1].depth_error_m, 0.05, 1e-3);
  EXPECT_GE(ev.matches[2].finding_id, 1);
  EXPECT_EQ(ev.matches[3].finding_id, -1);
  EXPECT_EQ(ev.matches[4].finding_id, -1);
  const auto j = ev.to_json(ep, 0.5);
  EXPECT_EQ(j["recall"]["hole"]["truth"], 2);
  EXPECT_EQ(j["recall"]["hole"]["found"], 1);
  EXPECT_EQ(j["recall"]["hole"]["by_size"]["lt_4cm"]["found"], 0);
  EXPECT_EQ(j["recall"]["hole"]["by_size"]["7.5_30cm"]["found"], 1);
  EXPECT_EQ(j["recall"]["torn_twine"]["by_size"]["4_7.5cm"]["recall"], 1.0);
  EXPECT_NEAR(j["position_error"]["along_net_m"]["max"].get<double>(), 0.05, 1e-3);
  EXPECT_NEAR(j["false_per_100m2_seen"].get<double>(), 100.0 / ev.seen_area_m2, 1e-12);
  EXPECT_GT(ev.seen_area_m2, 1.0);
}

TEST(InspectionEval, Percentile7IsTheLinearOrderStatistic) {
  EXPECT_DOUBLE_EQ(percentile7({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(percentile7({5, 1, 3}, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(percentile7({10, 20}, 0.95), 19.5);
  EXPECT_TRUE(std::isnan(percentile7({}, 0.5)));
}

}  // namespace
}  // namespace netpen::mission
