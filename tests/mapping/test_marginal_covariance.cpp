// internal::marginal_covariance against ceres::Covariance (its sparse-QR algorithm, an independent
// computation of the same tangent-space covariance), on a small bundle-adjustment-like problem
// with quaternion manifolds, a robust loss with active outliers, and constant blocks; and its
// failure on a problem whose gauge is free.
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <ceres/autodiff_cost_function.h>
#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include "netpen/mapping/internal/marginal_covariance.hpp"

namespace {

using netpen::mapping::internal::marginal_covariance;

// A frame (quaternion x,y,z,w as Eigen stores it, position) sees a point: r = R^T (P - p) - z.
struct PointInFrame {
  Eigen::Vector3d z;
  double sigma;
  template <typename T>
  bool operator()(const T* q, const T* p, const T* P, T* r) const {
    const Eigen::Quaternion<T> Q(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix<T, 3, 1> d(P[0] - p[0], P[1] - p[1], P[2] - p[2]);
    const Eigen::Matrix<T, 3, 1> e = Q.conjugate() * d;
    for (int i = 0; i < 3; ++i) r[i] = (e[i] - T(z[i])) / T(sigma);
    return true;
  }
};

struct Scene {
  std::vector<std::array<double, 4>> q;
  std::vector<std::array<double, 3>> p;
  std::vector<std::array<double, 3>> P;
  ceres::Problem problem;
};

void build(Scene* s, bool fix_gauge, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const int F = 25, L = 6;
  s->q.resize(F);
  s->p.resize(F);
  s->P.resize(L);
  std::vector<Eigen::Quaterniond> Qt(F);
  std::vector<Eigen::Vector3d> pt(F), Pt(L);
  for (int l = 0; l < L; ++l) Pt[static_cast<std::size_t>(l)] = Eigen::Vector3d(2.0 * n(rng), 2.0 * n(rng), 5.0 + n(rng));
  for (int f = 0; f < F; ++f) {
    Qt[static_cast<std::size_t>(f)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * n(rng), Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized()));
    pt[static_cast<std::size_t>(f)] = Eigen::Vector3d(0.2 * f, 0.5 * n(rng), 0.1 * n(rng));
  }
  for (int f = 0; f < F; ++f) {
    const Eigen::Quaterniond Q = Qt[static_cast<std::size_t>(f)] *
                                 Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX()));
    s->q[static_cast<std::size_t>(f)] = {Q.x(), Q.y(), Q.z(), Q.w()};
    for (int i = 0; i < 3; ++i) s->p[static_cast<std::size_t>(f)][static_cast<std::size_t>(i)] = pt[static_cast<std::size_t>(f)][i] + 0.05 * n(rng);
  }
  for (int l = 0; l < L; ++l) {
    for (int i = 0; i < 3; ++i) s->P[static_cast<std::size_t>(l)][static_cast<std::size_t>(i)] = Pt[static_cast<std::size_t>(l)][i] + 0.05 * n(rng);
  }
  int k = 0;
  for (int f = 0; f < F; ++f) {
    for (int l = 0; l < L; ++l) {
      if ((f + l) % 3 == 0) continue;  // not every frame sees every point
      PointInFrame c;
      c.sigma = 0.01;
      c.z = Qt[static_cast<std::size_t>(f)].conjugate() * (Pt[static_cast<std::size_t>(l)] - pt[static_cast<std::size_t>(f)]) +
            Eigen::Vector3d(n(rng), n(rng), n(rng)) * c.sigma;
      if (++k % 17 == 0) c.z += Eigen::Vector3d(0.2, -0.1, 0.05);  // outliers the loss down-weights
      s->problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PointInFrame, 3, 4, 3, 3>(new PointInFrame(c)),
                                  new ceres::HuberLoss(1.5), s->q[static_cast<std::size_t>(f)].data(),
                                  s->p[static_cast<std::size_t>(f)].data(), s->P[static_cast<std::size_t>(l)].data());
    }
  }
  for (int f = 0; f < F; ++f) s->problem.SetManifold(s->q[static_cast<std::size_t>(f)].data(), new ceres::EigenQuaternionManifold);
  if (fix_gauge) {
    s->problem.SetParameterBlockConstant(s->q[0].data());
    s->problem.SetParameterBlockConstant(s->p[0].data());
    s->problem.SetParameterBlockConstant(s->P[0].data());  // scale is observable; a redundant constant block
  }
  ceres::Solver::Options so;
  so.max_num_iterations = 50;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary sum;
  ceres::Solve(so, &s->problem, &sum);
  ASSERT_TRUE(sum.IsSolutionUsable());
}

