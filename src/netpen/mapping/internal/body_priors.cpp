#include "netpen/mapping/internal/body_priors.hpp"

#include <algorithm>
#include <limits>
#include <vector>

#include "netpen/mapping/internal/manifolds.hpp"

namespace netpen::mapping::internal {

namespace {

void set_pose(std::array<double, 7>& x, const Pose3& T) {
  const auto q = to_qstore(T.linear());
  std::copy(q.begin(), q.end(), x.begin());
  for (int i = 0; i < 3; ++i) x[4 + static_cast<std::size_t>(i)] = T.translation()[i];
}

}  // namespace

PriorAlignment align_graph_to_priors(MapGraph& g, const MapBuilderParams& P) {
  struct PriorTag {
    int id;
    Pose3 X_WT0;
  };
  std::vector<PriorTag> priors;
  for (const auto& body : P.bodies) {
    if (!body.prior) continue;
    for (const auto& bt : body.tags) {
      const auto it = g.tags.find(bt.id);
      if (it == g.tags.end() || !it->second.known) continue;
      priors.push_back({bt.id, body.prior->X * bt.X_BT.X});
    }
  }
  if (priors.empty()) return {};
  int best_support = -1;
  double best_err = std::numeric_limits<double>::infinity();
  Pose3 best = Pose3::Identity();
  for (const PriorTag& h : priors) {
    const TagVar& th = g.tags.at(h.id);
    const Pose3 A = h.X_WT0 * pose_of(th.q, th.p).inverse();
    int support = 0;
    double err = 0;
    for (const PriorTag& o : priors) {
      const TagVar& to = g.tags.at(o.id);
      const double d = (A * to.p - o.X_WT0.translation()).norm();
      if (d < P.prior_align_gate_m) ++support;
      err += std::min(d, P.prior_align_gate_m);
    }
    if (support > best_support || (support == best_support && err < best_err)) {
      best_support = support;
      best_err = err;
      best = A;
    }
  }
  for (int e : g.kfs) {
    Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
    if (ep.known) set_pose(ep.x, best * pose_of(ep.x));
  }
  PriorAlignment out;
  out.support = best_support;
  for (const PriorTag& o : priors) {
    const TagVar& to = g.tags.at(o.id);
    if (!((best * to.p - o.X_WT0.translation()).norm() < P.prior_align_gate_m)) out.disagreeing.push_back(o.id);
  }
  for (auto& [id, tv] : g.tags) {
    if (!tv.known) continue;
    const Pose3 T = best * pose_of(tv.q, tv.p);
    tv.q = to_qstore(T.linear());
    tv.p = T.translation();
  }
  g.gauge_from_priors = true;
  return out;
}

void place_bodies(MapGraph& g, const MapBuilderParams& P) {
  g.body_x.assign(P.bodies.size(), std::array<double, 7>{0, 0, 0, 1, 0, 0, 0});
  g.body_known.assign(P.bodies.size(), false);
  for (std::size_t b = 0; b < P.bodies.size(); ++b) {
    const auto& body = P.bodies[b];
    const MapBuilderParams::BodyTag* best = nullptr;
    std::size_t best_obs = 0;
    for (const auto& bt : body.tags) {
      const auto it = g.tags.find(bt.id);
      if (it == g.tags.end() || !it->second.known) continue;
      if (!best || it->second.obs.size() > best_obs) best = &bt, best_obs = it->second.obs.size();
    }
    if (!best) continue;
    g.body_known[b] = true;
    if (body.prior && g.gauge_from_priors) {
      set_pose(g.body_x[b], body.prior->X);
    } else {
      const TagVar& tv = g.tags.at(best->id);
      set_pose(g.body_x[b], pose_of(tv.q, tv.p) * best->X_BT.X.inverse());
    }
  }
}

}  // namespace netpen::mapping::internal
