// Merging sightings into findings: a camera passing a hole sees it in consecutive frames; the
// sightings must fuse into one finding at the right place with a shrinking covariance, confirm
// after N frames within T, keep separate damage separate and drop what is seen once.
#include <random>

#include <gtest/gtest.h>

#include "common.hpp"
#include "netpen/findings/finding_mapper.hpp"

namespace netpen::findings {
namespace {

using test::distorted;
using test::facing_panel0;
using test::pixel_of;
using test::square_net;

constexpr Time kFrame = 50'000'000;  // 20 Hz

struct Pass {
  NetFrame net = square_net();
  vision::CameraModel cam = distorted();
  FindingsParams params;
};

// A frame at camera x, seeing the given net points as detections of the given kind.
inspect::FrameInspection frame_seeing(const Pass& s, Time t, const Pose3& X_WC,
                                      const std::vector<std::pair<Eigen::Vector2d, NetDamageKind>>& points,
                                      std::mt19937_64* rng = nullptr, double px_sigma = 0.0) {
  inspect::FrameInspection in;
  in.stamp = t;
  in.net_resolved = true;
  std::normal_distribution<double> n01(0.0, 1.0);
  for (const auto& [ad, kind] : points) {
    Eigen::Vector2d px = pixel_of(s.cam, X_WC, s.net.point_W_m(ad.x(), ad.y()));
    if (!px.allFinite() || !s.cam.in_image(px)) continue;
    if (rng) px += px_sigma * Eigen::Vector2d(n01(*rng), n01(*rng));
    inspect::ImageDetection d;
    d.kind = kind;
    d.centroid_px = px;
    d.score = 0.6;
    in.detections.push_back(d);
  }
  return in;
}

CameraPoseEstimate pose_at(double x, double cov_scale = 1.0) {
  CameraPoseEstimate p;
  p.X_WC = facing_panel0(x, 1.5, 3.0);
  p.covariance = Matrix6d::Identity() * 1e-6 * cov_scale;
  p.covariance.bottomRightCorner<3, 3>() *= 100.0;  // 1 cm position, 1 mrad rotation
  return p;
}

TEST(Merging, OnePassFusesOneHoleAndConfirmsIt) {
  Pass s;
  s.params.placement.pixel_sigma_px = 1.0;
  FindingMapper m(s.params, s.cam, s.net, 2.0, 4.0);
  std::mt19937_64 rng(3);
  const Eigen::Vector2d hole(5.0, 3.2);
  std::vector<double> sigma_arc;
  Time t = 0;
  for (double x = 4.0; x <= 6.0; x += 0.05, t += kFrame) {
    m.add_frame(frame_seeing(s, t, pose_at(x).X_WC, {{hole, NetDamageKind::kHole}}, &rng, 1.0), pose_at(x), cv::Mat());
    if (!m.findings().empty()) sigma_arc.push_back(std::sqrt(m.findings()[0].covariance(0, 0)));
  }
  ASSERT_EQ(m.findings().size(), 1u);
  const Finding& f = m.findings()[0];
  EXPECT_TRUE(f.confirmed);
  EXPECT_EQ(f.sightings, m.counters().frames);
  EXPECT_EQ(f.kind, NetDamageKind::kHole);
  EXPECT_EQ(f.panel, 0);
  // Fused from ~40 independent sightings: the covariance shrinks like 1/n and the estimate is
  // within 3 sigma of the truth.
  EXPECT_LT(sigma_arc.back(), sigma_arc.front() / 4.0);
  EXPECT_NEAR(f.arc_m, hole.x(), 3.0 * std::sqrt(f.covariance(0, 0)));
  EXPECT_NEAR(f.depth_m, hole.y(), 3.0 * std::sqrt(f.covariance(1, 1)));
  // The first sighting confirmed it on the confirm_sightings-th frame.
  EXPECT_EQ(f.confirmed_at, (s.params.merging.confirm_sightings - 1) * kFrame);
}

TEST(Merging, SeparateDamageStaysSeparateAndKindsDoNotMix) {
  Pass s;
  FindingMapper m(s.params, s.cam, s.net, 2.0, 4.0);
  Time t = 0;
  for (double x = 4.5; x <= 5.5; x += 0.05, t += kFrame)
    m.add_frame(frame_seeing(s, t, pose_at(x).X_WC,
                             {{{5.0, 3.0}, NetDamageKind::kHole},
                              {{5.4, 3.0}, NetDamageKind::kTornTwine},
                              {{5.0, 3.0}, NetDamageKind::kFouling}}),
                pose_at(x), cv::Mat());
  ASSERT_EQ(m.findings().size(), 3u);
  int fouling = 0;
  for (const Finding& f : m.findings()) {
    EXPECT_TRUE(f.confirmed);
    fouling += f.kind == NetDamageKind::kFouling ? 1 : 0;
  }
  EXPECT_EQ(fouling, 1);
  // A hole and a torn twine at the same place are one finding, with the majority kind.
  FindingMapper m2(s.params, s.cam, s.net, 2.0, 4.0);
  t = 0;
  int k = 0;
  for (double x = 4.5; x <= 5.5; x += 0.05, t += kFrame, ++k)
    m2.add_frame(frame_seeing(s, t, pose_at(x).X_WC, {{{5.0, 3.0}, k % 3 == 0 ? NetDamageKind::kHole : NetDamageKind::kTornTwine}}),
                 pose_at(x), cv::Mat());
  ASSERT_EQ(m2.findings().size(), 1u);
  EXPECT_EQ(m2.findings()[0].kind, NetDamageKind::kTornTwine);
}

TEST(Merging, ConfirmationNeedsNSightingsWithinTheWindowAndCandidatesExpire) {
  Pass s;
  s.params.merging.confirm_sightings = 3;
  s.params.merging.confirm_window_s = 1.0;
  s.params.merging.candidate_timeout_s = 2.0;
  FindingMapper m(s.params, s.cam, s.net, 2.0, 4.0);
  const Eigen::Vector2d hole(5.0, 3.0);
  // Seen every 0.6 s: only two sightings ever fall inside 1 s, never confirmed.
  for (int k = 0; k < 5; ++k) {
    const Time t = Time{k} * 600'000'000;
    m.add_frame(frame_seeing(s, t, pose_at(5.0).X_WC, {{hole, NetDamageKind::kHole}}), pose_at(5.0), cv::Mat());
  }
  ASSERT_EQ(m.findings().size(), 1u);
  EXPECT_FALSE(m.findings()[0].confirmed);
  EXPECT_EQ(m.findings()[0].sightings, 5);
  // Then 2.1 s without it: dropped.
  m.add_frame(frame_seeing(s, Time{4} * 600'000'000 + 2'100'000'000, pose_at(5.0).X_WC, {}), pose_at(5.0), cv::Mat());
  EXPECT_TRUE(m.findings().empty());
  EXPECT_EQ(m.counters().candidates_expired, 1);
  // Three sightings within 1 s confirm, and a confirmed finding never expires.
  for (int k = 0; k < 3; ++k) {
    const Time t = 10'000'000'000 + Time{k} * 400'000'000;
    m.add_frame(frame_seeing(s, t, pose_at(5.0).X_WC, {{hole, NetDamageKind::kHole}}), pose_at(5.0), cv::Mat());
  }
  m.add_frame(frame_seeing(s, 60'000'000'000, pose_at(5.0).X_WC, {}), pose_at(5.0), cv::Mat());
  ASSERT_EQ(m.findings().size(), 1u);
  EXPECT_TRUE(m.findings()[0].confirmed);
  EXPECT_EQ(m.findings()[0].id, 2);
}

// Damage stays where it is on the net; a detector's noise does not. A candidate seen in 3 of the
// 60 frames of a 3 s window that had it in view is noise confirmed by chance; one seen in 2 of every
// 3 such frames is damage. Frames that did not resolve the net, or in which the candidate's believed
// position falls outside the image, are no looks.
TEST(Merging, ConfirmationNeedsADetectionRateOverTheFramesThatLookedAtIt) {
  for (const int every : {20, 3}) {
    Pass s;
    s.params.merging.confirm_sightings = 3;
    s.params.merging.confirm_window_s = 3.0;
    s.params.merging.candidate_timeout_s = 5.0;
    s.params.merging.confirm_min_detection_rate = 0.5;
    s.params.merging.retract_below_rate = 0.0;  // the confirmation rate alone (retraction: below)
    FindingMapper m(s.params, s.cam, s.net, 2.0, 4.0);
    const Eigen::Vector2d spot(5.0, 3.0);
    for (int k = 0; k < 60; ++k) {
      const bool seen = every == 3 ? k % 3 != 2 : k % every == 0;
      m.add_frame(frame_seeing(s, Time{k} * kFrame, pose_at(5.0).X_WC,
                               seen ? std::vector<std::pair<Eigen::Vector2d, NetDamageKind>>{{spot, NetDamageKind::kTornTwine}}
                                    : std::vector<std::pair<Eigen::Vector2d, NetDamageKind>>{}),
                  pose_at(5.0), cv::Mat());
    }
    ASSERT_EQ(m.findings().size(), 1u) << every;
    const Finding& f = m.findings()[0];
    EXPECT_EQ(f.sightings, every == 3 ? 40 : 3) << every;
    // Every frame after the first sighting looked at it (the camera never moved).
    EXPECT_EQ(f.looks, 60) << every;
    EXPECT_EQ(f.confirmed, every == 3) << every;
    if (every == 20) {
      EXPECT_GE(m.counters().confirm_held_by_rate, 1);
    }
    // With the rates off, three sightings within the window confirm as before.
    s.params.merging.confirm_min_detection_rate = 0.0;
    s.params.merging.retract_below_rate = 0.0;
    FindingMapper m0(s.params, s.cam, s.net, 2.0, 4.0);
    for (int k = 0; k < 60; ++k)
      m0.add_frame(frame_seeing(s, Time{k} * kFrame, pose_at(5.0).X_WC,
                                k % every == 0 ? std::vector<std::pair<Eigen::Vector2d, NetDamageKind>>{{spot, NetDamageKind::kTornTwine}}
                                               : std::vector<std::pair<Eigen::Vector2d, NetDamageKind>>{}),
                   pose_at(5.0), cv::Mat());
    EXPECT_TRUE(m0.findings()[0].confirmed) << every;  // at 20: 3 sightings span 2 s, inside the 3 s window
  }
  // A burst confirms; then looked at and never seen again, it is retracted once looked at
  // retract_min_looks times with fewer than retract_below_rate of them seeing it.
  {
    Pass s;
    s.params.merging.retract_below_rate = 0.2;
    s.params.merging.retract_min_looks = 40;
    FindingMapper m(s.params, s.cam, s.net, 2.0, 4.0);
    const Eigen::Vector2d spot(5.0, 3.0);
    int confirmed_frames = 0;
    for (int k = 0; k < 60; ++k) {
      m.add_frame(frame_seeing(s, Time{k} * kFrame, pose_at(5.0).X_WC,
                               k < 5 ? std::vector<std::pair<Eigen::Vector2d, NetDamageKind>>{{spot, NetDamageKind::kHole}}
                                     : std::vector<std::pair<Eigen::Vector2d, NetDamageKind>>{}),
                  pose_at(5.0), cv::Mat());
      confirmed_frames += m.findings().at(0).confirmed ? 1 : 0;
    }
    EXPECT_EQ(confirmed_frames, 39 - 2);  // confirmed at frame 2, retracted at the 40th look (frame 39)
    EXPECT_FALSE(m.findings().at(0).confirmed);
    EXPECT_EQ(m.findings().at(0).retractions, 1);
    EXPECT_EQ(m.counters().retracted, 1);
  }
  // Frames that did not resolve the net, and frames looking elsewhere, are no looks.
  Pass s;
  FindingMapper m(s.params, s.cam, s.net, 2.0, 4.0);
  const Eigen::Vector2d spot(5.0, 3.0);
  m.add_frame(frame_seeing(s, 0, pose_at(5.0).X_WC, {{spot, NetDamageKind::kHole}}), pose_at(5.0), cv::Mat());
  inspect::FrameInspection blind = frame_seeing(s, kFrame, pose_at(5.0).X_WC, {});
  blind.net_resolved = false;
  m.add_frame(blind, pose_at(5.0), cv::Mat());
  m.add_frame(frame_seeing(s, 2 * kFrame, pose_at(9.0).X_WC, {}), pose_at(9.0), cv::Mat());  // 4 m along: out of view
  m.add_frame(frame_seeing(s, 3 * kFrame, pose_at(5.0).X_WC, {}), pose_at(5.0), cv::Mat());
  ASSERT_EQ(m.findings().size(), 1u);
  EXPECT_EQ(m.findings()[0].looks, 2);
}

TEST(Merging, TheGateUsesTheCovariance) {
  // The same two sightings 0.3 m apart merge when the pose is uncertain (30 cm) and stay apart when
  // it is precise (1 cm).
  for (const double cov_scale : {900.0, 1.0}) {
    Pass s;
    s.params.merging.gate_min_sigma_m = 0.0;
    FindingMapper m(s.params, s.cam, s.net, 2.0, 4.0);
    m.add_frame(frame_seeing(s, 0, pose_at(5.0).X_WC, {{{5.0, 3.0}, NetDamageKind::kHole}}), pose_at(5.0, cov_scale), cv::Mat());
    m.add_frame(frame_seeing(s, kFrame, pose_at(5.0).X_WC, {{{5.3, 3.0}, NetDamageKind::kHole}}), pose_at(5.0, cov_scale),
                cv::Mat());
    EXPECT_EQ(m.findings().size(), cov_scale > 1.0 ? 1u : 2u) << cov_scale;
  }
}

TEST(Merging, KeepsTheBestCropAndBadPosesAreCounted) {
  Pass s;
  FindingMapper m(s.params, s.cam, s.net, 2.0, 4.0);
  cv::Mat far(480, 640, CV_8UC1, cv::Scalar(10)), near(480, 640, CV_8UC1, cv::Scalar(200));
  const Eigen::Vector2d hole(5.0, 3.0);
  for (int k = 0; k < 4; ++k) {
    const double range = k == 2 ? 0.8 : 2.0;
    CameraPoseEstimate p = pose_at(5.0);
    p.X_WC = facing_panel0(5.0, range, 3.0);
    auto in = frame_seeing(s, k * kFrame, p.X_WC, {{hole, NetDamageKind::kHole}});
    in.detections[0].outline_px = {in.detections[0].centroid_px + Eigen::Vector2d(-20, -20),
                                   in.detections[0].centroid_px + Eigen::Vector2d(20, 20)};
    m.add_frame(in, p, k == 2 ? near : far);
  }
  ASSERT_EQ(m.findings().size(), 1u);
  const FindingCrop& c = m.findings()[0].crop;
  EXPECT_EQ(c.stamp, 2 * kFrame);
  EXPECT_NEAR(c.range_m, 0.8, 1e-9);
  EXPECT_EQ(c.pixels.at<unsigned char>(0, 0), 200);
  EXPECT_NEAR(c.pixels.cols, 80, 1);  // 40 px box + 50 % margin each side (rounded outward)
  CameraPoseEstimate bad = pose_at(5.0);
  bad.covariance(0, 0) = NAN;
  m.add_frame(frame_seeing(s, 5 * kFrame, bad.X_WC, {{hole, NetDamageKind::kHole}}), bad, far);
  EXPECT_EQ(m.counters().frames_without_pose, 1);
  EXPECT_EQ(m.findings()[0].sightings, 4);
}

TEST(Merging, FoulingPerPanelIsAreaWeighted) {
  Pass s;
  s.cam = test::pinhole();
  FindingMapper m(s.params, s.cam, s.net, 2.0, 4.0);
  inspect::FrameInspection in;
  in.net_resolved = true;
  in.fouling_rows = 2;
  in.fouling_cols = 2;
  in.fouling_fraction = {0.2f, 0.6f, 0.2f, NAN};  // head-on: the three resolved cells have equal net areas
  CameraPoseEstimate p = pose_at(5.0);
  m.add_frame(in, p, cv::Mat());
  const PanelFouling& f = m.fouling()[0];
  EXPECT_EQ(f.cells, 3);
  EXPECT_NEAR(f.mean_fraction(), (0.2 + 0.6 + 0.2) / 3.0, 1e-7);  // symmetric quadrants: equal areas (float fractions)
  // Each cell is 320 x 240 px; at 1.5 m with f = 400 a pixel is 3.75 mm (more off axis).
  EXPECT_GT(f.observed_m2, 3 * 320 * 240 * std::pow(1.5 / 400.0, 2));
  EXPECT_EQ(m.fouling()[1].cells, 0);
}

}  // namespace
}  // namespace netpen::findings
