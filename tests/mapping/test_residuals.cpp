// Residuals of the mapping problems (internal/tag_residual.hpp, rig_residual.hpp,
// odometry_residual.hpp, prior_residuals.hpp): values against an independent evaluation (Eigen
// poses and an explicit pinhole projection), and Ceres' autodiff Jacobians against central
// differences of the residual functions, in the ambient parameters and in the manifolds' tangents.
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include "netpen/core/pose.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/mapping/internal/manifolds.hpp"
#include "netpen/mapping/internal/measurement_residuals.hpp"
#include "netpen/mapping/internal/odometry_residual.hpp"
#include "netpen/mapping/internal/prior_residuals.hpp"
#include "netpen/mapping/internal/rig_residual.hpp"
#include "netpen/mapping/internal/tag_residual.hpp"

namespace netpen::mapping::internal {
namespace {

// Autodiff Jacobians (row-major, per block) of `cost` at `params` against central differences.
void expect_jacobians_match(const ceres::CostFunction& cost, std::vector<std::vector<double>> params,
                            double h, double tol) {
  const int nres = cost.num_residuals();
  const auto& sizes = cost.parameter_block_sizes();
  ASSERT_EQ(sizes.size(), params.size());
  std::vector<const double*> ptrs;
  for (const auto& p : params) ptrs.push_back(p.data());
  std::vector<std::vector<double>> jac(params.size());
  std::vector<double*> jptrs;
  for (std::size_t b = 0; b < params.size(); ++b) {
    jac[b].assign(static_cast<std::size_t>(nres * sizes[b]), 0.0);
    jptrs.push_back(jac[b].data());
  }
  std::vector<double> r0(static_cast<std::size_t>(nres));
  ASSERT_TRUE(cost.Evaluate(ptrs.data(), r0.data(), jptrs.data()));
  double scale = 0;
  for (std::size_t b = 0; b < params.size(); ++b) {
    for (int k = 0; k < sizes[b]; ++k) {
      const double saved = params[b][static_cast<std::size_t>(k)];
      std::vector<double> rp(static_cast<std::size_t>(nres)), rm(static_cast<std::size_t>(nres));
      params[b][static_cast<std::size_t>(k)] = saved + h;
      ASSERT_TRUE(cost.Evaluate(ptrs.data(), rp.data(), nullptr));
      params[b][static_cast<std::size_t>(k)] = saved - h;
      ASSERT_TRUE(cost.Evaluate(ptrs.data(), rm.data(), nullptr));
      params[b][static_cast<std::size_t>(k)] = saved;
      for (int i = 0; i < nres; ++i) {
        const double num = (rp[static_cast<std::size_t>(i)] - rm[static_cast<std::size_t>(i)]) / (2 * h);
        const double ad = jac[b][static_cast<std::size_t>(i * sizes[b] + k)];
        scale = std::max(scale, std::abs(num));
        EXPECT_NEAR(ad, num, tol * std::max(1.0, std::abs(num))) << "block " << b << " column " << k << " row " << i;
      }
    }
  }
  EXPECT_GT(scale, 1e-3);  // the check is not vacuous
}

std::vector<double> pose_block(const Pose3& T) {
  const auto q = to_qstore(T.linear());
  return {q[0], q[1], q[2], q[3], T.translation().x(), T.translation().y(), T.translation().z()};
}
std::vector<double> q_block(const Eigen::Matrix3d& R) {
  const auto q = to_qstore(R);
  return {q[0], q[1], q[2], q[3]};
}
std::vector<double> v_block(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Matrix3d rot(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A camera 2 m in front of a tag, slightly off-axis, on a rig with an offset camera.
struct Scene {
  Pose3 X_WG = make_pose(rot(0.05, -0.03, 0.4), Eigen::Vector3d(1.0, 2.0, 3.0));
  // Rig x forward, camera z forward.
  Pose3 X_GC = make_pose((Eigen::Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished() * rot(0.02, 0.01, -0.03),
                              Eigen::Vector3d(0.15, 0.02, 0.05));
  Pose3 X_WT;
  double size_m = 0.16;
  double fx = 520, fy = 515, cx = 322, cy = 238;
  std::array<Eigen::Matrix2d, 4> W;
  std::array<Eigen::Vector2d, 4> u_meas;
  Scene() {
    // The tag 2 m ahead of the camera, facing it, turned a little.
    const Pose3 X_CT = make_pose(rot(3.0, 0.2, 0.1), Eigen::Vector3d(0.1, -0.05, 2.0));
    X_WT = X_WG * X_GC * X_CT;
    for (int i = 0; i < 4; ++i) {
      W[static_cast<std::size_t>(i)] << 2.0, 0.1 * i, -0.05, 1.8;
      u_meas[static_cast<std::size_t>(i)] = Eigen::Vector2d(300 + 10 * i, 240 - 7 * i);
    }
  }
  // The whitened residuals, computed independently of the functors.
  std::array<double, 8> expected(const Pose3& T_mr, const Pose3& T_mt, const Pose3& T_rc) const {
    std::array<double, 8> r{};
    const Pose3 T_ct = T_rc.inverse() * T_mr.inverse() * T_mt;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p = T_ct * tag_corner_in_tag(i, size_m);
      const Eigen::Vector2d e(fx * p.x() / p.z() + cx - u_meas[static_cast<std::size_t>(i)].x(),
                              fy * p.y() / p.z() + cy - u_meas[static_cast<std::size_t>(i)].y());
      const Eigen::Vector2d w = W[static_cast<std::size_t>(i)] * e;
      r[static_cast<std::size_t>(2 * i)] = w.x();
      r[static_cast<std::size_t>(2 * i + 1)] = w.y();
    }
    return r;
  }
};

// The map problem's functor for the scene's tag seen by its camera.
TagCornersResidual tag_functor(const Scene& s) {
  TagCornersResidual f;
  for (int i = 0; i < 4; ++i) f.p_tag[static_cast<std::size_t>(i)] = tag_corner_in_tag(i, s.size_m);
  f.u_meas = s.u_meas;
  f.W = s.W;
  f.fx = s.fx, f.fy = s.fy, f.cx = s.cx, f.cy = s.cy;
  return f;
}

TEST(Residuals, TagCornersValueAndJacobians) {
  const Scene s;
  const TagCornersResidual f = tag_functor(s);
  const auto x = pose_block(s.X_WG);
  const auto qt = q_block(s.X_WT.linear()), pt = v_block(s.X_WT.translation());
  const auto qc = q_block(s.X_GC.linear()), pc = v_block(s.X_GC.translation());
  double r[8];
  ASSERT_TRUE(f(x.data(), qt.data(), pt.data(), qc.data(), pc.data(), r));
  const auto e = s.expected(s.X_WG, s.X_WT, s.X_GC);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(r[i], e[static_cast<std::size_t>(i)], 1e-9) << i;
  EXPECT_GT(std::abs(e[0]), 1.0);  // not a trivially zero residual
  const ceres::AutoDiffCostFunction<TagCornersResidual, 8, 7, 4, 3, 4, 3> cost(new TagCornersResidual(f));
  expect_jacobians_match(cost, {x, qt, pt, qc, pc}, 1e-7, 1e-5);
  // Turned around (the camera looks away from the tag): the step is rejected.
  const auto xb = pose_block(s.X_WG * make_pose(rot(0, 0, 3.14159), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(f(xb.data(), qt.data(), pt.data(), qc.data(), pc.data(), r));
}

// The analytic cost against Ceres' automatic derivatives of the same expression: equal residuals
// and ambient Jacobians, at the scene and at random parameters, quaternions off the unit sphere
// included (the formulas, not only the rotations, are differentiated alike); and against central
// differences.
TEST(Residuals, TagCornersAnalyticCostMatchesAutodiff) {
  const Scene s;
  const TagCornersResidual f = tag_functor(s);
  const ceres::AutoDiffCostFunction<TagCornersResidual, 8, 7, 4, 3, 4, 3> autodiff(new TagCornersResidual(f));
  const TagCornersCost analytic(f);
  std::vector<double> x = pose_block(s.X_WG);
  std::vector<double> qt = q_block(s.X_WT.linear()), pt = v_block(s.X_WT.translation());
  std::vector<double> qc = q_block(s.X_GC.linear()), pc = v_block(s.X_GC.translation());
  expect_jacobians_match(analytic, {x, qt, pt, qc, pc}, 1e-7, 1e-5);
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::vector<double>> params = {x, qt, pt, qc, pc};
    if (trial > 0) {
      // Small random changes of every coordinate (quaternion norms then 1 +- a few 1e-2).
      for (auto& b : params) {
        for (double& v : b) v += 0.02 * n(rng);
      }
    }
    const double* ptrs[5] = {params[0].data(), params[1].data(), params[2].data(), params[3].data(), params[4].data()};
    std::array<std::vector<double>, 5> ja, jb;
    double* pa[5];
    double* pb[5];
    const int sizes[5] = {7, 4, 3, 4, 3};
    for (int b = 0; b < 5; ++b) {
      ja[static_cast<std::size_t>(b)].assign(static_cast<std::size_t>(8 * sizes[b]), 0.0);
      jb[static_cast<std::size_t>(b)].assign(static_cast<std::size_t>(8 * sizes[b]), 0.0);
      pa[b] = ja[static_cast<std::size_t>(b)].data();
      pb[b] = jb[static_cast<std::size_t>(b)].data();
    }
    double ra[8], rb[8];
    const bool oka = autodiff.Evaluate(ptrs, ra, pa);
    const bool okb = analytic.Evaluate(ptrs, rb, pb);
    ASSERT_EQ(oka, okb) << "trial " << trial;
    if (!oka) continue;
    ++compared;
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(rb[i], ra[i], 1e-9 * (1.0 + std::abs(ra[i]))) << "trial " << trial;
    for (int b = 0; b < 5; ++b) {
      double scale = 1.0;
      for (double v : ja[static_cast<std::size_t>(b)]) scale = std::max(scale, std::abs(v));
      for (std::size_t k = 0; k < ja[static_cast<std::size_t>(b)].size(); ++k) {
        EXPECT_NEAR(jb[static_cast<std::size_t>(b)][k], ja[static_cast<std::size_t>(b)][k], 1e-10 * scale)
            << "trial " << trial << " block " << b << " entry " << k;
      }
    }
    // Residuals only (no Jacobians requested), and a subset of the Jacobians.
    double rc[8];
    ASSERT_TRUE(analytic.Evaluate(ptrs, rc, nullptr));
    double* some[5] = {nullptr, pb[1], nullptr, nullptr, pb[4]};
    ASSERT_TRUE(analytic.Evaluate(ptrs, rc, some));
    for (int i = 0; i < 8; ++i) EXPECT_EQ(rc[i], rb[i]);
  }
  EXPECT_GT(compared, 190);
  // Turned around: rejected by both.
  const auto xb = pose_block(s.X_WG * make_pose(rot(0, 0, 3.14159), Eigen::Vector3d::Zero()));
  const double* back[5] = {xb.data(), qt.data(), pt.data(), qc.data(), pc.data()};
  double r[8];
  EXPECT_FALSE(analytic.Evaluate(back, r, nullptr));
}

TEST(Residuals, TagCornersTangentJacobianMatchesPerturbationOnTheManifold) {
  // J_tangent = J_ambient * PlusJacobian against differences of r(Plus(x, +-h e_k)).
  const Scene s;
  const TagCornersResidual f = tag_functor(s);
  const auto x = pose_block(s.X_WG);
  const auto qt = q_block(s.X_WT.linear()), pt = v_block(s.X_WT.translation());
  const auto qc = q_block(s.X_GC.linear()), pc = v_block(s.X_GC.translation());
  const ceres::AutoDiffCostFunction<TagCornersResidual, 8, 7, 4, 3, 4, 3> cost(new TagCornersResidual(f));
  const double* ptrs[5] = {x.data(), qt.data(), pt.data(), qc.data(), pc.data()};
  Eigen::Matrix<double, 8, 7, Eigen::RowMajor> J_pose;
  Eigen::Matrix<double, 8, 4, Eigen::RowMajor> J_qt, J_qc;
  Eigen::Matrix<double, 8, 3, Eigen::RowMajor> J_pt, J_pc;
  double* jac[5] = {J_pose.data(), J_qt.data(), J_pt.data(), J_qc.data(), J_pc.data()};
  double r0[8];
  ASSERT_TRUE(cost.Evaluate(ptrs, r0, jac));
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
  ASSERT_TRUE(PoseManifold().PlusJacobian(x.data(), P.data()));
  const Eigen::Matrix<double, 8, 6> J_tangent = J_pose * P;
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    std::array<double, 7> xp{}, xm{};
    d[k] = h;
    PosePlus().Plus(x.data(), d.data(), xp.data());
    d[k] = -h;
    PosePlus().Plus(x.data(), d.data(), xm.data());
    // The same perturbation, independently: R exp(dtheta), p + dp, through the Scene's evaluation.
    Eigen::Vector3d dth = Eigen::Vector3d::Zero(), dp = Eigen::Vector3d::Zero();
    if (k < 3) dth[k] = h; else dp[k - 3] = h;
    const auto pose_plus = [&](double sgn) {
      const Eigen::Vector3d t = sgn * dth;
      return make_pose(s.X_WG.linear() * Eigen::AngleAxisd(t.norm(), t.normalized()).toRotationMatrix(),
                       s.X_WG.translation() + sgn * dp);
    };
    const auto ep = s.expected(k < 3 ? pose_plus(1.0) : make_pose(s.X_WG.linear(), s.X_WG.translation() + dp),
                               s.X_WT, s.X_GC);
    const auto em = s.expected(k < 3 ? pose_plus(-1.0) : make_pose(s.X_WG.linear(), s.X_WG.translation() - dp),
                               s.X_WT, s.X_GC);
    double rp[8], rm[8];
    ASSERT_TRUE(f(xp.data(), qt.data(), pt.data(), qc.data(), pc.data(), rp));
    ASSERT_TRUE(f(xm.data(), qt.data(), pt.data(), qc.data(), pc.data(), rm));
    for (int i = 0; i < 8; ++i) {
      const double num = (rp[i] - rm[i]) / (2 * h);
      const double indep = (ep[static_cast<std::size_t>(i)] - em[static_cast<std::size_t>(i)]) / (2 * h);
      EXPECT_NEAR(J_tangent(i, k), num, 1e-4 * std::max(1.0, std::abs(num))) << i << "," << k;
      EXPECT_NEAR(J_tangent(i, k), indep, 1e-4 * std::max(1.0, std::abs(indep))) << i << "," << k;
    }
  }
}

// The localizer's functor for the scene's tag seen by its camera.
RigCornersResidual rig_functor(const Scene& s) {
  RigObs o;
  o.X_WT = s.X_WT;
  o.size_m = s.size_m;
  o.ideal_px = s.u_meas;
  o.W = s.W;
  vision::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = s.fx, k.fy = s.fy, k.cx = s.cx, k.cy = s.cy;
  return make_rig_residual(o, vision::CameraModel(k, s.X_GC));
}

TEST(Residuals, RigCornersAgreesWithTagCornersAndItsJacobians) {
  const Scene s;
  const RigCornersResidual f = rig_functor(s);
  const auto q = q_block(s.X_WG.linear()), p = v_block(s.X_WG.translation());
  double r[8];
  ASSERT_TRUE(f(q.data(), p.data(), r));
  const auto e = s.expected(s.X_WG, s.X_WT, s.X_GC);
  double sq = 0;
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(r[i], e[static_cast<std::size_t>(i)], 1e-9) << i;
    sq += e[static_cast<std::size_t>(i)] * e[static_cast<std::size_t>(i)];
  }
  EXPECT_NEAR(whitened_rms_px(f, s.X_WG, 0.5), std::sqrt(sq / 4.0) * 0.5, 1e-9);
  const ceres::AutoDiffCostFunction<RigCornersResidual, 8, 4, 3> cost(new RigCornersResidual(f));
  expect_jacobians_match(cost, {q, p}, 1e-7, 1e-5);
}

// The localizer's analytic cost against autodiff of the same functor: residuals and every ambient
// Jacobian entry, at the scene and at 200 random nearby points (quaternions off the unit sphere
// included); against central differences; rejected behind the camera like the functor.
TEST(Residuals, RigCornersAnalyticCostMatchesAutodiff) {
  const Scene s;
  const RigCornersResidual f = rig_functor(s);
  const ceres::AutoDiffCostFunction<RigCornersResidual, 8, 4, 3> autodiff(new RigCornersResidual(f));
  const RigCornersCost analytic(f);
  const auto q = q_block(s.X_WG.linear()), p = v_block(s.X_WG.translation());
  expect_jacobians_match(analytic, {q, p}, 1e-7, 1e-5);
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> qq = q, pp = p;
    if (trial > 0) {
      for (double& v : qq) v += 0.02 * n(rng);
      for (double& v : pp) v += 0.02 * n(rng);
    }
    const double* ptrs[2] = {qq.data(), pp.data()};
    double ja_q[32], ja_p[24], jb_q[32], jb_p[24], ra[8], rb[8];
    double* ja[2] = {ja_q, ja_p};
    double* jb[2] = {jb_q, jb_p};
    ASSERT_TRUE(autodiff.Evaluate(ptrs, ra, ja));
    ASSERT_TRUE(analytic.Evaluate(ptrs, rb, jb));
    double scale = 1.0;
    for (double v : ja_q) scale = std::max(scale, std::abs(v));
    for (double v : ja_p) scale = std::max(scale, std::abs(v));
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(rb[i], ra[i], 1e-9 * (1.0 + std::abs(ra[i]))) << trial;
    for (int i = 0; i < 32; ++i) EXPECT_NEAR(jb_q[i], ja_q[i], 1e-10 * scale) << trial << " q " << i;
    for (int i = 0; i < 24; ++i) EXPECT_NEAR(jb_p[i], ja_p[i], 1e-10 * scale) << trial << " p " << i;
  }
  const auto qb = q_block(s.X_WG.linear() * rot(0, 0, 3.14159));
  const double* back[2] = {qb.data(), p.data()};
  double r[8];
  EXPECT_FALSE(analytic.Evaluate(back, r, nullptr));
}

TEST(Residuals, OdometryZeroAtTheMeasurementAndJacobians) {
  const Pose3 T_a = make_pose(rot(0.1, -0.05, 1.2), Eigen::Vector3d(1, -2, 3));
  const Pose3 T_ab = make_pose(rot(0.02, 0.03, 0.3), Eigen::Vector3d(0.8, 0.1, -0.05));
  const Pose3 T_b = T_a * T_ab;
  OdometryResidual f;
  f.dR = Eigen::Quaterniond(T_ab.linear());
  f.dp = T_ab.translation();
  f.J_R = (Eigen::Matrix3d() << -5, 0.1, 0.2, -0.1, -5, 0.3, 0.05, -0.2, -5).finished();
  f.J_p = (Eigen::Matrix3d() << 0.3, -2.0, 0.1, 2.1, 0.2, -0.4, 0.1, 0.5, 0.05).finished();
  f.b0 = Eigen::Vector3d(0.001, -0.002, 0.0005);
  f.inv_sigma_rot = 100;
  f.inv_sigma_pos = 20;
  const auto xa = pose_block(T_a), xb = pose_block(T_b);
  const auto b0 = v_block(f.b0);
  double r[6];
  ASSERT_TRUE(f(xa.data(), xb.data(), b0.data(), r));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-10);
  // A bias change db moves the prediction by exp(J_R db) and J_p db: the residual is then the
  // (whitened) negative of exactly those, for poses that still agree with the uncorrected link.
  const Eigen::Vector3d db(1e-3, -2e-3, 5e-4);
  const auto b1 = v_block(f.b0 + db);
  ASSERT_TRUE(f(xa.data(), xb.data(), b1.data(), r));
  const Eigen::Vector3d phi = f.J_R * db;
  const Eigen::AngleAxisd err(Eigen::AngleAxisd(phi.norm(), phi.normalized()).inverse());
  const Eigen::Vector3d rot_err = err.angle() * err.axis();
  // R_corr^T dR^T R_a^T R_b = R_corr^T: the rotation residual is -phi (to rounding).
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i], rot_err[i] * 100, 1e-9) << i;
  const Eigen::Vector3d dp_err = -(f.J_p * db) * 20.0;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[3 + i], dp_err[i], 1e-9) << i;
  // Jacobians away from the zero (a perturbed b pose and bias).
  const auto xb2 = pose_block(T_b * make_pose(rot(0.01, -0.02, 0.03), Eigen::Vector3d(0.02, -0.01, 0.03)));
  const ceres::AutoDiffCostFunction<OdometryResidual, 6, 7, 7, 3> cost(new OdometryResidual(f));
  expect_jacobians_match(cost, {xa, xb2, b1}, 1e-7, 1e-5);
}

