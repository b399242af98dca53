#include "netpen/mapping/internal/marginal_covariance.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <ceres/cost_function.h>

namespace netpen::mapping::internal {

Eigen::MatrixXd MarginalCovariance::block(const double* a, const double* b) const {
  const auto ia = index_.find(a);
  const auto ib = index_.find(b);
  if (!ok_ || ia == index_.end() || ib == index_.end()) {
    throw std::logic_error("MarginalCovariance::block: not a kept block of a successful computation");
  }
  return cov_.block(ia->second.first, ib->second.first, ia->second.second, ib->second.second);
}

MarginalCovariance marginal_covariance(ceres::Problem& problem, const std::vector<const double*>& kept,
                                       const MarginalCovarianceOptions& options) {
  MarginalCovariance out;
  auto fail = [&out](std::string why) {
    out.ok_ = false;
    out.why_ = std::move(why);
    out.index_.clear();
    out.cov_.resize(0, 0);
    return out;
  };
  // Column order: the eliminated free blocks first, then the kept ones.
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  std::set<const double*> kept_set;
  for (const double* k : kept) {
    if (!problem.HasParameterBlock(k)) return fail("a kept block is not in the problem");
    if (problem.IsParameterBlockConstant(k)) return fail("a kept block is constant");
    if (!kept_set.insert(k).second) return fail("a kept block is listed twice");
  }
  std::vector<const double*> order;
  int n_e = 0;
  for (double* b : all) {
    if (kept_set.count(b) || problem.IsParameterBlockConstant(b)) continue;
    order.push_back(b);
    n_e += problem.ParameterBlockTangentSize(b);
  }
  int n_k = 0;
  for (const double* k : kept) {
    const int sz = problem.ParameterBlockTangentSize(k);
    out.index_[k] = {n_k, sz};
    n_k += sz;
    order.push_back(k);
  }
  if (n_k == 0) return fail("no kept block");
  if (n_k > options.max_kept_dimension) return fail("the kept blocks' dimension exceeds max_kept_dimension");

  // H = J^T J, accumulated per residual block (its dense Jacobians, robustified, in the tangent
  // spaces) into dense blocks per pair of free parameter blocks: faster than Problem::Evaluate's
  // CRS Jacobian and a general sparse product, and exactly the same sums.
  const int n = n_e + n_k;
  std::map<const double*, std::pair<int, int>> col;  // free block -> (column offset, tangent size)
  {
    int off = 0;
    for (const double* b : order) {
      const int sz = problem.ParameterBlockTangentSize(b);
      col[b] = {off, sz};
      off += sz;
    }
  }
  std::map<std::pair<int, int>, Eigen::MatrixXd> hb;  // (row offset, col offset), upper block triangle
  std::vector<ceres::ResidualBlockId> rbs;
  problem.GetResidualBlocks(&rbs);
  std::vector<double*> params;
  std::vector<double> residuals;
  std::vector<std::vector<double>> jac;
  std::vector<double*> jac_ptr;
  std::vector<Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>> Js;
  std::vector<std::pair<int, int>> cols;
  for (const ceres::ResidualBlockId rb : rbs) {
    problem.GetParameterBlocksForResidualBlock(rb, &params);
    const int m = problem.GetCostFunctionForResidualBlock(rb)->num_residuals();
    residuals.resize(static_cast<std::size_t>(m));
    jac.resize(params.size());
    jac_ptr.assign(params.size(), nullptr);
    cols.assign(params.size(), {-1, 0});
    bool any = false;
    for (std::size_t i = 0; i < params.size(); ++i) {
      const auto it = col.find(params[i]);
      if (it == col.end()) continue;  // constant: no columns, and Ceres must not be asked for them
      cols[i] = it->second;
      jac[i].resize(static_cast<std::size_t>(m * it->second.second));
      jac_ptr[i] = jac[i].data();
      any = true;
    }
    if (!any) continue;
    double cost = 0;
    if (!problem.EvaluateResidualBlock(rb, true, &cost, residuals.data(), jac_ptr.data())) {
      return fail("a residual block could not be evaluated");
    }
    Js.clear();
    for (std::size_t i = 0; i < params.size(); ++i) {
      Js.emplace_back(jac_ptr[i] ? jac_ptr[i] : residuals.data(), m, jac_ptr[i] ? cols[i].second : 0);
      if (jac_ptr[i] && !Js.back().allFinite()) return fail("the Jacobian has a non-finite entry");
    }
    for (std::size_t i = 0; i < params.size(); ++i) {
      if (!jac_ptr[i]) continue;
      for (std::size_t j = 0; j < params.size(); ++j) {
        if (!jac_ptr[j] || cols[j].first < cols[i].first) continue;
        auto [it, fresh] = hb.try_emplace({cols[i].first, cols[j].first});
        if (fresh) it->second.setZero(cols[i].second, cols[j].second);
        it->second.noalias() += Js[i].transpose() * Js[j];
      }
    }
  }
  // Jacobi scaling, so that the pivot tests are on a unit-diagonal matrix (units of rad and m mix).
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  for (const auto& [rc, M] : hb) {
    if (rc.first == rc.second) d.segment(rc.first, M.rows()) = M.diagonal();
  }
  for (int i = 0; i < n; ++i) {
    if (!(d(i) > 0)) return fail("a parameter is unconstrained (zero information)");
    d(i) = 1.0 / std::sqrt(d(i));
  }
  bool coupled = false;  // do two eliminated blocks share a residual (odometry between rig poses)?
  for (auto& [rc, M] : hb) {
    M = d.segment(rc.first, M.rows()).asDiagonal() * M * d.segment(rc.second, M.cols()).asDiagonal();
    coupled = coupled || (rc.first != rc.second && rc.second < n_e);
  }
  // S starts as the kept blocks' own information C.
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n_k, n_k);
  for (const auto& [rc, M] : hb) {
    if (rc.first < n_e) continue;
    S.block(rc.first - n_e, rc.second - n_e, M.rows(), M.cols()) = M;
    S.block(rc.second - n_e, rc.first - n_e, M.cols(), M.rows()) = M.transpose();
  }
  const char* rank_deficient = "the marginalised blocks' information is rank deficient (a gauge left free?)";
  if (n_e > 0 && !coupled) {
    // Each eliminated block on its own (the map builder's rig poses without odometry):
    // S -= B_e^T A_e^-1 B_e, over the kept blocks it shares residuals with. hb is ordered by row,
    // so each eliminated block's row of blocks is contiguous, its diagonal block first.
    for (auto it = hb.begin(); it != hb.end() && it->first.first < n_e;) {
      const int e = it->first.first;
      if (it->first.second != e) return fail("internal: an eliminated block without a diagonal block");
      const Eigen::MatrixXd& A = it->second;
      std::vector<std::pair<int, const Eigen::MatrixXd*>> Bk;  // (kept offset, A_e-rows block)
      for (++it; it != hb.end() && it->first.first == e; ++it) Bk.emplace_back(it->first.second - n_e, &it->second);
      const Eigen::LDLT<Eigen::MatrixXd> l(A);
      const Eigen::VectorXd D = l.vectorD();
      if (l.info() != Eigen::Success || !(D.minCoeff() > options.min_reciprocal_condition * D.cwiseAbs().maxCoeff())) {
        return fail(rank_deficient);
      }
      std::vector<Eigen::MatrixXd> Y;
      Y.reserve(Bk.size());
      for (const auto& [k, B] : Bk) Y.push_back(l.solve(*B));
      for (std::size_t i = 0; i < Bk.size(); ++i) {
        for (std::size_t j = 0; j < Bk.size(); ++j) {
          S.block(Bk[i].first, Bk[j].first, Bk[i].second->cols(), Bk[j].second->cols()).noalias() -=
              Bk[i].second->transpose() * Y[j];
        }
      }
    }
  } else if (n_e > 0) {
    // Coupled eliminated blocks: a sparse LDLT of all of them, S = C - B^T A^-1 B.
    using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
    std::vector<Eigen::Triplet<double, int>> ta, tb;
    for (const auto& [rc, M] : hb) {
      if (rc.first >= n_e) continue;
      for (int c = 0; c < M.cols(); ++c) {
        for (int r = 0; r < M.rows(); ++r) {
          if (rc.second >= n_e) {
            tb.emplace_back(rc.first + r, rc.second - n_e + c, M(r, c));
          } else {
            ta.emplace_back(rc.first + r, rc.second + c, M(r, c));
            if (rc.first != rc.second) ta.emplace_back(rc.second + c, rc.first + r, M(r, c));
          }
        }
      }
    }
    SpMat A(n_e, n_e), B(n_e, n_k);
    A.setFromTriplets(ta.begin(), ta.end());
    B.setFromTriplets(tb.begin(), tb.end());
    Eigen::SimplicialLDLT<SpMat> ldlt(A);
    if (ldlt.info() != Eigen::Success) return fail(rank_deficient);
    const Eigen::VectorXd D = ldlt.vectorD();
    if (!(D.minCoeff() > options.min_reciprocal_condition * D.maxCoeff())) return fail(rank_deficient);
    // A few dozen right-hand sides at a time (memory n_e x 64).
    constexpr int kChunk = 64;
    for (int c0 = 0; c0 < n_k; c0 += kChunk) {
      const int w = std::min(kChunk, n_k - c0);
      const Eigen::MatrixXd rhs = Eigen::MatrixXd(B.middleCols(c0, w));
      const Eigen::MatrixXd X = ldlt.solve(rhs);
      S.middleCols(c0, w).noalias() -= B.transpose() * X;
    }
  }
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LDLT<Eigen::MatrixXd> sl(S);
  if (sl.info() != Eigen::Success) return fail("the kept blocks' marginal information is singular (a gauge left free?)");
  const Eigen::VectorXd sd = sl.vectorD();
  if (!(sd.minCoeff() > options.min_reciprocal_condition * sd.cwiseAbs().maxCoeff())) {
    return fail("the kept blocks' marginal information is rank deficient (a gauge left free?)");
  }
  const Eigen::VectorXd dk = d.tail(n_k);
  out.cov_ = dk.asDiagonal() * sl.solve(Eigen::MatrixXd::Identity(n_k, n_k)) * dk.asDiagonal();
  out.cov_ = 0.5 * (out.cov_ + out.cov_.transpose()).eval();
  if (!out.cov_.allFinite()) return fail("non-finite covariance");
  out.ok_ = true;
  return out;
}

}  // namespace netpen::mapping::internal
