// Localizer against synthetic frames from a known map: accuracy, outlier (spoofed tag) rejection,
// covariance consistency (NEES), single-tag flip handling, counters and the params parser.
#include <array>
#include <random>

#include <ceres/autodiff_cost_function.h>
#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <opencv2/calib3d.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/internal/manifolds.hpp"
#include "netpen/mapping/internal/rig_observation.hpp"
#include "netpen/mapping/internal/rig_residual.hpp"
#include "netpen/mapping/localizer.hpp"
#include "synthetic.hpp"

namespace netpen::mapping {
namespace {

using testing::make_camera;

// Rotation error as a right-multiplied rotation vector: R_true = R_est * exp(e).
Eigen::Vector3d rot_error(const Pose3& est, const Pose3& truth) { return so3_log(est.linear().transpose() * truth.linear()); }

// A rig facing a wall of tags from `range_m` away, looking along +x (NED north).
struct WallScene {
  TagMap map;
  vision::CameraModel cam = make_camera();
  WallScene() {
    map.bodies.push_back(MapBody{"map", true, {}});
    int id = 0;
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 3; ++c) {
        MapTag t;
        t.id = id++;
        t.size_m = 0.12;
        t.X_WT = testing::wall_tag_pose(Eigen::Vector3d(2.0, -0.3 + 0.3 * c, 1.1 + 0.3 * r),
                                             Eigen::Vector3d(-1, 0, 0), 0.1 * c);
        t.rotation_sigma_rad.setZero();  // the scene's map is exact: the frames are observed through it
        t.position_sigma_m.setZero();
        map.bodies.front().tags.push_back(t);
      }
    }
  }
  Pose3 rig(double x, double y, double z, double yaw_deg) const {
    return make_pose(rotation_from_rpy(0.02, -0.03, deg_to_rad(yaw_deg)), Eigen::Vector3d(x, y, z));
  }
};

LocalizerParams default_params() {
  // The documented default file, so the tests exercise what users get.
  return load_localizer_params(NETPEN_CONFIG_DIR "/mapping/localizer.yaml");
}

TEST(Localizer, AccuracyOnASurveyAgainstTheTrueMap) {
  // Tank-like density: 60 tags of 12 cm on a 1.5 m ring, ~0.3 m apart, 0.5-1.2 m from the camera.
  const TagMap map = testing::ring_of_tags(60, 1.5, 0.12, 1.15, 1.45);
  const auto s = testing::make_survey(map, 600, 20.0, 0.3, 11);
  Localizer loc(map, s.rec.cameras, default_params());
  double pos_sq = 0, yaw_sq = 0;
  int n = 0;
  std::array<double, 4> sq_by_tags{};
  std::array<int, 4> n_by_tags{};
  double worst = 0;
  for (std::size_t i = 0; i < s.rec.frames.size(); ++i) {
    const auto m = loc.localize(s.rec.frames[i]);
    if (!m) continue;
    const double e2 = (m->X_WG.translation() - s.truth[i].translation()).squaredNorm();
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(m->tags_used), 3);
    sq_by_tags[k] += e2;
    ++n_by_tags[k];
    worst = std::max(worst, std::sqrt(e2));
    pos_sq += e2;
    yaw_sq += std::pow(angle_diff(yaw_from_rotation(m->X_WG.linear()), yaw_from_rotation(s.truth[i].linear())), 2);
    ++n;
  }
  ASSERT_GT(n, 500);
  const double pos_rmse = std::sqrt(pos_sq / n), yaw_rmse_deg = rad_to_deg(std::sqrt(yaw_sq / n));
  RecordProperty("position_rmse_mm", std::to_string(pos_rmse * 1e3));
  RecordProperty("yaw_rmse_deg", std::to_string(yaw_rmse_deg));
  std::printf("localizer: %d frames, position RMSE %.2f mm (worst %.1f mm), yaw RMSE %.3f deg\n", n, pos_rmse * 1e3,
              worst * 1e3, yaw_rmse_deg);
  for (std::size_t k = 1; k < 4; ++k) {
    if (n_by_tags[k]) {
      std::printf("  %zu%s tags: %d frames, position RMSE %.2f mm\n", k, k == 3 ? "+" : "", n_by_tags[k],
                  1e3 * std::sqrt(sq_by_tags[k] / n_by_tags[k]));
    }
  }
  EXPECT_LT(pos_rmse, 0.005);
  EXPECT_LT(yaw_rmse_deg, 0.3);
  EXPECT_EQ(loc.stats().frames, 600);
  EXPECT_EQ(loc.stats().tags_rejected, 0);
}

