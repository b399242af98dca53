#include "netpen/mapping/internal/map_problem.hpp"

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include <ceres/autodiff_cost_function.h>
#include <ceres/ordered_groups.h>

#include "netpen/core/angles.hpp"
#include "netpen/mapping/internal/manifolds.hpp"
#include "netpen/mapping/internal/net_panel.hpp"
#include "netpen/mapping/internal/odometry_residual.hpp"
#include "netpen/mapping/internal/preintegration.hpp"
#include "netpen/mapping/internal/measurement_residuals.hpp"
#include "netpen/mapping/internal/prior_residuals.hpp"
#include "netpen/mapping/internal/robust_loss.hpp"
#include "netpen/mapping/internal/tag_residual.hpp"

namespace netpen::mapping::internal {

MapProblemSolve solve_map_problem(MapGraph& g, const SurveyRecording& rec, const MapBuilderParams& P,
                                  const std::function<bool(const Obs&)>& use_obs, int max_iterations,
                                  std::unique_ptr<ceres::Problem>* problem_out,
                                  std::vector<ceres::ResidualBlockId>* odometry_out) {
  const std::size_t ncam = g.cam_q.size();
  const MapBuilderParams::Odometry& OP = P.odometry;
  const bool use_net_prior = P.net_prior.enabled && rec.net && rec.net->polygon_W_m.size() >= 2;
  MapProblemSolve gs;
  ceres::Problem::Options popt;
  popt.manifold_ownership = ceres::TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  auto problem = std::make_unique<ceres::Problem>(popt);
  auto ordering = std::make_unique<ceres::ParameterBlockOrdering>();
  ceres::LossFunction* loss = make_loss(static_cast<RobustLossKind>(P.loss), P.loss_scale);
  std::set<int> tags_in, epochs_in;
  std::vector<bool> cam_in(ncam, false);
  // Gauge without a reference tag: the anchor keyframe's x, y and yaw are held; its tilt and depth stay
  // free when some keyframe in the problem carries a gravity or a depth prior (manifolds.hpp).
  bool any_gravity = false, any_depth = false;
  if (P.reference_tag_id < 0) {
    for (int e : g.kfs) {
      const Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
      bool used = false;
      for (int oi : ep.obs) used = used || use_obs(g.obs[static_cast<std::size_t>(oi)]);
      if (!used) continue;
      any_gravity = any_gravity || (P.use_gravity_prior && ep.up_rig);
      any_depth = any_depth || (P.use_depth_prior && ep.depth_m);
    }
  }
  auto pose_manifold = [&](int e) -> ceres::Manifold* {
    if (g.gauge_from_priors || P.reference_tag_id >= 0 || e != g.anchor_epoch) return new PoseManifold;
    if (any_gravity && any_depth) return new GaugePoseManifoldTiltDepth;
    if (any_gravity) return new GaugePoseManifoldTilt;
    if (any_depth) return new GaugePoseManifoldDepth;
    return nullptr;  // nothing observes the anchor: held constant below
  };
  for (int e : g.kfs) {
    Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
    for (int oi : ep.obs) {
      const Obs& o = g.obs[static_cast<std::size_t>(oi)];
      if (!use_obs(o)) continue;
      TagVar& tv = g.tags[o.ro.id];
      const auto c = static_cast<std::size_t>(o.ro.camera);
      if (!problem->HasParameterBlock(ep.x.data())) problem->AddParameterBlock(ep.x.data(), 7, pose_manifold(e));
      for (auto* q : {tv.q.data(), g.cam_q[c].data()}) {
        if (!problem->HasParameterBlock(q)) problem->AddParameterBlock(q, 4, new RightQuaternionManifold);
      }
      problem->AddResidualBlock(
          new TagCornersCost(g.make_residual(o)),
          loss, ep.x.data(), tv.q.data(), tv.p.data(), g.cam_q[c].data(), g.cam_p[c].data());
      tags_in.insert(o.ro.id);
      epochs_in.insert(e);
      cam_in[c] = true;
      ++gs.used;
    }
  }
  if (gs.used == 0) {
    if (loss) delete loss;
    throw std::runtime_error("map builder: no consistent observations are left to build a map from");
  }
  for (int e : epochs_in) {
    Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
    ordering->AddElementToGroup(ep.x.data(), 0);
    if (P.use_gravity_prior && ep.up_rig) {
      auto* gp = new GravityResidual;
      gp->f_meas_unit = *ep.up_rig;
      // Two unit axes orthogonal to the measured direction.
      Eigen::Vector3d a = ep.up_rig->unitOrthogonal();
      Eigen::Vector3d b = ep.up_rig->cross(a);
      gp->P.row(0) = a.transpose() / ep.up_sigma_rad;
      gp->P.row(1) = b.transpose() / ep.up_sigma_rad;
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<GravityResidual, 2, 7>(gp), nullptr,
                                ep.x.data());
      ++gs.gravity_priors;
    }
    if (P.use_depth_prior && ep.depth_m) {
      auto* d = new DepthResidual;
      d->depth_m = *ep.depth_m;
      d->lever_rig_m = P.depth_sensor_in_rig_m;
      d->inv_sigma = 1.0 / P.depth_sigma_m;
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<DepthResidual, 1, 7>(d), nullptr,
                                ep.x.data());
      ++gs.depth_priors;
    }
  }
  if (odometry_out) odometry_out->clear();
  if (g.odo.pose) {
    // Pose odometry: every placed keyframe is in the problem (those without a usable view are held
    // by their links alone), linked to the next placed one.
    std::vector<int> placed;
    for (int e : g.kfs) {
      if (g.epochs[static_cast<std::size_t>(e)].known) placed.push_back(e);
    }
    for (std::size_t k = 0; k + 1 < placed.size(); ++k) {
      const int a = placed[k], b = placed[k + 1];
      const std::optional<OdometryLink>& l = g.link_between(a, b);
      if (!l || !l->pose_sigma) continue;
      Epoch& ea = g.epochs[static_cast<std::size_t>(a)];
      Epoch& eb = g.epochs[static_cast<std::size_t>(b)];
      for (int e : {a, b}) {
        Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
        if (!problem->HasParameterBlock(ep.x.data())) {
          problem->AddParameterBlock(ep.x.data(), 7, pose_manifold(e));
          ordering->AddElementToGroup(ep.x.data(), 0);
        }
      }
      auto* r = new RelativePoseResidual;
      r->dR = l->d.dR;
      r->dp = l->d.dp;
      r->inv_sigma_rot = 1.0 / l->pose_sigma->first;
      r->inv_sigma_pos = 1.0 / l->pose_sigma->second;
      const ceres::ResidualBlockId id = problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<RelativePoseResidual, 6, 7, 7>(r), nullptr, ea.x.data(), eb.x.data());
      if (odometry_out) odometry_out->push_back(id);
      ++gs.odometry_links;
    }
  } else if (g.odo.dr) {
    // Beyond the white noise and the in-link random walk, a piecewise-constant bias misses how far
    // the true bias wanders from its segment's mean (~ rw^2 L / 3).
    const double wander = g.odo.nseg > 1 ? OP.gyro_bias_random_walk * std::sqrt(g.odo.seg_len_s / 3.0) : 0.0;
    int prev = -1;
    for (int e : epochs_in) {
      if (prev >= 0) {
        Epoch& ea = g.epochs[static_cast<std::size_t>(prev)];
        Epoch& eb = g.epochs[static_cast<std::size_t>(e)];
        if (const std::optional<OdometryLink>& l = g.link_between(prev, e)) {
          auto* r = new OdometryResidual;
          r->dR = l->d.dR;
          r->dp = l->d.dp;
          r->J_R = l->d.J_R;
          r->J_p = l->d.J_p;
          r->b0 = l->b0;
          const auto [s_rot, s_pos] = link_sigmas(OP, l->d.duration_s, l->d.distance_m, wander);
          r->inv_sigma_rot = 1.0 / s_rot;
          r->inv_sigma_pos = 1.0 / s_pos;
          const ceres::ResidualBlockId id = problem->AddResidualBlock(
              new ceres::AutoDiffCostFunction<OdometryResidual, 6, 7, 7, 3>(r), nullptr, ea.x.data(),
              eb.x.data(), g.odo.bias[static_cast<std::size_t>(l->seg)].data());
          if (odometry_out) odometry_out->push_back(id);
          ++gs.odometry_links;
        }
      }
      prev = e;
    }
    if (gs.odometry_links > 0) {
      for (int k = 0; k < g.odo.nseg; ++k) {
        if (!problem->HasParameterBlock(g.odo.bias[static_cast<std::size_t>(k)].data())) {
          problem->AddParameterBlock(g.odo.bias[static_cast<std::size_t>(k)].data(), 3);
        }
      }
      for (const BiasPrior& bp : g.odo.bias_priors) {
        auto* r = new BiasPriorResidual;
        r->mean = bp.mean;
        r->inv_sigma = 1.0 / bp.sigma;
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<BiasPriorResidual, 3, 3>(r), nullptr,
                                  g.odo.bias[static_cast<std::size_t>(bp.seg)].data());
      }
      // Averages of a random walk over adjacent segments of length L differ by ~ rw sqrt(2 L / 3).
      const double s_rw = OP.gyro_bias_random_walk * std::sqrt(2.0 * g.odo.seg_len_s / 3.0);
      for (int k = 0; k + 1 < g.odo.nseg; ++k) {
        auto* r = new BiasRandomWalkResidual;
        r->inv_sigma = 1.0 / s_rw;
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<BiasRandomWalkResidual, 3, 3, 3>(r),
                                  nullptr, g.odo.bias[static_cast<std::size_t>(k)].data(),
                                  g.odo.bias[static_cast<std::size_t>(k + 1)].data());
      }
    }
  }
  for (int id : tags_in) {
    ordering->AddElementToGroup(g.tags[id].q.data(), 1);
    ordering->AddElementToGroup(g.tags[id].p.data(), 1);
  }
  // Static bodies: each member tag in the problem tied to the body pose; body priors.
  for (std::size_t b = 0; b < P.bodies.size() && b < g.body_x.size(); ++b) {
    if (!g.body_known[b]) continue;
    const MapBuilderParams::StaticBody& body = P.bodies[b];
    bool any = false;
    for (const MapBuilderParams::BodyTag& bt : body.tags) {
      if (!tags_in.count(bt.id)) continue;
      if (!problem->HasParameterBlock(g.body_x[b].data())) {
        problem->AddParameterBlock(g.body_x[b].data(), 7, new PoseManifold);
        ordering->AddElementToGroup(g.body_x[b].data(), 1);
      }
      auto* r = new TagInBodyResidual;
      r->R0 = Eigen::Quaterniond(bt.X_BT.X.linear());
      r->p0 = bt.X_BT.X.translation();
      r->inv_sigma_rot = bt.X_BT.rotation_sigma_rad.cwiseInverse();
      r->inv_sigma_pos = bt.X_BT.position_sigma_m.cwiseInverse();
      TagVar& tv = g.tags[bt.id];
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<TagInBodyResidual, 6, 7, 4, 3>(r), nullptr,
                                g.body_x[b].data(), tv.q.data(), tv.p.data());
      ++gs.tags_in_bodies;
      any = true;
    }
    if (any && body.prior) {
      auto* r = new PosePriorResidual;
      r->R0 = Eigen::Quaterniond(body.prior->X.linear());
      r->p0 = body.prior->X.translation();
      r->inv_sigma_rot = body.prior->rotation_sigma_rad.cwiseInverse();
      r->inv_sigma_pos = body.prior->position_sigma_m.cwiseInverse();
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PosePriorResidual, 6, 7>(r), nullptr,
                                g.body_x[b].data());
      ++gs.body_priors;
    }
  }
  // Surveyed measurements on the tags in the problem (a coordinate needs the map frame fixed by
  // priors or a reference tag: measurement_frame_defined).
  for (const auto& m : P.distance_measurements) {
    if (!tags_in.count(m.tag_a) || !tags_in.count(m.tag_b)) continue;
    auto* r = new PointDistanceResidual;
    r->p_Ta = m.p_Ta;
    r->p_Tb = m.p_Tb;
    r->distance_m = m.distance_m;
    r->inv_sigma = 1.0 / m.sigma_m;
    TagVar& a = g.tags[m.tag_a];
    TagVar& b = g.tags[m.tag_b];
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PointDistanceResidual, 1, 4, 3, 4, 3>(r), nullptr,
                              a.q.data(), a.p.data(), b.q.data(), b.p.data());
    ++gs.distance_measurements;
  }
  if (measurement_frame_defined(g, P)) {
    for (const auto& m : P.coordinate_measurements) {
      if (!tags_in.count(m.tag)) continue;
      auto* r = new PointCoordinateResidual;
      r->p_T = m.p_T;
      r->direction_W = m.direction_W;
      r->value_m = m.value_m;
      r->inv_sigma = 1.0 / m.sigma_m;
      TagVar& t = g.tags[m.tag];
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PointCoordinateResidual, 1, 4, 3>(r), nullptr,
                                t.q.data(), t.p.data());
      ++gs.coordinate_measurements;
    }
  }
  if (use_net_prior) {
    // Each tag is associated with the panel nearest its current estimate at every solve, so a
    // tag first placed a little off settles onto its own panel as the chain improves.
    const NetSpec& net = *rec.net;
    const std::set<int> on_net(rec.net_tag_ids.begin(), rec.net_tag_ids.end());
    const double inv_sp = 1.0 / P.net_prior.position_sigma_m;
    const double inv_sr = 1.0 / std::sin(deg_to_rad(P.net_prior.normal_sigma_deg));
    for (int id : tags_in) {
      if (id == P.reference_tag_id) continue;  // held at its surveyed pose anyway
      if (!on_net.empty() && !on_net.count(id)) continue;
      TagVar& tv = g.tags[id];
      if (tv.p.z() < net.top_depth_m - P.net_prior.depth_margin_m ||
          tv.p.z() > net.bottom_depth_m + P.net_prior.depth_margin_m) {
        continue;
      }
      Eigen::Vector2d n0;
      double d0 = 0.0, dist = 0.0;
      if (!nearest_net_panel(net.polygon_W_m, tv.p.head<2>(), &n0, &d0, &dist) ||
          dist > P.net_prior.max_distance_m) {
        continue;
      }
      // The side the tag faces, from its estimate; a tag seen edge-on to the panel is not on it.
      const Eigen::Vector3d z_tag = from_qstore(tv.q.data()).col(2);
      const double c = z_tag.head<2>().dot(n0);
      if (std::abs(c) < 0.5) continue;
      const double sgn = c > 0.0 ? 1.0 : -1.0;
      auto* r = new NetPlaneResidual;
      r->n = Eigen::Vector3d(sgn * n0.x(), sgn * n0.y(), 0.0);
      r->d_m = sgn * d0 + rec.net_tag_offset_m;
      r->inv_sigma_pos = inv_sp;
      r->inv_sigma_rot = inv_sr;
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<NetPlaneResidual, 4, 4, 3>(r), nullptr,
                                tv.q.data(), tv.p.data());
      ++gs.net_priors;
    }
  }
  for (std::size_t c = 0; c < ncam; ++c) {
    if (!cam_in[c]) continue;
    ordering->AddElementToGroup(g.cam_q[c].data(), 1);
    ordering->AddElementToGroup(g.cam_p[c].data(), 1);
    if (!(P.optimize_extrinsics && c > 0)) {
      problem->SetParameterBlockConstant(g.cam_q[c].data());
      problem->SetParameterBlockConstant(g.cam_p[c].data());
    } else if (c < P.extrinsics_priors.size() && P.extrinsics_priors[c]) {
      auto* r = new ExtrinsicsPriorResidual;
      r->R0 = Eigen::Quaterniond(P.extrinsics_priors[c]->X_GC.linear());
      r->p0 = P.extrinsics_priors[c]->X_GC.translation();
      r->S = P.extrinsics_priors[c]->sqrt_information;
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<ExtrinsicsPriorResidual, 6, 4, 3>(r), nullptr,
                                g.cam_q[c].data(), g.cam_p[c].data());
    }
  }
  if (g.gauge_from_priors) {
    if (gs.body_priors == 0) {
      throw std::runtime_error("map builder: no body with a pose prior has a consistent observation (no gauge)");
    }
  } else if (P.reference_tag_id >= 0) {
    if (!tags_in.count(P.reference_tag_id)) {
      throw std::runtime_error("map builder: no consistent observation of the reference tag " +
                               std::to_string(P.reference_tag_id));
    }
    problem->SetParameterBlockConstant(g.tags[P.reference_tag_id].q.data());
    problem->SetParameterBlockConstant(g.tags[P.reference_tag_id].p.data());
  } else {
    if (!epochs_in.count(g.anchor_epoch) &&
        !problem->HasParameterBlock(g.epochs[static_cast<std::size_t>(g.anchor_epoch)].x.data())) {
      throw std::runtime_error("map builder: the anchoring first keyframe has no consistent observation");
    }
    if (!any_gravity && !any_depth) {
      problem->SetParameterBlockConstant(g.epochs[static_cast<std::size_t>(g.anchor_epoch)].x.data());
    }
  }
  ceres::Solver::Options so;
  if (gs.odometry_links > 0) {
    // Rig poses linked to each other are no independent set: no Schur elimination of them.
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  } else {
    so.linear_solver_type = (tags_in.size() + ncam) * 6 <= 3000 ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
    so.linear_solver_ordering = std::move(ordering);
  }
  so.max_num_iterations = max_iterations;
  so.num_threads = P.num_threads;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.function_tolerance = 1e-9;
  so.parameter_tolerance = 1e-10;
  ceres::Solve(so, problem.get(), &gs.summary);
  if (!gs.summary.IsSolutionUsable()) {
    throw std::runtime_error("map builder: Ceres failed: " + gs.summary.message);
  }
  if (problem_out) *problem_out = std::move(problem);
  return gs;
}

bool measurement_frame_defined(const MapGraph& g, const MapBuilderParams& P) {
  return g.gauge_from_priors || P.reference_tag_id >= 0;
}

}  // namespace netpen::mapping::internal
