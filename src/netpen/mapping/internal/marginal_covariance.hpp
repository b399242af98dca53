#pragma once
// Joint covariance of chosen parameter blocks of a solved ceres::Problem, every other free block
// marginalised: the inverse of the Schur complement of the Gauss-Newton information J^T J onto the
// chosen blocks, J the robustified Jacobian in the blocks' tangent spaces (evaluated residual block
// by residual block, the loss applied). This is what ceres::Covariance computes
// (apply_loss_function = true, GetCovarianceBlockInTangentSpace; the tests compare the two), but
// the many rig poses are eliminated with a sparse Cholesky factorisation instead of a sparse QR of
// the whole Jacobian (bench_tagslam has the figures).
//
// Contract: constant blocks are left out (they carry no uncertainty); kept blocks must be free
// blocks of the problem. Fails (ok = false, `why` says why) when the information is not positive
// definite to within min_reciprocal_condition (an unfixed gauge, a block nothing constrains), as
// ceres::Covariance does; never returns a non-finite matrix.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/problem.h>

namespace netpen::mapping::internal {

struct MarginalCovarianceOptions {
  double min_reciprocal_condition = 1e-14;  // pivot ratio of the scaled factorisations, as Ceres' default
  int max_kept_dimension = 6000;            // a dense kept block beyond this is refused (memory)
};

class MarginalCovariance {
 public:
  bool ok() const { return ok_; }
  const std::string& why() const { return why_; }
  // The tangent-space covariance block between two kept blocks (rows: a's tangent size).
  Eigen::MatrixXd block(const double* a, const double* b) const;
  const Eigen::MatrixXd& matrix() const { return cov_; }

 private:
  friend MarginalCovariance marginal_covariance(ceres::Problem& problem, const std::vector<const double*>& kept,
                                                const MarginalCovarianceOptions& options);
  bool ok_ = false;
  std::string why_;
  std::map<const double*, std::pair<int, int>> index_;  // block -> (offset, tangent size)
  Eigen::MatrixXd cov_;
};

MarginalCovariance marginal_covariance(ceres::Problem& problem, const std::vector<const double*>& kept,
                                       const MarginalCovarianceOptions& options = {});

}  // namespace netpen::mapping::internal