TEST(Localizer, SpoofedTagIsRejectedAndBarelyMovesTheEstimate) {
  WallScene w;
  std::mt19937 rng(3);
  const Pose3 truth = w.rig(0.9, 0.05, 1.25, 4);
  // Three real tags, then tag 3's id shown at a wrong place (0.25 m away, turned 20 deg).
  DetectionFrame clean;
  for (int id : {0, 1, 2}) {
    TagObservation o;
    ASSERT_TRUE(testing::observe_tag(w.cam, truth, *w.map.find(id), 0.3, rng, &o));
    clean.tags.push_back(o);
  }
  MapTag fake = *w.map.find(3);
  fake.X_WT = w.map.find(4)->X_WT;
  fake.X_WT.translation() += Eigen::Vector3d(0, 0.1, 0.1);
  fake.X_WT.linear() = fake.X_WT.linear() * Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  TagObservation spoof;
  ASSERT_TRUE(testing::observe_tag(w.cam, truth, fake, 0.3, rng, &spoof));
  DetectionFrame spoofed = clean;
  spoofed.tags.push_back(spoof);

  Localizer a(w.map, {w.cam}, default_params());
  Localizer b(w.map, {w.cam}, default_params());
  const auto ma = a.localize(clean);
  const auto mb = b.localize(spoofed);
  ASSERT_TRUE(ma && mb);
  const double moved = (ma->X_WG.translation() - mb->X_WG.translation()).norm();
  std::printf("spoofed tag moved the estimate by %.3f mm\n", moved * 1e3);
  EXPECT_LT(moved, 0.01);
  EXPECT_LT((mb->X_WG.translation() - truth.translation()).norm(), 0.01);
  EXPECT_EQ(mb->tags_used, 3);
  EXPECT_EQ(b.stats().tags_rejected, 1);
  EXPECT_EQ(a.stats().tags_rejected, 0);
}

TEST(Localizer, UnknownAndInvalidTagsAreCountedNotUsed) {
  WallScene w;
  std::mt19937 rng(5);
  const Pose3 truth = w.rig(1.0, 0.0, 1.25, 0);
  DetectionFrame f = testing::observe_frame(w.cam, truth, w.map, 0.3, rng, 0);
  ASSERT_GE(f.tags.size(), 4u);
  TagObservation unknown = f.tags[0];
  unknown.id = 77;
  TagObservation nan = f.tags[1];
  nan.corners_px[2].x() = std::numeric_limits<double>::quiet_NaN();
  nan.corners_undistorted_px[2].x() = std::numeric_limits<double>::quiet_NaN();
  f.tags.push_back(unknown);
  f.tags.push_back(nan);
  Localizer loc(w.map, {w.cam}, default_params());
  const auto m = loc.localize(f);
  ASSERT_TRUE(m);
  EXPECT_EQ(loc.stats().tags_unknown, 1);
  EXPECT_EQ(loc.stats().observations_invalid, 1);
  EXPECT_LT((m->X_WG.translation() - truth.translation()).norm(), 0.005);
  // A frame of nothing but unknown tags gives no estimate and is counted.
  DetectionFrame only_unknown;
  only_unknown.tags = {unknown};
  EXPECT_FALSE(loc.localize(only_unknown));
  EXPECT_EQ(loc.stats().frames_without_known_tags, 1);
  // A frame from a camera that does not exist is rejected, not a crash.
  DetectionFrame bad_cam = f;
  bad_cam.camera_index = 3;
  EXPECT_FALSE(loc.localize(bad_cam));
}

TEST(Localizer, CovarianceIsConsistentOverManySeeds) {
  // NEES of the 6-DoF error under the reported covariance has mean 6 when the covariance is right.
  // With N = 300 trials the mean's standard error is ~sqrt(12/300) = 0.2.
  WallScene w;
  LocalizerParams p = default_params();
  double nees_sum = 0;
  int n = 0;
  for (unsigned seed = 0; seed < 300; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.1, 0.1);
    const Pose3 truth = w.rig(0.9 + u(rng), u(rng), 1.25 + u(rng), 10 * u(rng));
    const DetectionFrame f = testing::observe_frame(w.cam, truth, w.map, p.corner_sigma_px, rng, 0);
    Localizer loc(w.map, {w.cam}, p);
    const auto m = loc.localize(f);
    if (!m) continue;
    Vector6d e;
    e << rot_error(m->X_WG, truth), truth.translation() - m->X_WG.translation();
    nees_sum += e.dot(m->covariance.ldlt().solve(e));
    ++n;
  }
  ASSERT_GT(n, 290);
  const double mean_nees = nees_sum / n;
  std::printf("mean NEES over %d frames: %.2f (ideal 6)\n", n, mean_nees);
  // The default Huber loss (2 sigma on each tag's 8-residual block) down-weights tags in the
  // covariance too, which makes it conservative: about 5 (config/mapping/localizer.yaml). The chi2
  // inflation (5 % of frames under a right model) lowers it a little more: 5.03 without it, 4.99
  // with it on these 300 seeds. The bounds are that expectation +- 2 standard errors (0.2 each).
  EXPECT_GT(mean_nees, 5.0 - 0.4);
  EXPECT_LT(mean_nees, 6.0 + 1.0);
}

// The map's own uncertainty. A map whose tags are each off by draws from their stated sigmas (the
// localizer is given the nominal map with those sigmas, the frames are observed through the perturbed
// one): with map_uncertainty the 6-DoF NEES has mean 6 (no robust loss, so the corner part is exact);
// without it the covariance is overconfident. 300 trials, standard error 0.2 on the mean.
TagMap with_sigmas(TagMap map, double rot_sigma_rad, double pos_sigma_m) {
  for (auto& b : map.bodies)
    for (auto& t : b.tags) {
      t.rotation_sigma_rad.setConstant(rot_sigma_rad);
      t.position_sigma_m.setConstant(pos_sigma_m);
    }
  return map;
}

