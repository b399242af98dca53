// Map builder odometry (issues #4, #8): a ring of tags that are never in view together, linked only
// by gyro + DVL dead reckoning. Without odometry only the reference tag's component is mapped; with
// it every tag is, within a bound derived from the noise injected into the IMU and DVL streams.
#include <array>
#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/mapping/internal/manifolds.hpp"
#include "netpen/mapping/internal/net_panel.hpp"
#include "netpen/mapping/internal/odometry_chain.hpp"
#include "netpen/mapping/internal/prior_residuals.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "synthetic.hpp"

namespace netpen::mapping {
namespace {

// The scenario, in closed form so that the sensor streams are exact apart from the injected noise.
// Tags on the inside of a circle of radius tag_radius; the rig circles at path_radius facing
// outward (yaw = angle on the circle), at constant depth, level. After still_s at rest, the angle
// accelerates linearly over ramp_s to the rate `rate` (so the velocity is continuous), then holds
// it (still_s = ramp_s = 0: moving at that rate from the first sample on).
struct RingConfig {
  int tags = 8;
  double tag_radius = 3.0, path_radius = 2.0;
  double still_s = 6.0, ramp_s = 3.0, rate = 0.1, move_s = 70.0;
  // Gyro bias: initial value plus a random walk of this density (rad/s/sqrt(s)).
  Eigen::Vector3d gyro_bias{0.002, -0.001, 0.0015};
  double gyro_bias_random_walk = 0.0;
};
constexpr double kDepth = 2.0, kTagSize = 0.16;
constexpr double kCamHz = 10.0, kImuHz = 100.0, kDvlHz = 8.0;
// Injected noise: white gyro and DVL noise given as densities.
constexpr double kGyroDensity = 1.7e-4;  // rad/s/sqrt(Hz)
constexpr double kDvlDensity = 1.8e-3;   // m/s/sqrt(Hz)

// The session-2 ring: 8 tags on a 3 m ring, 6 s still, constant bias.
const RingConfig kSmallRing{};
const Eigen::Vector3d kGyroBias = kSmallRing.gyro_bias;
const double kStill_s = kSmallRing.still_s;

// Angle a(t), rate a'(t) and a''(t).
struct Angle {
  double a, rate, acc;
};
Angle angle_at(const RingConfig& c, double t) {
  const double tau = t - c.still_s;
  if (tau <= 0) return {0, 0, 0};
  if (tau < c.ramp_s) return {c.rate * tau * tau / (2 * c.ramp_s), c.rate * tau / c.ramp_s, c.rate / c.ramp_s};
  return {c.rate * (tau - c.ramp_s / 2), c.rate, 0};
}
Pose3 rig_pose(const RingConfig& c, double t) {
  const Angle g = angle_at(c, t);
  return make_pose(rotation_from_rpy(0, 0, g.a),
                   Eigen::Vector3d(c.path_radius * std::cos(g.a), c.path_radius * std::sin(g.a), kDepth));
}

struct Survey {
  RingConfig config;
  TagMap truth;
  SurveyRecording rec;
  double duration_s = 0;
  double distance_m = 0;
  Eigen::Vector3d mean_gyro_bias = Eigen::Vector3d::Zero();  // time average of the injected bias
};

Survey make_ring_survey(unsigned seed, const RingConfig& c = kSmallRing) {
  Survey s;
  s.config = c;
  s.duration_s = c.still_s + c.move_s;
  s.truth.bodies.push_back(MapBody{"map", true, {}});
  for (int i = 0; i < c.tags; ++i) {
    const double a = 2 * kPi * i / c.tags;
    const Eigen::Vector3d centre(c.tag_radius * std::cos(a), c.tag_radius * std::sin(a), kDepth);
    MapTag t;
    t.id = i;
    t.size_m = kTagSize;
    t.X_WT = testing::wall_tag_pose(centre, -Eigen::Vector3d(centre.x(), centre.y(), 0));
    s.truth.bodies.front().tags.push_back(t);
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const vision::CameraModel cam = testing::make_camera();
  s.rec.cameras.push_back(cam);
  for (int i = 0; i * (1.0 / kCamHz) <= s.duration_s; ++i) {
    const double t = i / kCamHz;
    s.rec.frames.push_back(testing::observe_frame(cam, rig_pose(c, t), s.truth, 0.3, rng, from_seconds(t)));
  }
  const double g = 9.81;
  const double sg = kGyroDensity * std::sqrt(kImuHz), sv = kDvlDensity * std::sqrt(kDvlHz);
  Eigen::Vector3d bias = c.gyro_bias;
  const double s_walk = c.gyro_bias_random_walk * std::sqrt(1.0 / kImuHz);
  for (int i = 0; i * (1.0 / kImuHz) <= s.duration_s; ++i) {
    const double t = i / kImuHz;
    const Angle a = angle_at(c, t);
    const Pose3 T = rig_pose(c, t);
    // Body rate of a pure yaw; specific force from the centripetal and tangential accelerations.
    const Eigen::Vector3d acc_W =
        c.path_radius * (-a.rate * a.rate * Eigen::Vector3d(std::cos(a.a), std::sin(a.a), 0) +
                         a.acc * Eigen::Vector3d(-std::sin(a.a), std::cos(a.a), 0));
    ImuSample m;
    m.stamp = from_seconds(t);
    m.gyro_rad_s = Eigen::Vector3d(0, 0, a.rate) + bias + sg * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    m.accel_m_s2 = T.linear().transpose() * (acc_W - Eigen::Vector3d(0, 0, g));
    s.rec.imu.push_back(m);
    s.mean_gyro_bias += bias;
    if (s_walk > 0) bias += s_walk * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
  }
  s.mean_gyro_bias /= static_cast<double>(s.rec.imu.size());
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
    d.velocity_m_s = Eigen::Vector3d(0, c.path_radius * angle_at(c, t).rate, 0) +
                     sv * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    s.rec.dvl.push_back(d);
  }
  s.distance_m = c.path_radius * angle_at(c, s.duration_s).a;
  s.rec.reference_tag = SurveyRecording::ReferenceTag{0, s.truth.find(0)->X_WT};
  return s;
}

MapBuilderParams params() {
  MapBuilderParams p = load_map_builder_params(NETPEN_CONFIG_DIR "/mapping/map-builder.yaml");
  p.odometry.enabled = true;  // as shipped; explicit because these tests exercise it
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
  EXPECT_EQ(static_cast<int>(seen.size()), kSmallRing.tags);
}

TEST_F(OdometryTest, WithoutOdometryOnlyTheReferenceTagIsMapped) {
  MapBuilderParams p = params();
  p.odometry.enabled = false;
  MapBuildReport report;
  const TagMap map = MapBuilder(p).build(survey_->rec, &report);
  EXPECT_EQ(map.all_tags().size(), 1u);
  EXPECT_NE(map.find(0), nullptr);
  EXPECT_EQ(report.tags_unreached, kSmallRing.tags - 1);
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
  ASSERT_EQ(static_cast<int>(map.all_tags().size()), kSmallRing.tags);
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
  const double T = survey_->duration_s, D = survey_->distance_m;  // NOLINT
  const double var_theta = kGyroDensity * kGyroDensity * T +
                           std::pow(kGyroDensity / std::sqrt(kStill_s - 1.0) * T, 2);
  const double sigma_p = std::sqrt(kDvlDensity * kDvlDensity * T + var_theta * D * D / 3.0);
  const double bound_m = 3.0 * std::sqrt(3.0) * sigma_p + 0.01;
  double worst = 0;
  for (const auto& t : map.all_tags()) {
    const double e = (t.X_WT.translation() - survey_->truth.find(t.id)->X_WT.translation()).norm();
    worst = std::max(worst, e);
    EXPECT_LT(e, bound_m) << "tag " << t.id;
  }
  RecordProperty("worst_tag_error_mm", static_cast<int>(1000 * worst));
  RecordProperty("bound_mm", static_cast<int>(1000 * bound_m));
  std::printf("odometry ring: worst tag error %.1f mm, bound %.1f mm, %d links, %d keyframes by odometry\n",
              1000 * worst, 1000 * bound_m, report.odometry_links, report.keyframes_initialized_by_odometry);
}


TEST_F(OdometryTest, InconsistentOdometryFallsBackToTheVisionOnlyMap) {
  // A DVL reading 40 % fast (a wrong scale): the dead-reckoned lap cannot close on tag 0, the
  // odometry residuals are far beyond their noise, and the builder keeps only what vision alone
  // connects to the reference tag rather than a bent map, saying so in the report.
  SurveyRecording bad = survey_->rec;
  for (auto& d : bad.dvl) d.velocity_m_s *= 1.4;
  MapBuildReport report;
  const TagMap map = MapBuilder(params()).build(bad, &report);
  std::printf("bad DVL scale: residual RMS %.2f, loop closures %d, rejected before the graph %d, tags %zu\n",
              report.odometry_residual_rms, report.loop_closures, report.observations_rejected_init,
              map.all_tags().size());
  EXPECT_TRUE(report.odometry_rejected);
  EXPECT_EQ(report.odometry_links, 0);
  EXPECT_EQ(map.all_tags().size(), 1u);
  // The consistent recording passes the same check.
  MapBuildReport good;
  MapBuilder(params()).build(survey_->rec, &good);
  EXPECT_FALSE(good.odometry_rejected);
  EXPECT_LT(good.odometry_residual_rms, params().odometry.max_residual_rms);
  EXPECT_LE(good.observations_rejected_init,
            params().odometry.max_rejected_fraction * (good.observations - good.observations_invalid));
}

// Issue #8's failure in miniature: a larger ring (32 tags, one lap of ~4.6 min), a gyro bias that
// starts large and drifts as a random walk, and no stationary start, so nothing gives the bias
// before the chain sets off. Chained on b = 0 for half a lap from each side of tag 0 the heading is
// off by ~0.4 rad where the chains meet (tags metres out), and a batch that starts there folds.
RingConfig large_ring() {
  RingConfig c;
  c.tags = 32;
  c.tag_radius = 10.0;  // 1.96 m between tags: never two in view at the 1 m stand-off (asserted)
  c.path_radius = 9.0;
  c.still_s = 0.0;
  c.ramp_s = 0.0;
  c.rate = 0.25 / 9.0;  // 0.25 m/s along the path
  c.move_s = (2 * kPi + 0.02) / c.rate;  // one lap, then tag 0 again
  c.gyro_bias = Eigen::Vector3d(0.002, -0.001, 0.004);
  c.gyro_bias_random_walk = 3.0e-5;  // rad/s/sqrt(s): ~0.45 mrad/s of drift over the lap
  return c;
}

TEST(OdometryLargeRing, DriftingBiasWithoutStationaryStartMapsEveryTagWithinTheBound) {
  const RingConfig c = large_ring();
  const Survey s = make_ring_survey(11, c);
  std::set<int> seen;
  for (const auto& f : s.rec.frames) {
    ASSERT_LE(f.tags.size(), 1u);
    for (const auto& t : f.tags) seen.insert(t.id);
  }
  ASSERT_EQ(static_cast<int>(seen.size()), c.tags);

  MapBuilderParams p = params();
  p.odometry.gyro_bias_random_walk = c.gyro_bias_random_walk;
  MapBuildReport report;
  const TagMap map = MapBuilder(p).build(s.rec, &report);
  EXPECT_FALSE(report.gyro_bias_from_stationary_start);
  ASSERT_EQ(static_cast<int>(map.all_tags().size()), c.tags);

  // Bound. Every tag is within half a lap (time tau = T/2, distance d = D/2) of a view of tag 0,
  // from one side or the other; take the dead reckoning over that, with the loop closure on tag 0
  // used for one thing only, the mean bias: the total rotation over the lap is known to within the
  // angle random walk over T and the rotation error of the two views of tag 0 (taken as 2 degrees
  // each for a single 0.16 m tag at 1 m, generous), so the mean bias to sigma_b = that / T. On top
  // of it, the random walk's departure from its mean, which grows as rw^2 tau^3 / 3 in the heading
  // over tau. Heading error acting over d: ~ sigma_theta d / sqrt 3; DVL white noise q_v^2 tau.
  // Three sigmas per axis, times sqrt(3) for the norm, plus 1 cm for a single view.
  const double T = s.duration_s, D = s.distance_m, tau = T / 2, d = D / 2;
  const double view_rad = deg_to_rad(2.0);
  const double sigma_b = std::sqrt(kGyroDensity * kGyroDensity * T + 2 * view_rad * view_rad) / T;
  const double rw = c.gyro_bias_random_walk;
  const double var_theta = kGyroDensity * kGyroDensity * tau + std::pow(sigma_b * tau, 2) + rw * rw * tau * tau * tau / 3;
  const double sigma_p = std::sqrt(kDvlDensity * kDvlDensity * tau + var_theta * d * d / 3.0);
  const double bound_m = 3.0 * std::sqrt(3.0) * sigma_p + 0.01;
  double worst = 0, sq = 0;
  for (const auto& t : map.all_tags()) {
    const double e = (t.X_WT.translation() - s.truth.find(t.id)->X_WT.translation()).norm();
    worst = std::max(worst, e);
    sq += e * e;
    EXPECT_LT(e, bound_m) << "tag " << t.id;
  }
  // Locally the map must be much better than that: neighbouring tags are one gap of dead reckoning
  // apart (time t_gap, distance d_gap), over which the heading error is the angle random walk plus
  // the mean-bias error plus the random walk's departure (as above, over t_gap). Their distance,
  // which no rotation of the whole map changes, within 3 sigma x sqrt(3) plus 1 cm per view.
  const double t_gap = T / c.tags, d_gap = D / c.tags;
  const double var_theta_gap =
      kGyroDensity * kGyroDensity * t_gap + std::pow(sigma_b * t_gap, 2) + rw * rw * std::pow(t_gap, 3) / 3;
  const double sigma_gap = std::sqrt(kDvlDensity * kDvlDensity * t_gap + var_theta_gap * d_gap * d_gap / 3.0);
  const double gap_bound_m = 3.0 * std::sqrt(3.0) * sigma_gap + 0.02;
  double worst_gap = 0;
  for (int i = 0; i < c.tags; ++i) {
    const int j = (i + 1) % c.tags;
    const double built = (map.find(j)->X_WT.translation() - map.find(i)->X_WT.translation()).norm();
    const double truth = (s.truth.find(j)->X_WT.translation() - s.truth.find(i)->X_WT.translation()).norm();
    worst_gap = std::max(worst_gap, std::abs(built - truth));
    EXPECT_LT(std::abs(built - truth), gap_bound_m) << "tags " << i << "-" << j;
  }
  // The mean bias over the lap against the injected stream's: the loop closure gives it to sigma_b.
  EXPECT_LT((report.gyro_bias_rad_s - s.mean_gyro_bias).cwiseAbs().maxCoeff(), 5 * sigma_b);
  RecordProperty("worst_tag_error_mm", static_cast<int>(1000 * worst));
  RecordProperty("bound_mm", static_cast<int>(1000 * bound_m));
  std::printf("large ring: neighbour distance worst error %.1f mm (bound %.1f mm)\n", 1000 * worst_gap,
              1000 * gap_bound_m);
  std::printf("large ring: %d tags, %.0f s, worst tag error %.1f mm, RMS %.1f mm, bound %.1f mm, %d links, "
              "bias mean (%.5f, %.5f, %.5f) rad/s, true (%.5f, %.5f, %.5f)\n",
              c.tags, T, 1000 * worst, 1000 * std::sqrt(sq / c.tags), 1000 * bound_m, report.odometry_links,
              report.gyro_bias_rad_s.x(), report.gyro_bias_rad_s.y(), report.gyro_bias_rad_s.z(),
              s.mean_gyro_bias.x(), s.mean_gyro_bias.y(), s.mean_gyro_bias.z());
}

// ---- net-mount prior (issue #8: the sea cage) ----------------------------------------------------

// The residual against its definition: zero for a tag on the plane facing along n; a shift by
// delta along n reads delta / sigma_pos; a tilt by theta away from n reads sin(theta) / sigma_rot
// in norm, whatever the axis of the tilt; a shift within the plane or a twist about n reads zero.
TEST(NetPrior, ResidualMeasuresDistanceToThePlaneAndTiltOfTheFace) {
  internal::NetPlaneResidual r;
  const Eigen::Vector2d n2 = Eigen::Vector2d(1.0, 2.0).normalized();
  r.n = Eigen::Vector3d(n2.x(), n2.y(), 0.0);
  r.d_m = 3.0;
  r.inv_sigma_pos = 1.0 / 0.05;
  r.inv_sigma_rot = 1.0 / std::sin(deg_to_rad(3.0));
  const Eigen::Vector3d on_plane = 3.0 * r.n + Eigen::Vector3d(-n2.y(), n2.x(), 0.0) * 1.7 + Eigen::Vector3d(0, 0, 4.0);
  const Pose3 T = testing::wall_tag_pose(on_plane, r.n);
  auto eval = [&r](const Pose3& pose) {
    const std::array<double, 4> q = internal::to_qstore(pose.linear());
    const Eigen::Vector3d p = pose.translation();
    Eigen::Vector4d out;
    EXPECT_TRUE(r(q.data(), p.data(), out.data()));
    return out;
  };
  EXPECT_LT(eval(T).norm(), 1e-12);
  // Within the plane, and twisted about the normal: nothing to pay.
  Pose3 slid = T;
  slid.translation() += Eigen::Vector3d(-n2.y(), n2.x(), 0.0) * 0.4 + Eigen::Vector3d(0, 0, -0.3);
  EXPECT_LT(eval(slid).norm(), 1e-12);
  EXPECT_LT(eval(testing::wall_tag_pose(on_plane, r.n, 0.7)).norm(), 1e-12);
  Pose3 shifted = T;
  shifted.translation() += 0.02 * r.n;
  EXPECT_NEAR(eval(shifted)[0], 0.02 / 0.05, 1e-9);
  EXPECT_LT(eval(shifted).tail<3>().norm(), 1e-12);
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(-n2.y(), n2.x(), 0.0)}) {
    const double theta = deg_to_rad(5.0);
    Pose3 tilted = T;
    tilted.linear() = Eigen::AngleAxisd(theta, axis).toRotationMatrix() * T.linear();
    const Eigen::Vector4d e = eval(tilted);
    EXPECT_NEAR(e[0], 0.0, 1e-12);
    EXPECT_NEAR(e.tail<3>().norm(), std::sin(theta) / std::sin(deg_to_rad(3.0)), 1e-9);
  }
}

