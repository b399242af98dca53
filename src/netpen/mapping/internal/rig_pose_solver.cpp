#include "netpen/mapping/internal/rig_pose_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Eigenvalues>
#include <ceres/autodiff_cost_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "netpen/mapping/internal/manifolds.hpp"

namespace netpen::mapping::internal {

double tilt_rad(const Eigen::Matrix3d& R_WG, const Eigen::Vector3d& up_rig) {
  const Eigen::Vector3d f = R_WG.transpose() * Eigen::Vector3d(0, 0, -1);
  return std::acos(std::clamp(f.dot(up_rig.normalized()), -1.0, 1.0));
}

double rotation_distance_rad(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

ceres::Solver::Options rig_solver_options(int max_iterations) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  return so;
}

namespace {

struct RefineOut {
  bool ok = false;
  Pose3 T = Pose3::Identity();
  Matrix6d cov = Matrix6d::Identity();
};

RefineOut refine(const std::vector<RigCornersResidual>& res, const std::vector<bool>& use, const Pose3& T0,
                 const RigSolveOptions& opt, const ceres::Solver::Options& so) {
  RefineOut out;
  auto q = to_qstore(T0.linear());
  Eigen::Vector3d p = T0.translation();
  // The manifold and the loss outlive the problem (declared first); the problem owns the costs.
  RightQuaternionManifold manifold;
  std::unique_ptr<ceres::LossFunction> loss(make_loss(opt.loss, opt.loss_scale));
  ceres::Problem::Options popt;
  popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  problem.AddParameterBlock(q.data(), 4, &manifold);
  problem.AddParameterBlock(p.data(), 3);
  std::vector<ceres::ResidualBlockId> blocks;
  for (std::size_t i = 0; i < res.size(); ++i) {
    if (!use[i]) continue;
    blocks.push_back(problem.AddResidualBlock(new RigCornersCost(res[i]), loss.get(), q.data(), p.data()));
  }
  if (opt.hold_position && !blocks.empty()) problem.SetParameterBlockConstant(p.data());
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return out;
  out.T = make_pose(from_qstore(q.data()), p);
  if (!out.T.matrix().allFinite()) return out;
  if (opt.compute_covariance) {
    Matrix6d H = Matrix6d::Zero();
    for (ceres::ResidualBlockId b : blocks) {
      Eigen::Matrix<double, 8, 3, Eigen::RowMajor> Jq, Jp;
      double* jac[2] = {Jq.data(), Jp.data()};
      double cost = 0;
      if (!problem.EvaluateResidualBlock(b, /*apply_loss_function=*/true, &cost, nullptr, jac)) return out;
      Eigen::Matrix<double, 8, 6> J;
      J << Jq, Jp;
      H.noalias() += J.transpose() * J;
    }
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(H);
    if (eig.info() != Eigen::Success) return out;
    const Vector6d lambda = eig.eigenvalues();
    if (!(lambda(0) > 1e-14 * lambda(5))) return out;
    out.cov = eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
    if (!out.cov.allFinite()) return out;
  }
  out.ok = true;
  return out;
}

}  // namespace

RigSolveResult solve_rig_pose(const std::vector<RigObs>& obs, const std::vector<vision::CameraModel>& cameras,
                              const RigSolveOptions& opt) {
  RigSolveResult result;
  const std::size_t n = obs.size();
  result.used.assign(n, false);
  if (n == 0) return result;

  std::vector<RigCornersResidual> res;
  res.reserve(n);
  for (const auto& o : obs) res.push_back(make_rig_residual(o, cameras[static_cast<std::size_t>(o.camera)]));

  struct Hyp {
    Pose3 T;
    int support = 0;
    double err = 0.0;
    double d_prev = 0.0;
    double tilt = 0.0;
    int branch = -1;  // single tag: the IPPE solution it came from; -1: the previous estimate
  };
  std::vector<Hyp> hyps;
  auto add_hyp = [&](const Pose3& T, int branch) {
    Hyp h{T};
    h.branch = branch;
    h.tilt = tilt_rad(T.linear(), opt.up_rig);
    if (h.tilt > opt.max_tilt_rad) return;
    h.d_prev = opt.previous ? rotation_distance_rad(opt.previous->linear(), T.linear()) : 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double e = whitened_rms_px(res[j], T, opt.sigma_px);
      if (e < opt.consensus_px) ++h.support;
      h.err += std::pow(std::min(e, opt.consensus_px), 2);
    }
    hyps.push_back(h);
  };
  for (const auto& o : obs) {
    const Pose3 X_GC = cameras[static_cast<std::size_t>(o.camera)].X_GC();
    for (int s = 0; s < o.cand.count; ++s) add_hyp(o.X_WT * o.cand.X_CT[s].inverse() * X_GC.inverse(), s);
  }
  if (opt.previous) add_hyp(*opt.previous, -1);
  if (hyps.empty()) return result;