TagMap perturbed(TagMap map, std::mt19937& rng) {
  std::normal_distribution<double> n01;
  for (auto& b : map.bodies)
    for (auto& t : b.tags) {
      const Eigen::Vector3d dth(t.rotation_sigma_rad(0) * n01(rng), t.rotation_sigma_rad(1) * n01(rng),
                                t.rotation_sigma_rad(2) * n01(rng));
      const Eigen::Vector3d dp(t.position_sigma_m(0) * n01(rng), t.position_sigma_m(1) * n01(rng),
                               t.position_sigma_m(2) * n01(rng));
      t.X_WT.linear() = t.X_WT.linear() * so3_exp(dth);  // right-multiplied, tag frame
      t.X_WT.translation() += dp;                        // map frame
    }
  return map;
}

double mean_nees_with_uncertain_map(bool map_uncertainty) {
  WallScene w;
  const TagMap nominal = with_sigmas(w.map, 0.004, 0.003);
  LocalizerParams p = default_params();
  p.loss = RobustLoss::kNone;
  p.map_uncertainty = map_uncertainty;
  double nees_sum = 0;
  int n = 0;
  for (unsigned seed = 0; seed < 300; ++seed) {
    std::mt19937 rng(9000 + seed);
    std::uniform_real_distribution<double> u(-0.1, 0.1);
    const Pose3 truth = w.rig(0.9 + u(rng), u(rng), 1.25 + u(rng), 10 * u(rng));
    const TagMap true_map = perturbed(nominal, rng);
    const DetectionFrame f = testing::observe_frame(w.cam, truth, true_map, p.corner_sigma_px, rng, 0);
    Localizer loc(nominal, {w.cam}, p);
    const auto m = loc.localize(f);
    if (!m) continue;
    Vector6d e;
    e << rot_error(m->X_WG, truth), truth.translation() - m->X_WG.translation();
    nees_sum += e.dot(m->covariance.ldlt().solve(e));
    ++n;
    EXPECT_EQ(loc.stats().map_covariance_failures, 0);
  }
  EXPECT_GT(n, 290);
  return nees_sum / n;
}

TEST(Localizer, MapUncertaintyMakesTheCovarianceConsistentWithAnUncertainMap) {
  const double with = mean_nees_with_uncertain_map(true);
  const double without = mean_nees_with_uncertain_map(false);
  std::printf("mean NEES with a 4 mrad / 3 mm map: %.2f with the map term, %.2f without (ideal 6)\n", with, without);
  EXPECT_GT(with, 6.0 - 0.6);
  EXPECT_LT(with, 6.0 + 0.6);
  EXPECT_GT(without, 2.0 * with);  // the map error is not negligible here: the test can tell
}

// map_covariance alone against a Monte Carlo of map errors with exact corners: the pose's
// empirical covariance over 600 perturbed maps matches the first-order prediction.
TEST(Localizer, MapCovarianceMatchesAMonteCarloOfMapErrors) {
  WallScene w;
  const TagMap nominal = with_sigmas(w.map, 0.004, 0.003);
  const Pose3 truth = w.rig(0.92, 0.03, 1.24, 3.0);
  LocalizerParams p = default_params();
  p.loss = RobustLoss::kNone;
  p.chi2_inflation_min_dof = 0;
  // The prediction: the localizer's covariance minus its corner part (same frame, map term off).
  std::mt19937 rng0(1);
  const DetectionFrame exact = testing::observe_frame(w.cam, truth, nominal, 0.0, rng0, 0);
  LocalizerParams p_off = p;
  p_off.map_uncertainty = false;
  const auto with = Localizer(nominal, {w.cam}, p).localize(exact);
  const auto without = Localizer(nominal, {w.cam}, p_off).localize(exact);
  ASSERT_TRUE(with && without);
  const Matrix6d predicted = with->covariance - without->covariance;
  // The Monte Carlo: exact corners of a perturbed map, localized against the nominal map.
  Matrix6d empirical = Matrix6d::Zero();
  int n = 0;
  std::mt19937 rng(77);
  for (int k = 0; k < 600; ++k) {
    const TagMap true_map = perturbed(nominal, rng);
    std::mt19937 unused(0);
    const DetectionFrame f = testing::observe_frame(w.cam, truth, true_map, 0.0, unused, 0);
    const auto m = Localizer(nominal, {w.cam}, p_off).localize(f);
    if (!m) continue;
    Vector6d e;
    e << rot_error(m->X_WG, truth), truth.translation() - m->X_WG.translation();
    empirical += e * e.transpose();
    ++n;
  }
  ASSERT_GT(n, 590);
  empirical /= n;
  const double rel = (empirical - predicted).norm() / predicted.norm();
  std::printf("map covariance: first order vs Monte Carlo (n=%d): relative difference %.3f\n", n, rel);
  EXPECT_LT(rel, 0.15);  // Monte Carlo error of a 600-sample covariance is ~sqrt(2/600) = 6 % per entry
}