// Panel association on a square net: the nearest edge by point-to-segment distance, its unit
// normal and the plane offset, distances measured by hand.
TEST(NetPrior, NearestPanelOfASquareNet) {
  const Polygon2 square{{0, 0}, {4, 0}, {4, 2}, {0, 2}};
  Eigen::Vector2d n;
  double d = 0, dist = 0;
  ASSERT_TRUE(internal::nearest_net_panel(square, {1.0, 0.3}, &n, &d, &dist));
  EXPECT_NEAR(std::abs(n.y()), 1.0, 1e-12);
  EXPECT_NEAR(n.dot(Eigen::Vector2d(2.5, 0.0)), d, 1e-12);  // any point of the edge y = 0
  EXPECT_NEAR(dist, 0.3, 1e-12);
  ASSERT_TRUE(internal::nearest_net_panel(square, {3.8, 1.2}, &n, &d, &dist));
  EXPECT_NEAR(std::abs(n.x()), 1.0, 1e-12);
  EXPECT_NEAR(n.dot(Eigen::Vector2d(4.0, 0.7)), d, 1e-12);
  EXPECT_NEAR(dist, 0.2, 1e-12);
  // Beyond a corner the distance is to the corner, not to the edge's line.
  ASSERT_TRUE(internal::nearest_net_panel(square, {5.0, 3.0}, &n, &d, &dist));
  EXPECT_NEAR(dist, std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(internal::nearest_net_panel(Polygon2{{1, 1}}, {0, 0}, &n, &d, &dist));
}

// The sea cage in miniature: the large ring with a gyro bias that wanders five times faster, so
// that dead reckoning alone cannot hold the heading between the tags, and the net (a 32-gon whose
// panels the tags sit on) stated in the recording. With the prior every tag must sit within a
// bound from the prior's sigmas and the DVL noise; without it the same survey is far worse.
TEST(NetPrior, HoldsASparseRingWhereDeadReckoningDrifts) {
  RingConfig c = large_ring();
  c.gyro_bias_random_walk = 1.5e-4;
  Survey s = make_ring_survey(13, c);
  NetSpec net;
  const double r_vertex = c.tag_radius / std::cos(kPi / c.tags);  // tags at the panels' midpoints
  for (int i = 0; i < c.tags; ++i) {
    const double a = 2 * kPi * (i + 0.5) / c.tags;
    net.polygon_W_m.emplace_back(r_vertex * std::cos(a), r_vertex * std::sin(a));
  }
  net.top_depth_m = 0.0;
  net.bottom_depth_m = 10.0;
  s.rec.net = net;

  MapBuilderParams p = params();
  p.odometry.gyro_bias_random_walk = c.gyro_bias_random_walk;
  ASSERT_TRUE(p.net_prior.enabled) << "map-builder.yaml ships with the net prior on";
  auto errors = [&s](const TagMap& map, double* worst_m, double* worst_rad) {
    *worst_m = *worst_rad = 0;
    for (const auto& t : map.all_tags()) {
      const Pose3& truth = s.truth.find(t.id)->X_WT;
      *worst_m = std::max(*worst_m, (t.X_WT.translation() - truth.translation()).norm());
      *worst_rad = std::max(*worst_rad, Eigen::AngleAxisd(t.X_WT.linear().transpose() * truth.linear()).angle());
    }
  };
  MapBuildReport with_report, without_report;
  const TagMap with = MapBuilder(p).build(s.rec, &with_report);
  EXPECT_EQ(with_report.net_priors, c.tags - 1);  // all but the reference tag, held anyway
  ASSERT_EQ(static_cast<int>(with.all_tags().size()), c.tags);
  p.net_prior.enabled = false;
  const TagMap without = MapBuilder(p).build(s.rec, &without_report);
  EXPECT_EQ(without_report.net_priors, 0);

  // Bound with the prior: across the panel the prior's sigma; along it the DVL's white noise over
  // half a lap (the prior says nothing along the net); the heading is held at every tag to the
  // prior's normal sigma and a single view's 2 degrees, and acts over one gap between tags.
  const double tau = s.duration_s / 2, d_gap = s.distance_m / c.tags;
  const double theta = std::hypot(deg_to_rad(p.net_prior.normal_sigma_deg), deg_to_rad(2.0));
  const double sigma = std::sqrt(std::pow(p.net_prior.position_sigma_m, 2) + kDvlDensity * kDvlDensity * tau +
                                 theta * theta * d_gap * d_gap / 3.0);
  const double bound_m = 3.0 * sigma + 0.01;
  double worst_with = 0, worst_with_rad = 0, worst_without = 0, worst_without_rad = 0;
  errors(with, &worst_with, &worst_with_rad);
  if (!without.all_tags().empty()) errors(without, &worst_without, &worst_without_rad);
  std::printf("net prior: worst tag error %.1f mm / %.2f deg with (bound %.1f mm), %.1f mm / %.2f deg without "
              "(%zu tags mapped)\n",
              1000 * worst_with, rad_to_deg(worst_with_rad), 1000 * bound_m, 1000 * worst_without,
              rad_to_deg(worst_without_rad), without.all_tags().size());
  EXPECT_LT(worst_with, bound_m);
  EXPECT_LT(worst_with_rad, 3.0 * theta);
  // The same survey without the prior: the drifting bias bends the chain (or it is rejected and
  // only the reference tag's component is left).
  if (static_cast<int>(without.all_tags().size()) == c.tags) {
    EXPECT_GT(worst_without, 2.0 * worst_with);
  }
}


// ---- Pose odometry (a TagSLAM project's odom_topic: rig poses from an external odometry) -----------

// A rig pose stream in an odometry frame O (not the map's) along the ring, each increment perturbed
// by N(0, sigma) in rotation (rad, per axis) and position (m, per axis) and stamped with that sigma.
std::vector<RigOdometrySample> ring_pose_odometry(const RingConfig& c, double duration_s, double hz, double sigma_rot,
                                                  double sigma_pos, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Pose3 X_OW = make_pose(rotation_from_rpy(0.1, -0.2, 1.3), Eigen::Vector3d(5.0, -2.0, 0.5));
  std::vector<RigOdometrySample> out;
  Pose3 X = X_OW * rig_pose(c, 0.0);
  for (int i = 0; i * (1.0 / hz) <= duration_s; ++i) {
    const double t = i / hz;
    RigOdometrySample s;
    s.stamp = from_seconds(t);
    if (i > 0) {
      const Pose3 d = rig_pose(c, (i - 1) / hz).inverse() * rig_pose(c, t);
      const Eigen::Vector3d w(n01(rng), n01(rng), n01(rng)), v(n01(rng), n01(rng), n01(rng));
      const Pose3 noise = make_pose(Eigen::AngleAxisd(sigma_rot * w.norm(), w.normalized()).toRotationMatrix(),
                                    sigma_pos * v);
      X = X * d * noise;
      s.rotation_sigma_rad = sigma_rot;
      s.position_sigma_m = sigma_pos;
    }
    s.X_OG = X;
    out.push_back(s);
  }
  return out;
}

TEST(PoseOdometry, LinkIsTheRelativePoseWithTheIncrementsVariancesSummed) {
  std::vector<RigOdometrySample> s(5);
  for (int k = 0; k < 5; ++k) {
    s[static_cast<std::size_t>(k)].stamp = from_seconds(0.1 * k);
    s[static_cast<std::size_t>(k)].X_OG =
        make_pose(rotation_from_rpy(0.01 * k, 0.0, 0.2 * k), Eigen::Vector3d(0.3 * k, 0.1 * k * k, 0.0));
    s[static_cast<std::size_t>(k)].rotation_sigma_rad = 0.001 * (k + 1);
    s[static_cast<std::size_t>(k)].position_sigma_m = 0.002;
  }
  const internal::PoseOdometry po(s, 1.0);
  ASSERT_TRUE(po.usable());
  // Between samples 1 and 4: X_1^-1 X_4, three increments (sigmas 3, 4, 5 mrad; 2 mm each).
  const auto l = po.link(s[1].stamp, s[4].stamp);
  ASSERT_TRUE(l && l->pose_sigma);
  const Pose3 d = s[1].X_OG.inverse() * s[4].X_OG;
  EXPECT_LT((l->d.dp - d.translation()).norm(), 1e-12);
  EXPECT_LT(Eigen::AngleAxisd(l->d.dR.toRotationMatrix().transpose() * d.linear()).angle(), 1e-12);
  EXPECT_NEAR(l->pose_sigma->first, std::sqrt(9e-6 + 16e-6 + 25e-6), 1e-15);
  EXPECT_NEAR(l->pose_sigma->second, std::sqrt(3 * 4e-6), 1e-15);
  EXPECT_NEAR(l->d.duration_s, 0.3, 1e-12);
  // Inside one increment: interpolated (halfway: the translation's mean, slerp), a quarter of its variance each side.
  const Time mid = from_seconds(0.15);
  const auto X = po.pose_at(mid);
  ASSERT_TRUE(X);
  EXPECT_LT((X->translation() - 0.5 * (s[1].X_OG.translation() + s[2].X_OG.translation())).norm(), 1e-12);
  const double a12 = Eigen::AngleAxisd(s[1].X_OG.linear().transpose() * s[2].X_OG.linear()).angle();
  EXPECT_NEAR(Eigen::AngleAxisd(s[1].X_OG.linear().transpose() * X->linear()).angle(), a12 / 2, 1e-12);
  const auto half = po.link(s[1].stamp, mid);
  ASSERT_TRUE(half && half->pose_sigma);
  EXPECT_NEAR(half->pose_sigma->first, std::sqrt(0.5 * 9e-6), 1e-15);
  // Outside the stream, or backwards: no link.
  EXPECT_FALSE(po.link(s[0].stamp - 1, s[2].stamp));
  EXPECT_FALSE(po.link(s[3].stamp, s[2].stamp));
  EXPECT_FALSE(po.covers(s[4].stamp + 1));
}

TEST(PoseOdometry, AGapInTheStreamBreaksTheLinksAcrossIt) {
  std::vector<RigOdometrySample> s(4);
  const double t[] = {0.0, 0.1, 1.5, 1.6};  // 1.4 s between the second and the third
  for (std::size_t k = 0; k < 4; ++k) {
    s[k].stamp = from_seconds(t[k]);
    s[k].X_OG = make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(t[k], 0, 0));
    s[k].rotation_sigma_rad = 1e-3;
    s[k].position_sigma_m = 1e-3;
  }
  // A sample with a non-finite pose or a zero sigma is dropped, not used.
  RigOdometrySample bad = s[1];
  bad.stamp = from_seconds(0.05);
  bad.position_sigma_m = 0.0;
  std::vector<RigOdometrySample> with_bad = {s[0], bad, s[1], s[2], s[3]};
  const internal::PoseOdometry po(with_bad, 1.0);
  EXPECT_TRUE(po.link(s[0].stamp, s[1].stamp));
  EXPECT_TRUE(po.link(s[2].stamp, s[3].stamp));
  EXPECT_FALSE(po.link(s[1].stamp, s[2].stamp));
  EXPECT_FALSE(po.link(s[0].stamp, s[3].stamp));
  EXPECT_FALSE(po.covers(from_seconds(0.8)));
  EXPECT_TRUE(po.covers(s[2].stamp));
  const internal::PoseOdometry wide(s, 2.0);
  EXPECT_TRUE(wide.link(s[0].stamp, s[3].stamp));
}