  // Most support first; then (previous recent) closest to it; then least tilt; then least error.
  auto better = [&](const Hyp& a, const Hyp& b) {
    if (a.support != b.support) return a.support > b.support;
    if (opt.previous) {
      const bool an = a.d_prev < opt.prev_max_rotation_rad, bn = b.d_prev < opt.prev_max_rotation_rad;
      if (an != bn) return an;
      if (an && std::abs(a.d_prev - b.d_prev) > 1e-3) return a.d_prev < b.d_prev;
    }
    if (std::abs(a.tilt - b.tilt) > 0.035) return a.tilt < b.tilt;  // 2 deg: below that, gravity cannot tell
    return a.err < b.err;
  };
  std::size_t best = 0;
  for (std::size_t i = 1; i < hyps.size(); ++i) {
    if (better(hyps[i], hyps[best])) best = i;
  }
  std::optional<Pose3> other_branch;  // single tag: the branch not taken
  if (n == 1) {
    // Single tag: the two IPPE branches are the only candidates. The previous estimate votes between
    // them but is never itself the starting point: refining from it would let an estimate that has
    // drifted toward the other basin carry the error on from frame to frame.
    // The branches that passed the tilt gate, counted as such: the previous estimate's hypothesis
    // may itself have been dropped by the gate, so hyps.size() - 1 is not the branch count.
    std::vector<std::size_t> br;
    for (std::size_t i = 0; i < hyps.size(); ++i) {
      if (hyps[i].branch >= 0) br.push_back(i);
    }
    const std::size_t branches = br.size();
    if (branches == 0) return result;
    const Hyp& h0 = hyps[br[0]];
    const double kDistinct = 0.087;  // 5 deg: closer solutions are the same answer for practical purposes
    // Gravity decides only if the branches' tilts differ by more than one small tag's out-of-plane
    // noise (several degrees at 1 sigma for a ~40 px tag at 0.2-0.5 px); a 2 deg gap is a coin toss.
    const double kSingleTagTiltGap = 0.14;  // 8 deg
    std::size_t pick = 0;
    if (branches == 1) {
      // The other solution (if any) tilted the rig beyond max_tilt: gravity decided.
      result.flip = obs[0].cand.count == 2 ? FlipRule::kGravity : FlipRule::kError;
    } else if (rotation_distance_rad(h0.T.linear(), hyps[br[1]].T.linear()) < kDistinct) {
      pick = hyps[br[1]].err < h0.err ? 1 : 0;
      result.flip = FlipRule::kError;
    } else if (opt.previous && std::min(h0.d_prev, hyps[br[1]].d_prev) < opt.prev_max_rotation_rad &&
               std::abs(h0.d_prev - hyps[br[1]].d_prev) > kDistinct) {
      pick = hyps[br[1]].d_prev < h0.d_prev ? 1 : 0;
      result.flip = FlipRule::kPrevious;
    } else if (std::abs(h0.tilt - hyps[br[1]].tilt) > kSingleTagTiltGap) {
      pick = hyps[br[1]].tilt < h0.tilt ? 1 : 0;
      result.flip = FlipRule::kGravity;
    } else {
      // Likelihood-ratio test between the branches: chi2 = sum of squared corner errors / sigma^2.
      // A ratio of RMS errors would accept two fits that are both within the noise whenever the
      // better one happens to be tiny; the chi2 gap asks for a difference the noise cannot make.
      const auto& c = obs[0].cand;
      const double e_first = c.rms_px[h0.branch], e_second = c.rms_px[hyps[br[1]].branch];
      const double gap = 4.0 * std::abs(e_second * e_second - e_first * e_first) / (opt.sigma_px * opt.sigma_px);
      if (!(gap >= opt.min_flip_chi2_gap)) {
        result.flip = FlipRule::kAmbiguous;
        return result;
      }
      pick = e_second < e_first ? 1 : 0;
      result.flip = FlipRule::kError;
    }
    best = br[pick];
    if (branches == 2 && rotation_distance_rad(h0.T.linear(), hyps[br[1]].T.linear()) >= kDistinct) {
      other_branch = hyps[br[1 - pick]].T;
    }
  }
  if (hyps[best].support == 0) return result;

  std::vector<bool> use(n, false);
  for (std::size_t j = 0; j < n; ++j) use[j] = whitened_rms_px(res[j], hyps[best].T, opt.sigma_px) < opt.consensus_px;
  const RigSolveResult r = refine_rig_pose(res, use, hyps[best].T, opt);
  if (!r.ok) return result;
  const Pose3& T = r.X_WG;
  if (other_branch && rotation_distance_rad(T.linear(), other_branch->linear()) <
                          rotation_distance_rad(T.linear(), hyps[best].T.linear())) {
    // The refinement slid into the other branch's basin: under this much noise the chosen branch is
    // not a separate minimum, so the data cannot support the choice. No pose rather than a guess.
    result.flip = FlipRule::kAmbiguous;
    return result;
  }
  const FlipRule flip = result.flip;
  result = r;
  result.flip = flip;
  return result;
}

RigSolveResult refine_rig_pose(const std::vector<RigCornersResidual>& res, std::vector<bool> use, const Pose3& T0,
                               const RigSolveOptions& opt) {
  RigSolveResult result;
  const std::size_t n = res.size();
  result.used.assign(n, false);
  if (use.size() != n) return result;
  const ceres::Solver::Options so = rig_solver_options(opt.max_iterations);
  Pose3 T = T0;
  RefineOut r;
  bool settled = false;
  for (int round = 0; round < 3 && !settled; ++round) {
    r = refine(res, use, T, opt, so);
    if (!r.ok) return result;
    T = r.T;
    std::vector<bool> keep(n, false);
    for (std::size_t j = 0; j < n; ++j) keep[j] = whitened_rms_px(res[j], T, opt.sigma_px) < opt.reject_px;
    settled = keep == use;
    use = keep;
    if (std::none_of(use.begin(), use.end(), [](bool b) { return b; })) return result;
  }
  if (!settled) {
    r = refine(res, use, T, opt, so);
    if (!r.ok) return result;
    T = r.T;
  }
  double sum = 0;
  int count = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (!use[j]) continue;
    const double e = whitened_rms_px(res[j], T, opt.sigma_px);
    sum += e * e;
    ++count;
  }
  result.ok = true;
  result.X_WG = T;
  result.covariance = r.cov;
  result.used = std::move(use);
  result.used_count = count;
  result.rms_px = count ? std::sqrt(sum / count) : 0.0;
  return result;
}

}  // namespace netpen::mapping::internal