// Warm start (previous estimate, >= 2 tags, no IPPE search) must land on the same optimum as the
// full hypothesis search of a fresh localizer: same frames, poses equal to solver tolerance.
TEST(Localizer, WarmStartGivesTheSamePoseAsTheFullSearch) {
  WallScene w;
  std::mt19937 rng(21);
  Localizer warm(w.map, {w.cam}, default_params());
  double worst_p = 0, worst_r = 0;
  int compared = 0;
  for (int k = 0; k < 100; ++k) {
    const Pose3 truth = w.rig(0.9 + 0.002 * k, 0.03 * std::sin(0.1 * k), 1.25, 4.0 * std::sin(0.07 * k));
    const DetectionFrame f = testing::observe_frame(w.cam, truth, w.map, 0.3, rng, static_cast<Time>(k) * 50'000'000);
    Localizer cold(w.map, {w.cam}, default_params());
    const auto a = warm.localize(f);
    const auto b = cold.localize(f);
    ASSERT_TRUE(a && b) << k;
    worst_p = std::max(worst_p, (a->X_WG.translation() - b->X_WG.translation()).norm());
    worst_r = std::max(worst_r, rot_error(a->X_WG, b->X_WG).norm());
    EXPECT_EQ(a->tags_used, b->tags_used);
    // Both paths end in internal::refine_rig_pose, from different starting poses: the same optimum
    // gives the same covariance (RefinementCovarianceIsCeresCovariance checks what it is).
    if (k > 0) {
      EXPECT_LT((a->covariance - b->covariance).norm(), 1e-5 * b->covariance.norm()) << k;
    }
    ++compared;
  }
  std::printf("warm vs full search over %d frames: worst %.2e m, %.2e rad; %ld warm-started\n", compared, worst_p, worst_r,
              warm.stats().frames_warm_started);
  EXPECT_EQ(warm.stats().frames_warm_started, 99);  // all but the first frame
  EXPECT_EQ(warm.stats().frames_full_search, 1);
  EXPECT_LT(worst_p, 1e-6);
  EXPECT_LT(worst_r, 1e-6);
}

// With the robust loss: the reported covariance (warm start and full search alike) against
// ceres::Covariance (DENSE_SVD, loss applied) of the same residuals at the reported pose, built here
// from the detections. 1 px corner noise, so that Huber's loss is active on some tags.
TEST(Localizer, RefinementCovarianceIsCeresCovariance) {
  WallScene w;
  std::mt19937 rng(5);
  LocalizerParams p = default_params();
  ASSERT_EQ(p.loss, RobustLoss::kHuber);
  p.chi2_inflation_min_dof = 0;  // the corner part alone (the exact map adds nothing)
  Localizer loc(w.map, {w.cam}, p);
  for (int k = 0; k < 4; ++k) {
    const Pose3 truth = w.rig(0.95, 0.005 * k, 1.22, 0.5 * k);
    const DetectionFrame f = testing::observe_frame(w.cam, truth, w.map, 1.0, rng, static_cast<Time>(k) * 50'000'000);
    const auto m = loc.localize(f);
    ASSERT_TRUE(m) << k;
    ASSERT_EQ(m->tags_used, static_cast<int>(f.tags.size())) << k;
    auto q = internal::to_qstore(m->X_WG.linear());
    Eigen::Vector3d t = m->X_WG.translation();
    ceres::Problem problem;
    problem.AddParameterBlock(q.data(), 4, new internal::RightQuaternionManifold);
    problem.AddParameterBlock(t.data(), 3);
    for (const TagObservation& tag : f.tags) {
      internal::RigObs o;
      o.X_WT = w.map.find(tag.id)->X_WT;
      o.size_m = w.map.find(tag.id)->size_m;
      ASSERT_TRUE(internal::prepare_rig_corners(w.cam, tag, p.corner_sigma_px, &o));
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<internal::RigCornersResidual, 8, 4, 3>(
                                   new internal::RigCornersResidual(internal::make_rig_residual(o, w.cam))),
                               new ceres::HuberLoss(p.loss_scale), q.data(), t.data());
    }
    ceres::Covariance::Options copt;
    copt.algorithm_type = ceres::DENSE_SVD;
    copt.apply_loss_function = true;
    ceres::Covariance cov(copt);
    const std::vector<std::pair<const double*, const double*>> blocks{
        {q.data(), q.data()}, {q.data(), t.data()}, {t.data(), t.data()}};
    ASSERT_TRUE(cov.Compute(blocks, &problem));
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> qq, qp, pp;
    cov.GetCovarianceBlockInTangentSpace(q.data(), q.data(), qq.data());
    cov.GetCovarianceBlockInTangentSpace(q.data(), t.data(), qp.data());
    cov.GetCovarianceBlockInTangentSpace(t.data(), t.data(), pp.data());
    Matrix6d expected;
    expected << qq, qp, qp.transpose(), pp;
    expected *= p.covariance_scale;
    EXPECT_LT((m->covariance - expected).norm(), 1e-6 * expected.norm()) << "frame " << k << "\n"
                                                                         << m->covariance << "\n\n" << expected;
  }
  EXPECT_EQ(loc.stats().frames_full_search, 1);
  EXPECT_EQ(loc.stats().frames_warm_started, 3);
}