TEST_F(OdometryTest, PoseOdometryMapsEveryTagAndPlacesTheFramesThatSeeNone) {
  // The ring without a DVL, with a pose odometry at 20 Hz instead (0.5 mm and 0.2 mrad per increment).
  constexpr double kSigmaRot = 2e-4, kSigmaPos = 5e-4, kHz = 20.0;
  SurveyRecording rec = survey_->rec;
  rec.dvl.clear();
  rec.rig_odometry = ring_pose_odometry(survey_->config, survey_->duration_s, kHz, kSigmaRot, kSigmaPos, 21);
  int frames_without_tags = 0;
  for (const auto& f : rec.frames) frames_without_tags += f.tags.empty() ? 1 : 0;
  ASSERT_GT(frames_without_tags, 100);
  // Every epoch a keyframe (as TagSLAM keeps every frame).
  MapBuilderParams p = params();
  p.min_translation_m = 0;
  p.min_rotation_deg = 0;
  p.max_interval_s = 0;
  MapBuildReport report;
  const TagMap map = MapBuilder(p).build(rec, &report);
  ASSERT_EQ(static_cast<int>(map.all_tags().size()), kSmallRing.tags);
  EXPECT_EQ(report.tags_unreached, 0);
  EXPECT_FALSE(report.odometry_rejected);
  EXPECT_GT(report.keyframes_initialized_by_odometry, 0);
  // Every frame is on the trajectory, those without a tag too.
  EXPECT_EQ(static_cast<int>(report.keyframe_poses.size()), static_cast<int>(rec.frames.size()));
  EXPECT_EQ(report.odometry_links, static_cast<int>(rec.frames.size()) - 1);
  // Consistent: the whitened link residuals within their noise (below 1: the frames without a tag
  // are free to absorb their links' noise, all but 6 components per stretch between two views).
  EXPECT_GT(report.odometry_residual_rms, 0.0);
  EXPECT_LT(report.odometry_residual_rms, 1.0);
  // Bound, ignoring the loop closure: half a lap of increments (N) from tag 0 each way, position
  // random walk sigma_p sqrt(N) and a heading walk sigma_r sqrt(N) acting over the ring's diameter,
  // three sigmas per axis, sqrt(3) for the norm, plus 1 cm for the single view.
  const double N = kHz * kPi / kSmallRing.rate;
  const double sigma = std::hypot(kSigmaPos * std::sqrt(N), kSigmaRot * std::sqrt(N) * 2 * kSmallRing.tag_radius);
  const double bound_m = 3.0 * std::sqrt(3.0) * sigma + 0.01;
  double worst = 0;
  for (const auto& t : map.all_tags()) {
    const double e = (t.X_WT.translation() - survey_->truth.find(t.id)->X_WT.translation()).norm();
    worst = std::max(worst, e);
    EXPECT_LT(e, bound_m) << "tag " << t.id;
  }
  double worst_rig = 0;
  for (const auto& [t, X] : report.keyframe_poses) {
    worst_rig = std::max(worst_rig, (X.translation() - rig_pose(survey_->config, to_seconds(t)).translation()).norm());
  }
  EXPECT_LT(worst_rig, bound_m);
  std::printf("pose odometry ring: worst tag error %.1f mm, worst rig %.1f mm, bound %.1f mm, residual RMS %.2f\n",
              1000 * worst, 1000 * worst_rig, 1000 * bound_m, report.odometry_residual_rms);
  // Disabled, the same recording maps only the reference tag's component (the frames without tags are dropped).
  MapBuilderParams off = p;
  off.odometry.enabled = false;
  MapBuildReport r0;
  EXPECT_EQ(MapBuilder(off).build(rec, &r0).all_tags().size(), 1u);
  EXPECT_LT(r0.keyframe_poses.size(), rec.frames.size() - static_cast<std::size_t>(frames_without_tags) + 1);
}

TEST_F(OdometryTest, PoseOdometryThatDisagreesWithTheTagsIsRejected) {
  // The odometry's translation 40 % long (a wrong scale): the lap cannot close; vision-only map.
  SurveyRecording rec = survey_->rec;
  rec.dvl.clear();
  rec.rig_odometry = ring_pose_odometry(survey_->config, survey_->duration_s, 20.0, 2e-4, 5e-4, 22);
  const Pose3 X0 = rec.rig_odometry.front().X_OG;
  for (auto& s : rec.rig_odometry) {
    const Pose3 rel = X0.inverse() * s.X_OG;
    s.X_OG = X0 * make_pose(rel.linear(), 1.4 * rel.translation());
  }
  MapBuildReport report;
  const TagMap map = MapBuilder(params()).build(rec, &report);
  EXPECT_TRUE(report.odometry_rejected);
  EXPECT_EQ(map.all_tags().size(), 1u);
}

}  // namespace
}  // namespace netpen::mapping