TEST(Residuals, GravityDepthNetPriorsValuesAndJacobians) {
  // Gravity: a level rig predicts f = (0, 0, -1) in the rig; for a measurement tilted by a about x
  // the difference (0, -sin a, cos a - 1) projects onto the plane orthogonal to it with norm sin a.
  const double a = 0.02;
  GravityResidual g;
  g.f_meas_unit = Eigen::Vector3d(0, std::sin(a), -std::cos(a));
  const Eigen::Vector3d u = g.f_meas_unit.unitOrthogonal(), v = g.f_meas_unit.cross(u);
  g.P.row(0) = u.transpose() / 0.01;
  g.P.row(1) = v.transpose() / 0.01;
  const auto level = pose_block(Pose3::Identity());
  double r[4];
  ASSERT_TRUE(g(level.data(), r));
  EXPECT_NEAR(std::hypot(r[0], r[1]), std::sin(a) / 0.01, 1e-9);
  const ceres::AutoDiffCostFunction<GravityResidual, 2, 7> gcost(new GravityResidual(g));
  expect_jacobians_match(gcost, {pose_block(make_pose(rot(0.1, 0.2, 0.3), Eigen::Vector3d(1, 2, 3)))}, 1e-7, 1e-5);

  // Depth: sensor at lever arm l; z of the rig plus (R l).z minus the reading, over sigma.
  DepthResidual d;
  d.depth_m = 2.5;
  d.lever_rig_m = Eigen::Vector3d(0.1, 0.0, -0.2);
  d.inv_sigma = 50;
  const Pose3 T = make_pose(rot(0.1, 0.2, 0.3), Eigen::Vector3d(1, 2, 2.6));
  ASSERT_TRUE(d(pose_block(T).data(), r));
  EXPECT_NEAR(r[0], ((T * d.lever_rig_m).z() - 2.5) * 50, 1e-12);
  const ceres::AutoDiffCostFunction<DepthResidual, 1, 7> dcost(new DepthResidual(d));
  expect_jacobians_match(dcost, {pose_block(T)}, 1e-7, 1e-5);

  // Net plane x = 3 (normal +x), tag facing +x at x = 3.1: 0.1 m off, no angle error.
  NetPlaneResidual n;
  n.n = Eigen::Vector3d::UnitX();
  n.d_m = 3.0;
  n.inv_sigma_pos = 10;
  n.inv_sigma_rot = 5;
  const Eigen::Matrix3d R_face_x = (Eigen::Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();  // tag z = +x
  const auto qn = q_block(R_face_x);
  const auto pn = v_block(Eigen::Vector3d(3.1, 0.5, 2.0));
  ASSERT_TRUE(n(qn.data(), pn.data(), r));
  EXPECT_NEAR(r[0], 1.0, 1e-12);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(r[i], 0.0, 1e-12);
  const ceres::AutoDiffCostFunction<NetPlaneResidual, 4, 4, 3> ncost(new NetPlaneResidual(n));
  expect_jacobians_match(ncost, {q_block(R_face_x * rot(0.1, -0.2, 0.3)), pn}, 1e-7, 1e-5);
}

// Surveyed measurements: values against Eigen poses, Jacobians against central differences.
TEST(Residuals, DistanceAndCoordinateMeasurementsValuesAndJacobians) {
  const Pose3 X_WA = make_pose(rot(0.3, -0.2, 1.1), Eigen::Vector3d(1.0, -2.0, 0.5));
  const Pose3 X_WB = make_pose(rot(-0.1, 0.4, -0.7), Eigen::Vector3d(1.8, -1.1, 0.9));
  PointDistanceResidual d;
  d.p_Ta = Eigen::Vector3d(-0.08, 0.08, 0.0);
  d.p_Tb = Eigen::Vector3d(0.05, -0.05, 0.0);
  d.distance_m = 1.2;
  d.inv_sigma = 1.0 / 0.002;
  const auto qa = q_block(X_WA.linear()), pa = v_block(X_WA.translation());
  const auto qb = q_block(X_WB.linear()), pb = v_block(X_WB.translation());
  double r = 0;
  ASSERT_TRUE(d(qa.data(), pa.data(), qb.data(), pb.data(), &r));
  const double expected_d = ((X_WB * d.p_Tb - X_WA * d.p_Ta).norm() - 1.2) / 0.002;
  EXPECT_NEAR(r, expected_d, 1e-9);
  EXPECT_GT(std::abs(r), 10.0);  // not a trivially zero residual
  expect_jacobians_match(ceres::AutoDiffCostFunction<PointDistanceResidual, 1, 4, 3, 4, 3>(new PointDistanceResidual(d)),
                         {qa, pa, qb, pb}, 1e-7, 1e-5);
  // Two coincident points: no derivative of the norm; the step is rejected.
  PointDistanceResidual same = d;
  same.p_Tb = d.p_Ta;
  EXPECT_FALSE(same(qa.data(), pa.data(), qa.data(), pa.data(), &r));

  PointCoordinateResidual c;
  c.p_T = Eigen::Vector3d(0.08, 0.08, 0.0);
  c.direction_W = Eigen::Vector3d(0.6, 0.0, -0.8);
  c.value_m = 0.1;
  c.inv_sigma = 1.0 / 0.001;
  ASSERT_TRUE(c(qa.data(), pa.data(), &r));
  EXPECT_NEAR(r, (c.direction_W.dot(X_WA * c.p_T) - 0.1) / 0.001, 1e-9);
  EXPECT_GT(std::abs(r), 10.0);
  expect_jacobians_match(ceres::AutoDiffCostFunction<PointCoordinateResidual, 1, 4, 3>(new PointCoordinateResidual(c)),
                         {qa, pa}, 1e-7, 1e-5);
}

}  // namespace
}  // namespace netpen::mapping::internal