// The covariance against an independent derivation: sigma^2 (J^T J)^-1 with J the central-difference
// Jacobian of the DISTORTED reprojection (CameraModel::project, no whitening, no Ceres) with respect
// to the right-multiplied rotation vector and the position, at the returned pose. The localizer
// whitens ideal-pixel residuals by the distortion Jacobian, which equals this to first order; all
// residuals are inside Huber's quadratic region here (0.3 px noise, 1 px threshold).
TEST(Localizer, WarmStartCovarianceMatchesAnIndependentJacobian) {
  WallScene w;
  std::mt19937 rng(8);
  // No robust loss: the loss acts on each tag's 8-residual block (norm threshold 2 sigma), which
  // down-weights some tags even at this noise; with the loss the refinement is checked against
  // ceres::Covariance instead (RefinementCovarianceIsCeresCovariance).
  LocalizerParams p = default_params();
  p.loss = RobustLoss::kNone;
  p.chi2_inflation_min_dof = 0;  // the corner part alone (the exact map adds nothing)
  Localizer loc(w.map, {w.cam}, p);
  for (int k = 0; k < 5; ++k) {
    const Pose3 truth = w.rig(0.95, 0.005 * k, 1.22, 0.5 * k);  // camera-rate motion: 5 mm, 0.5 deg
    const DetectionFrame f = testing::observe_frame(w.cam, truth, w.map, 0.3, rng, static_cast<Time>(k) * 50'000'000);
    const auto m = loc.localize(f);
    ASSERT_TRUE(m);
    if (k == 0) continue;
    ASSERT_EQ(loc.stats().frames_warm_started, k);
    auto project_all = [&](const Pose3& X_WG) {
      Eigen::VectorXd out(8 * static_cast<int>(f.tags.size()));
      const Pose3 X_CW = (X_WG * w.cam.X_GC()).inverse();
      for (std::size_t j = 0; j < f.tags.size(); ++j) {
        const MapTag& t = *w.map.find(f.tags[j].id);
        for (int c = 0; c < 4; ++c) {
          Eigen::Vector2d px;
          EXPECT_TRUE(w.cam.project(X_CW * (t.X_WT * tag_corner_in_tag(c, t.size_m)), &px));
          out.segment<2>(8 * static_cast<int>(j) + 2 * c) = px;
        }
      }
      return out;
    };
    Eigen::MatrixXd J(8 * static_cast<int>(f.tags.size()), 6);
    const double h = 1e-6;
    for (int d = 0; d < 6; ++d) {
      Vector6d delta = Vector6d::Zero();
      delta[d] = h;
      auto perturbed = [&](double sgn) {
        Pose3 T = m->X_WG;
        T.linear() = m->X_WG.linear() * Eigen::AngleAxisd(sgn * delta.head<3>().norm(),
                                                              delta.head<3>().norm() > 0 ? delta.head<3>().normalized()
                                                                                         : Eigen::Vector3d::UnitX())
                                                 .toRotationMatrix();
        T.translation() += sgn * delta.tail<3>();
        return project_all(T);
      };
      J.col(d) = (perturbed(1) - perturbed(-1)) / (2 * h);
    }
    const Matrix6d expected = p.corner_sigma_px * p.corner_sigma_px * (J.transpose() * J).inverse();
    const double rel = (m->covariance - expected).norm() / expected.norm();
    EXPECT_LT(rel, 0.02) << "frame " << k << "\n" << m->covariance << "\n\n" << expected;
  }
}

// NEES of warm-started frames (one localizer, one scene, independent noise per frame). Without a
// robust loss, so that the expectation is exactly 6 (Huber down-weights the ~5 % of residuals beyond
// 2 sigma in the covariance too, which makes it conservative); 300 trials: standard error 0.2.
TEST(Localizer, WarmStartCovarianceIsConsistent) {
  WallScene w;
  LocalizerParams p = default_params();
  p.loss = RobustLoss::kNone;
  Localizer loc(w.map, {w.cam}, p);
  const Pose3 truth = w.rig(0.92, 0.03, 1.24, 3.0);
  double nees_sum = 0;
  int n = 0;
  for (unsigned seed = 0; seed < 300; ++seed) {
    std::mt19937 rng(500 + seed);
    const DetectionFrame f = testing::observe_frame(w.cam, truth, w.map, p.corner_sigma_px, rng,
                                                    static_cast<Time>(seed) * 50'000'000);
    const auto m = loc.localize(f);
    if (!m || seed == 0) continue;
    Vector6d e;
    e << rot_error(m->X_WG, truth), truth.translation() - m->X_WG.translation();
    nees_sum += e.dot(m->covariance.ldlt().solve(e));
    ++n;
  }
  ASSERT_GT(n, 290);
  EXPECT_GT(loc.stats().frames_warm_started, 290);
  const double mean_nees = nees_sum / n;
  std::printf("warm-started mean NEES over %d frames: %.2f (ideal 6)\n", n, mean_nees);
  EXPECT_GT(mean_nees, 6.0 - 0.6);
  EXPECT_LT(mean_nees, 6.0 + 0.6);
}