// Largest difference from ceres::Covariance over all pairs of kept blocks, relative to the two
// blocks' diagonal scale (off-diagonal terms can be near zero).
double max_relative_difference(Scene& s, const std::vector<const double*>& kept) {
  const auto mine = marginal_covariance(s.problem, kept);
  EXPECT_TRUE(mine.ok()) << mine.why();
  if (!mine.ok()) return 1.0;
  ceres::Covariance::Options co;
  co.apply_loss_function = true;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (const double* a : kept) {
    for (const double* b : kept) pairs.emplace_back(a, b);
  }
  EXPECT_TRUE(cov.Compute(pairs, &s.problem));
  double max_rel = 0.0;
  for (const double* a : kept) {
    for (const double* b : kept) {
      const int na = s.problem.ParameterBlockTangentSize(a), nb = s.problem.ParameterBlockTangentSize(b);
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> ref(na, nb);
      cov.GetCovarianceBlockInTangentSpace(a, b, ref.data());
      const Eigen::MatrixXd got = mine.block(a, b);
      EXPECT_EQ(got.rows(), na);
      EXPECT_EQ(got.cols(), nb);
      const double scale = std::sqrt(mine.block(a, a).diagonal().maxCoeff() * mine.block(b, b).diagonal().maxCoeff());
      max_rel = std::max(max_rel, (got - Eigen::MatrixXd(ref)).cwiseAbs().maxCoeff() / scale);
    }
  }
  // The kept matrix is symmetric positive definite.
  EXPECT_LT((mine.matrix() - mine.matrix().transpose()).norm(), 1e-15 * mine.matrix().norm());
  EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(mine.matrix()).info(), Eigen::Success);
  return max_rel;
}

// Kept: points 1..5 and frame 7's rotation (a manifold block) and position. The eliminated frames'
// rotation and position share residuals: the sparse elimination.
TEST(MarginalCovariance, MatchesCeresCovarianceWithCoupledEliminatedBlocks) {
  std::mt19937 rng(4);
  Scene s;
  build(&s, true, rng);
  std::vector<const double*> kept;
  for (std::size_t l = 1; l < s.P.size(); ++l) kept.push_back(s.P[l].data());
  kept.push_back(s.q[7].data());
  kept.push_back(s.p[7].data());
  EXPECT_LT(max_relative_difference(s, kept), 1e-7);
}

// Kept: every free frame block; the points, each sharing residuals only with kept blocks, are
// eliminated one by one (the map builder's rig poses without odometry).
TEST(MarginalCovariance, MatchesCeresCovarianceWithIndependentEliminatedBlocks) {
  std::mt19937 rng(6);
  Scene s;
  build(&s, true, rng);
  std::vector<const double*> kept;
  for (std::size_t f = 1; f < s.q.size(); ++f) {
    kept.push_back(s.q[f].data());
    kept.push_back(s.p[f].data());
  }
  EXPECT_LT(max_relative_difference(s, kept), 1e-7);
}

TEST(MarginalCovariance, FailsWithAFreeGauge) {
  std::mt19937 rng(4);
  Scene s;
  build(&s, false, rng);
  const auto mine = marginal_covariance(s.problem, {s.P[1].data(), s.P[2].data()});
  EXPECT_FALSE(mine.ok());
  EXPECT_NE(mine.why().find("a gauge left free"), std::string::npos) << mine.why();
  EXPECT_THROW(mine.block(s.P[1].data(), s.P[1].data()), std::logic_error);
  // The same with the points eliminated one by one.
  std::vector<const double*> frames;
  for (std::size_t f = 0; f < s.q.size(); ++f) {
    frames.push_back(s.q[f].data());
    frames.push_back(s.p[f].data());
  }
  const auto by_point = marginal_covariance(s.problem, frames);
  EXPECT_FALSE(by_point.ok());
  EXPECT_NE(by_point.why().find("a gauge left free"), std::string::npos) << by_point.why();
}

TEST(MarginalCovariance, RejectsBadKeptBlocks) {
  std::mt19937 rng(4);
  Scene s;
  build(&s, true, rng);
  double stranger[3] = {0, 0, 0};
  EXPECT_FALSE(marginal_covariance(s.problem, {stranger}).ok());
  EXPECT_FALSE(marginal_covariance(s.problem, {s.P[0].data()}).ok());  // constant
  EXPECT_FALSE(marginal_covariance(s.problem, {s.P[1].data(), s.P[1].data()}).ok());
  EXPECT_FALSE(marginal_covariance(s.problem, {}).ok());
}

}  // namespace
