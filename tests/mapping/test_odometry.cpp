// Map builder odometry (issues #4, #8): a ring of tags that are never in view together, linked only
// by gyro + DVL dead reckoning. Without odometry only the reference tag's component is mapped; with
// it every tag is, within a bound derived from the noise injected into the IMU and DVL streams.
#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "synthetic.hpp"

namespace netpen::mapping {
namespace {

// The scenario, in closed form so that the sensor streams are exact apart from the injected noise.
// Tags on the inside of a circle of radius kTagRadius; the rig circles at kPathRadius facing
// outward (yaw = angle on the circle), at constant depth, level. After kStill_s at rest, the angle
// accelerates linearly over kRamp_s to the rate kRate (so the velocity is continuous), then holds it.
constexpr int kTags = 8;
constexpr double kTagRadius = 3.0, kPathRadius = 2.0, kDepth = 2.0, kTagSize = 0.16;
constexpr double kStill_s = 6.0, kRamp_s = 3.0, kRate = 0.1, kMove_s = 70.0;
constexpr double kCamHz = 10.0, kImuHz = 100.0, kDvlHz = 8.0;
// Injected noise: white gyro and DVL noise given as densities, and a constant gyro bias.
constexpr double kGyroDensity = 1.7e-4;  // rad/s/sqrt(Hz)
constexpr double kDvlDensity = 1.8e-3;   // m/s/sqrt(Hz)
const Eigen::Vector3d kGyroBias(0.002, -0.001, 0.0015);

// Angle a(t), rate a'(t) and a''(t).
struct Angle {
  double a, rate, acc;
};
Angle angle_at(double t) {
  const double tau = t - kStill_s;
  if (tau <= 0) return {0, 0, 0};
  if (tau < kRamp_s) return {kRate * tau * tau / (2 * kRamp_s), kRate * tau / kRamp_s, kRate / kRamp_s};
  return {kRate * (tau - kRamp_s / 2), kRate, 0};
}
Pose3 rig_pose(double t) {
  const Angle g = angle_at(t);
  return make_pose(rotation_from_rpy(0, 0, g.a),
                   Eigen::Vector3d(kPathRadius * std::cos(g.a), kPathRadius * std::sin(g.a), kDepth));
}

struct Survey {
  TagMap truth;
  SurveyRecording rec;
  double duration_s = kStill_s + kMove_s;
  double distance_m = 0;
};

Survey make_ring_survey(unsigned seed) {
  Survey s;
  s.truth.bodies.push_back(MapBody{"map", true, {}});
  for (int i = 0; i < kTags; ++i) {
    const double a = 2 * kPi * i / kTags;
    const Eigen::Vector3d c(kTagRadius * std::cos(a), kTagRadius * std::sin(a), kDepth);
    MapTag t;
    t.id = i;
    t.size_m = kTagSize;
    t.T_map_tag = testing::wall_tag_pose(c, -Eigen::Vector3d(c.x(), c.y(), 0));
    s.truth.bodies.front().tags.push_back(t);
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const vision::CameraModel cam = testing::make_camera();
  s.rec.cameras.push_back(cam);
  for (int i = 0; i * (1.0 / kCamHz) <= s.duration_s; ++i) {
    const double t = i / kCamHz;
    s.rec.frames.push_back(testing::observe_frame(cam, rig_pose(t), s.truth, 0.3, rng, from_seconds(t)));
  }
  const double g = 9.81;
  const double sg = kGyroDensity * std::sqrt(kImuHz), sv = kDvlDensity * std::sqrt(kDvlHz);
  for (int i = 0; i * (1.0 / kImuHz) <= s.duration_s; ++i) {
    const double t = i / kImuHz;
    const Angle a = angle_at(t);
    const Pose3 T = rig_pose(t);
    // Body rate of a pure yaw; specific force from the centripetal and tangential accelerations.
    const Eigen::Vector3d acc_W = kPathRadius * (-a.rate * a.rate * Eigen::Vector3d(std::cos(a.a), std::sin(a.a), 0) +
                                                 a.acc * Eigen::Vector3d(-std::sin(a.a), std::cos(a.a), 0));
    ImuSample m;
    m.stamp = from_seconds(t);
    m.gyro_rad_s = Eigen::Vector3d(0, 0, a.rate) + kGyroBias + sg * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    m.accel_m_s2 = T.linear().transpose() * (acc_W - Eigen::Vector3d(0, 0, g));
    s.rec.imu.push_back(m);
  }
  for (int i = 0; i * (1.0 / 50) <= s.duration_s; ++i) {
    const double t = i / 50.0;
    s.rec.depth.push_back(DepthSample{from_seconds(t), kDepth + 0.002 * n01(rng)});
  }
  for (int i = 0; i * (1.0 / kDvlHz) <= s.duration_s; ++i) {
    const double t = i / kDvlHz;
    // Velocity of the rig origin in the rig frame: r a' along rig +y (tangential, facing outward).
    DvlSample d;
    d.stamp = from_seconds(t);
    d.valid = true;
    d.velocity_m_s = Eigen::Vector3d(0, kPathRadius * angle_at(t).rate, 0) +
                     sv * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    s.rec.dvl.push_back(d);
  }
  s.distance_m = kPathRadius * angle_at(s.duration_s).a;
  s.rec.reference_tag = SurveyRecording::ReferenceTag{0, s.truth.find(0)->T_map_tag};
  return s;
}

MapBuilderParams params() {
  MapBuilderParams p = load_map_builder_params(NETPEN_CONFIG_DIR "/mapping/map-builder.yaml");
  p.odometry.enabled = true;  // off in the shipped config (experimental); these tests exercise it
  p.default_tag_size_m = kTagSize;
  p.odometry.gyro_noise_density = kGyroDensity;
  p.odometry.dvl_noise_density = kDvlDensity;
  p.odometry.gyro_bias_random_walk = 0;  // the injected bias is constant
  p.odometry.dvl_bias_m_s = 0;           // and the DVL unbiased
  return p;
}

class OdometryTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { survey_ = new Survey(make_ring_survey(5)); }
  static void TearDownTestSuite() { delete survey_; }
  static Survey* survey_;
};
Survey* OdometryTest::survey_ = nullptr;

TEST_F(OdometryTest, TagsAreNeverCoVisibleAndEveryTagIsSeen) {
  std::set<int> seen;
  for (const auto& f : survey_->rec.frames) {
    EXPECT_LE(f.tags.size(), 1u);
    for (const auto& t : f.tags) seen.insert(t.id);
  }
  EXPECT_EQ(static_cast<int>(seen.size()), kTags);
}

TEST_F(OdometryTest, WithoutOdometryOnlyTheReferenceTagIsMapped) {
  MapBuilderParams p = params();
  p.odometry.enabled = false;
  MapBuildReport report;
  const TagMap map = MapBuilder(p).build(survey_->rec, &report);
  EXPECT_EQ(map.all_tags().size(), 1u);
  EXPECT_NE(map.find(0), nullptr);
  EXPECT_EQ(report.tags_unreached, kTags - 1);
  EXPECT_EQ(report.odometry_links, 0);
  // Without a DVL stream the enabled odometry is skipped: the same map.
  SurveyRecording no_dvl = survey_->rec;
  no_dvl.dvl.clear();
  const TagMap map2 = MapBuilder(params()).build(no_dvl, &report);
  EXPECT_EQ(map2.all_tags().size(), 1u);
  EXPECT_EQ(report.odometry_links, 0);
}

TEST_F(OdometryTest, WithOdometryEveryTagIsMappedWithinTheDeadReckoningBound) {
  MapBuildReport report;
  const TagMap map = MapBuilder(params()).build(survey_->rec, &report);
  ASSERT_EQ(static_cast<int>(map.all_tags().size()), kTags);
  EXPECT_EQ(report.tags_unreached, 0);
  EXPECT_GT(report.odometry_links, 0);
  EXPECT_GT(report.keyframes_initialized_by_odometry, 0);
  EXPECT_TRUE(report.gyro_bias_from_stationary_start);
  // The bias estimate: the stationary start alone gives kGyroDensity / sqrt(still time) per axis.
  EXPECT_LT((report.gyro_bias_rad_s - kGyroBias).norm(), 5 * kGyroDensity / std::sqrt(kStill_s - 1.0));

  // Bound, ignoring every benefit of the loop closure on tag 0: dead reckoning over the whole
  // survey (time T, distance D). Position: DVL white noise sigma^2 = q_v T; heading error from the
  // angle random walk q_g T plus the bias error of the stationary estimate (sigma_b = sqrt(q_g /
  // T_still)) times T, acting over the distance: ~ sigma_theta D / sqrt(3). Three sigmas of that,
  // per axis, times sqrt(3) for the norm, plus the single-view tag error at 1 m (0.3 px on a
  // 0.16 m tag at ~520 px focal: well under 1 cm).
  const double T = survey_->duration_s, D = survey_->distance_m;
  const double var_theta = kGyroDensity * kGyroDensity * T +
                           std::pow(kGyroDensity / std::sqrt(kStill_s - 1.0) * T, 2);
  const double sigma_p = std::sqrt(kDvlDensity * kDvlDensity * T + var_theta * D * D / 3.0);
  const double bound_m = 3.0 * std::sqrt(3.0) * sigma_p + 0.01;
  double worst = 0;
  for (const auto& t : map.all_tags()) {
    const double e = (t.T_map_tag.translation() - survey_->truth.find(t.id)->T_map_tag.translation()).norm();
    worst = std::max(worst, e);
    EXPECT_LT(e, bound_m) << "tag " << t.id;
  }
  RecordProperty("worst_tag_error_mm", static_cast<int>(1000 * worst));
  RecordProperty("bound_mm", static_cast<int>(1000 * bound_m));
  std::printf("odometry ring: worst tag error %.1f mm, bound %.1f mm, %d links, %d keyframes by odometry\n",
              1000 * worst, 1000 * bound_m, report.odometry_links, report.keyframes_initialized_by_odometry);
}

}  // namespace
}  // namespace netpen::mapping