// A tag moved by 2 cm (~10 px here: inside consensus_px, so the warm path is taken) is rejected by
// the post-refinement gate and barely moves the estimate.
TEST(Localizer, WarmStartRejectsASlightlyMovedTag) {
  WallScene w;
  std::mt19937 rng(13);
  const Pose3 truth = w.rig(0.9, 0.05, 1.25, 4);
  Localizer loc(w.map, {w.cam}, default_params());
  const DetectionFrame first = testing::observe_frame(w.cam, truth, w.map, 0.3, rng, 0);
  ASSERT_TRUE(loc.localize(first));
  DetectionFrame clean;
  clean.capture_stamp = 50'000'000;
  for (int id : {0, 1, 2}) {
    TagObservation o;
    ASSERT_TRUE(testing::observe_tag(w.cam, truth, *w.map.find(id), 0.3, rng, &o));
    clean.tags.push_back(o);
  }
  MapTag moved = *w.map.find(3);
  moved.X_WT.translation() += Eigen::Vector3d(0, 0.02, 0.0);
  TagObservation o;
  ASSERT_TRUE(testing::observe_tag(w.cam, truth, moved, 0.3, rng, &o));
  DetectionFrame spoofed = clean;
  spoofed.tags.push_back(o);
  Localizer ref(w.map, {w.cam}, default_params());
  const auto mc = ref.localize(clean);
  const auto ms = loc.localize(spoofed);
  ASSERT_TRUE(mc && ms);
  EXPECT_EQ(loc.stats().frames_warm_started, 1);
  EXPECT_EQ(ms->tags_used, 3);
  EXPECT_EQ(loc.stats().tags_rejected, 1);
  EXPECT_LT((ms->X_WG.translation() - mc->X_WG.translation()).norm(), 0.01);
}

// Oblique single-tag views (15-35 deg off the tag normal, 1.6 m): weak perspective makes the two
// IPPE solutions fit about equally well, and they differ by roughly twice the view angle.
Pose3 oblique_view(int i) {
  const double theta = deg_to_rad(15.0 + 20.0 * (i % 50) / 50.0) * (i % 2 ? 1 : -1);
  const double d = 1.6;
  const Eigen::Vector3d tag(2.0, 0.0, 1.1);
  return make_pose(rotation_from_rpy(0.02, -0.03, -theta + deg_to_rad(3.0 * std::sin(i))),
                   tag + Eigen::Vector3d(-d * std::cos(theta), d * std::sin(theta), 0.0));
}
constexpr double kFlipNoisePx = 0.5;

// The two IPPE solutions of one observation as rig poses (OpenCV directly, independent of the
// localizer), and whether `est` lies on the same branch as the truth: closer to the solution nearer
// the truth than to the other. Solutions within 5 deg of each other are one branch.
bool on_true_branch(const WallScene& w, const TagObservation& o, const Pose3& truth, const Pose3& est) {
  const MapTag& tag = *w.map.find(o.id);
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d q = tag_corner_in_tag(c, tag.size_m);
    obj.emplace_back(q.x(), q.y(), q.z());
    img.emplace_back(o.corners_undistorted_px[c].x(), o.corners_undistorted_px[c].y());
  }
  std::vector<cv::Mat> rv, tv;
  cv::solvePnPGeneric(obj, img, w.cam.K(), cv::noArray(), rv, tv, false, cv::SOLVEPNP_IPPE_SQUARE);
  std::vector<Eigen::Matrix3d> R_rig;
  for (std::size_t s = 0; s < rv.size(); ++s) {
    cv::Matx33d Rcv;
    cv::Rodrigues(rv[s], Rcv);
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = Rcv(r, c);
    // R_WG = R_WT * R_CT^T * R_CG
    R_rig.push_back(tag.X_WT.linear() * R.transpose() * w.cam.X_GC().linear().transpose());
  }
  if (R_rig.size() < 2) return true;
  auto dist = [](const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return Eigen::AngleAxisd(a.transpose() * b).angle(); };
  if (dist(R_rig[0], R_rig[1]) < deg_to_rad(5.0)) return true;
  const bool first_true = dist(R_rig[0], truth.linear()) < dist(R_rig[1], truth.linear());
  const Eigen::Matrix3d& good = first_true ? R_rig[0] : R_rig[1];
  const Eigen::Matrix3d& bad = first_true ? R_rig[1] : R_rig[0];
  return dist(good, est.linear()) < dist(bad, est.linear());
}

// The same tag seen from below/above (elevation 8-18 deg): here the flip tilts the rig, so gravity
// (the level-rig default hint) can tell the solutions apart.
Pose3 elevated_view(int i) {
  const double theta = deg_to_rad(6.0 + 8.0 * (i % 50) / 50.0) * (i % 2 ? 1 : -1);
  const double d = 1.6;
  const Eigen::Vector3d tag(2.0, 0.0, 1.1);
  return make_pose(rotation_from_rpy(0.02, -0.03, deg_to_rad(3.0 * std::sin(i))),
                   tag + Eigen::Vector3d(-d * std::cos(theta), 0.0, d * std::sin(theta)));
}

// Corner noise of the real pipeline: the rendered tank survey's detections are off the true corners
// by a median 0.13 px (`netpen map --compare-scenario`, docs/mapping.md).
constexpr double kPipelineNoisePx = 0.2;

DetectionFrame single_tag_frame(const WallScene& w, const Pose3& truth, int i, double noise_px = kFlipNoisePx) {
  std::mt19937 rng(1000 + i);
  TagObservation o;
  EXPECT_TRUE(testing::observe_tag(w.cam, truth, *w.map.find(1), noise_px, rng, &o)) << i;
  DetectionFrame f;
  f.capture_stamp = static_cast<Time>(i) * 50'000'000;
  f.tags = {o};
  return f;
}

TEST(Localizer, GravityResolvesSingleTagFlipsThatTiltTheRig) {
  WallScene w;
  int by_gravity = 0, localized = 0, wrong = 0;
  double worst_deg = 0;
  for (int i = 0; i < 200; ++i) {
    const Pose3 truth = elevated_view(i);
    Localizer loc(w.map, {w.cam}, default_params());  // fresh: no previous estimate
    const DetectionFrame f = single_tag_frame(w, truth, i);
    const auto m = loc.localize(f);
    by_gravity += static_cast<int>(loc.stats().flips_by_gravity);
    if (!m) continue;
    ++localized;
    if (!on_true_branch(w, f.tags[0], truth, m->X_WG)) ++wrong;
    worst_deg = std::max(worst_deg, rad_to_deg(rot_error(m->X_WG, truth).norm()));
  }
  std::printf("elevated single-tag frames: %d localized, %d decided by gravity, %d on the wrong flip, worst rotation "
              "error %.2f deg (noise-limited: one small tag)\n",
              localized, by_gravity, wrong, worst_deg);
  // Gravity decides only when the branches' tilts differ by more than 8 deg; the lowest elevations
  // (6-8 deg: ~12-16 deg apart, minus noise) are partly refused rather than guessed (~17 %).
  EXPECT_GT(localized, 150);
  EXPECT_GT(by_gravity, 100);
  // One 39 px tag at 0.5 px noise: the refined pose is noise-limited (see worst error), and in a
  // rare frame noise carries it across to the other branch.
  EXPECT_LE(wrong, 3);
}

// Review defect: the single-tag branch count was hyps - 1 whenever a previous estimate was given,
// though the tilt gate may have dropped the previous estimate's hypothesis. Here it is dropped
// (the rig was rolled 20 deg a frame ago, the gravity hint is now level, max_tilt 10 deg) and so
// is the flip branch (it tilts the rig by ~2x the elevation): one branch is left and gravity decided.
// The old count (1 - 1 = 0) returned no pose.
TEST(Localizer, SingleTagBranchCountIgnoresADroppedPreviousEstimate) {
  WallScene w;
  LocalizerParams p = default_params();
  p.max_tilt_deg = 10.0;
  int localized = 0, by_gravity = 0, wrong = 0;
  for (int i = 0; i < 20; ++i) {
    Localizer loc(w.map, {w.cam}, p);
    std::mt19937 rng(50 + i);
    const Pose3 rolled = make_pose(rotation_from_rpy(deg_to_rad(20.0), 0.0, 0.0), Eigen::Vector3d(0.6, 0.0, 1.2));
    const Eigen::Vector3d g_W(0.0, 0.0, -9.81);
    loc.set_gravity_hint(rolled.linear().transpose() * g_W);
    DetectionFrame first = testing::observe_frame(w.cam, rolled, w.map, kPipelineNoisePx, rng, 0);
    ASSERT_GE(first.tags.size(), 2u);
    ASSERT_TRUE(loc.localize(first));
    loc.set_gravity_hint(g_W);  // level now
    const Pose3 truth = make_pose(rotation_from_rpy(0.0, 0.0, 0.0),
                                  Eigen::Vector3d(2.0, 0.0, 1.1) + Eigen::Vector3d(-1.6 * std::cos(0.25), 0.0,
                                                                                   1.6 * std::sin(0.25)));
    DetectionFrame f = single_tag_frame(w, truth, i, kPipelineNoisePx);
    f.capture_stamp = 50'000'000;  // 0.05 s after the first: the previous estimate is recent
    const auto m = loc.localize(f);
    if (!m) continue;
    ++localized;
    by_gravity += static_cast<int>(loc.stats().flips_by_gravity);
    if (!on_true_branch(w, f.tags[0], truth, m->X_WG)) ++wrong;
  }
  EXPECT_EQ(localized, 20);
  EXPECT_EQ(by_gravity, 20);
  EXPECT_EQ(wrong, 0);
}

// Premise (changed in session 2): at 0.5 px on one 39 px tag the two IPPE branches are often not
// separate minima at all (TheFlipSceneReallyIsAmbiguous), so "never on the wrong branch" is not
// attainable there by any rule. At the real pipeline's corner noise (0.2 px, above the 0.13 px
// median measured on the rendered survey) the branches are distinct and history must decide them.
TEST(Localizer, PreviousEstimateResolvesSingleTagYawFlips) {
  // Seen from the side, the flip is a yaw flip: only history helps. One multi-tag frame starts the
  // sequence, then 200 single-tag frames along a smooth path.
  WallScene w;
  Localizer loc(w.map, {w.cam}, default_params());
  std::mt19937 rng(9);
  const Pose3 start = oblique_view(0);
  const DetectionFrame first = testing::observe_frame(w.cam, start, w.map, kPipelineNoisePx, rng, 0);
  ASSERT_GE(first.tags.size(), 2u);
  ASSERT_TRUE(loc.localize(first));
  double worst_deg = 0;
  int localized = 0, wrong = 0;
  for (int i = 1; i <= 200; ++i) {
    const Pose3 truth = start * make_pose(Eigen::Matrix3d(Eigen::AngleAxisd(0.001 * i, Eigen::Vector3d::UnitZ())),
                                          Eigen::Vector3d(0.0005 * i, 0.0005 * i, 0));
    const DetectionFrame f = single_tag_frame(w, truth, i, kPipelineNoisePx);
    const auto m = loc.localize(f);
    if (!m) continue;
    ++localized;
    if (!on_true_branch(w, f.tags[0], truth, m->X_WG)) ++wrong;
    worst_deg = std::max(worst_deg, rad_to_deg(rot_error(m->X_WG, truth).norm()));
  }
  std::printf("side-view sequence: %d localized, %ld decided by the previous estimate, %d on the wrong flip, worst "
              "%.2f deg\n", localized, loc.stats().flips_by_previous, wrong, worst_deg);
  // A frame whose refined pose slides toward the other branch is refused, not guessed (~1 %).
  EXPECT_GE(localized, 190);
  EXPECT_GT(loc.stats().flips_by_previous, 100);
  EXPECT_EQ(wrong, 0);
}

// Fresh localizer, side views at 0.5 px: gravity cannot see a yaw flip, so only a chi2 gap the noise
// cannot make may decide; most frames are refused (~86 %), and the few accepted must be right.
TEST(Localizer, UndecidableSingleTagFlipsGiveNoPoseRatherThanAWrongOne) {
  WallScene w;
  int ambiguous = 0, localized = 0, wrong = 0;
  double worst_deg = 0;
  for (int i = 0; i < 200; ++i) {
    const Pose3 truth = oblique_view(i);
    Localizer loc(w.map, {w.cam}, default_params());
    const DetectionFrame f = single_tag_frame(w, truth, i);
    const auto m = loc.localize(f);
    ambiguous += static_cast<int>(loc.stats().frames_ambiguous);
    if (!m) continue;
    ++localized;
    if (!on_true_branch(w, f.tags[0], truth, m->X_WG)) ++wrong;
    worst_deg = std::max(worst_deg, rad_to_deg(rot_error(m->X_WG, truth).norm()));
  }
  std::printf("side-view fresh frames: %d localized, %d refused as ambiguous, %d on the wrong flip, worst %.2f deg\n",
              localized, ambiguous, wrong, worst_deg);
  EXPECT_GT(ambiguous, 0);
  EXPECT_EQ(localized + ambiguous, 200);
  // Accepted by the error ratio alone, a few may still be wrong; they must be rare.
  EXPECT_LE(wrong, 4);
}

TEST(Localizer, TheFlipSceneReallyIsAmbiguous) {
  // Control for the test above, independent of netpen's solver: on the same frames, OpenCV's
  // lowest-error IPPE solution is the wrong flip for a fair share of them, so picking by
  // reprojection error alone would fail the bound there.
  WallScene w;
  int wrong = 0, n = 0;
  for (int i = 0; i < 200; ++i) {
    std::mt19937 rng(1000 + i);
    const Pose3 truth = oblique_view(i);
    const MapTag& tag = *w.map.find(1);
    TagObservation o;
    if (!testing::observe_tag(w.cam, truth, tag, kFlipNoisePx, rng, &o)) continue;
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d q = tag_corner_in_tag(c, tag.size_m);
      obj.emplace_back(q.x(), q.y(), q.z());
      img.emplace_back(o.corners_undistorted_px[c].x(), o.corners_undistorted_px[c].y());
    }
    std::vector<cv::Mat> rv, tv;
    cv::solvePnPGeneric(obj, img, w.cam.K(), cv::noArray(), rv, tv, false, cv::SOLVEPNP_IPPE_SQUARE);
    ASSERT_FALSE(rv.empty());
    cv::Matx33d Rcv;
    cv::Rodrigues(rv[0], Rcv);
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = Rcv(r, c);
    const Pose3 X_CT_true = (truth * w.cam.X_GC()).inverse() * tag.X_WT;
    if (rad_to_deg(Eigen::AngleAxisd(R.transpose() * X_CT_true.linear()).angle()) > 10.0) ++wrong;
    ++n;
  }
  std::printf("lowest-error IPPE solution is the wrong flip in %d / %d frames\n", wrong, n);
  EXPECT_EQ(n, 200);
  EXPECT_GT(wrong, 5);
}

TEST(LocalizerParams, DefaultFileParsesAndUnknownKeysAreRejected) {
  const LocalizerParams p = default_params();
  EXPECT_GT(p.corner_sigma_px, 0);
  const std::string text = io::read_file(NETPEN_CONFIG_DIR "/mapping/localizer.yaml");
  const io::YamlNode bad = io::YamlNode::parse_string(text + "  bogus_key: 1\n", "localizer.yaml");
  EXPECT_THROW(parse_localizer_params(bad.at("localizer")), io::ConfigError);
  const io::YamlNode nan = io::YamlNode::parse_string(
      "localizer:\n  corner_sigma_px: .nan\n", "localizer.yaml");
  EXPECT_THROW(parse_localizer_params(nan.at("localizer")), io::ConfigError);
}

}  // namespace
}  // namespace netpen::mapping
