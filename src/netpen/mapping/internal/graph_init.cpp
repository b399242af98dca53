#include "netpen/mapping/internal/graph_init.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <queue>
#include <utility>
#include <vector>

#include "netpen/core/angles.hpp"
#include "netpen/mapping/internal/manifolds.hpp"
#include "netpen/mapping/internal/map_problem.hpp"
#include "netpen/mapping/internal/preintegration.hpp"
#include "netpen/mapping/internal/rig_pose_solver.hpp"
#include "netpen/mapping/internal/rig_residual.hpp"
#include "netpen/mapping/internal/sensor_priors.hpp"

namespace netpen::mapping::internal {

namespace {

// Looser than any plausible depth-sensor error plus the initial pose error, tighter than the
// distance between tag rows.
constexpr double kInitMaxDepthError_m = 0.1;

class GraphInitialiser {
 public:
  GraphInitialiser(MapGraph& graph, const SurveyRecording& recording, const MapBuilderParams& params,
                   MapBuildReport* rep)
      : g(graph), rec(recording), P(params), OP(params.odometry), report(rep) {
    ropt.loss = static_cast<RobustLossKind>(P.loss);
    ropt.loss_scale = P.loss_scale;
    ropt.sigma_px = P.corner_sigma_px;
    ropt.consensus_px = P.init_reject_px * 2.0;
    ropt.reject_px = P.init_reject_px;
    ropt.max_iterations = 10;
    ropt.compute_covariance = false;
    wander_init = g.odo.nseg > 1 ? OP.gyro_bias_random_walk * std::sqrt(g.odo.seg_len_s / 3.0) : 0.0;
    K = g.kfs.size();
  }

  void run() {
    // 4. Initialisation, best observations first.
    if (P.reference_tag_id >= 0) {
      set_tag(P.reference_tag_id, P.T_map_reference_tag);
      push_tag(P.reference_tag_id);
    } else {
      g.anchor_epoch = g.kfs.front();
      const Epoch& ep = g.epochs[static_cast<std::size_t>(g.anchor_epoch)];
      Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
      const Eigen::Matrix3d R0 = level_from_up(P.use_gravity_prior ? ep.up_rig : std::nullopt);
      if (ep.depth_m) p0.z() = *ep.depth_m - (R0 * P.depth_sensor_in_rig_m).z();
      set_epoch(g.anchor_epoch, make_pose(R0, p0));
      push_epoch(g.anchor_epoch);
    }
    run_queue();
    // 4a. Through the odometry chain: what co-visibility does not reach (tags never in view together)
    // is reached by dead reckoning from the nearest placed keyframe, forwards or backwards in time.
    // Of the unplaced keyframes that see an unplaced tag, those whose dead-reckoning sigma is within a
    // factor 2 of the smallest compete on observation quality (best observations first); the winner
    // is placed, its tags follow from it through the queue, and the chain is walked again.
    // Incrementally: every init_solve_every placements the graph placed so far is solved, so the
    // chain goes on from re-estimated poses and biases (a chain run on a wrong bias for the whole
    // survey bends so far that the batch lands in a folded minimum).
    while (g.odo.active() && K > 0) {
      if (!place_by_odometry()) break;
    }

    // 4b. Re-placement by consensus, in three passes: each tag from whichever of its observations (either IPPE
    // solution) the most placed keyframes agree with, then each keyframe again from the updated tags.
    // This undoes an early placement from a misread id or a wrong flip before the gate below.
    for (int pass = 0; pass < 3; ++pass) {
      for (auto& [id, tv] : g.tags) place_tag_by_consensus(id);
      for (int e : g.kfs) {
        Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
        if (!ep.known || e == g.anchor_epoch) continue;
        std::vector<RigObs> ros = placed_tag_views(ep);
        if (g.odo.active() && ros.size() < 2) continue;  // as above: the chain holds it
        RigSolveOptions o = rig_options_for(ep);
        if (!o.previous) o.previous = pose_of(ep.x);
        const RigSolveResult r = solve_rig_pose(ros, *g.cameras, o);
        const bool depth_ok =
            !ep.depth_m ||
            std::abs(r.X_WG.translation().z() + (r.X_WG.linear() * P.depth_sensor_in_rig_m).z() -
                     *ep.depth_m) < kInitMaxDepthError_m;
        if (r.ok && depth_ok) {
          const auto q = to_qstore(r.X_WG.linear());
          std::copy(q.begin(), q.end(), ep.x.begin());
          for (int i = 0; i < 3; ++i) ep.x[4 + static_cast<std::size_t>(i)] = r.X_WG.translation()[i];
        }
      }
    }
  }

 private:
  void push_epoch(int e) {
    for (int oi : g.epochs[static_cast<std::size_t>(e)].obs) {
      if (!g.tags[g.obs[static_cast<std::size_t>(oi)].ro.id].known) {
        pq.push({g.obs[static_cast<std::size_t>(oi)].quality, oi});
      }
    }
  }
  void push_tag(int id) {
    for (int oi : g.tags[id].obs) {
      if (!g.epochs[static_cast<std::size_t>(g.obs[static_cast<std::size_t>(oi)].epoch)].known) {
        pq.push({g.obs[static_cast<std::size_t>(oi)].quality, oi});
      }
    }
  }
  void set_tag(int id, const Pose3& T) {
    TagVar& tv = g.tags[id];
    tv.known = true;
    tv.q = to_qstore(T.linear());
    tv.p = T.translation();
  }
  void set_epoch(int e, const Pose3& T) {
    Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
    ep.known = true;
    const auto q = to_qstore(T.linear());
    std::copy(q.begin(), q.end(), ep.x.begin());
    for (int i = 0; i < 3; ++i) ep.x[4 + static_cast<std::size_t>(i)] = T.translation()[i];
    ++report->keyframes_initialized;
  }
  // The keyframe's views of placed tags, each with the tag's current pose.
  std::vector<RigObs> placed_tag_views(const Epoch& ep) {
    std::vector<RigObs> ros;
    for (int oj : ep.obs) {
      const Obs& k = g.obs[static_cast<std::size_t>(oj)];
      const TagVar& tk = g.tags[k.ro.id];
      if (!tk.known) continue;
      RigObs r = k.ro;
      r.X_WT = pose_of(tk.q, tk.p);
      ros.push_back(r);
    }
    return ros;
  }
  // The rig-pose options for one keyframe: its IMU gravity hint, if it has one, gates the tilt.
  RigSolveOptions rig_options_for(const Epoch& ep) const {
    RigSolveOptions o = ropt;
    o.up_rig = ep.up_rig.value_or(Eigen::Vector3d(0, 0, -1));
    o.max_tilt_rad = ep.up_rig ? deg_to_rad(P.max_tilt_deg) : kPi;
    if (const auto n = neighbour_pose(ep)) o.previous = *n;
    return o;
  }
  // The placed keyframe nearest in time within P.flip_neighbour_max_s, if the rule is on: it votes on
  // a single tag's planar flip as the previous estimate does in the localizer (a rig turns little
  // between frames; TagSLAM's fake odometry).
  std::optional<Pose3> neighbour_pose(const Epoch& ep) const {
    if (!(P.flip_neighbour_max_s > 0)) return std::nullopt;
    double best = P.flip_neighbour_max_s;
    std::optional<Pose3> out;
    const auto it = std::lower_bound(g.kfs.begin(), g.kfs.end(), ep.stamp, [&](int e, Time t) {
      return g.epochs[static_cast<std::size_t>(e)].stamp < t;
    });
    const auto at = static_cast<std::ptrdiff_t>(it - g.kfs.begin());
    for (int dir : {-1, +1}) {
      for (std::ptrdiff_t i = dir < 0 ? at - 1 : at; i >= 0 && i < static_cast<std::ptrdiff_t>(g.kfs.size()); i += dir) {
        const Epoch& en = g.epochs[static_cast<std::size_t>(g.kfs[static_cast<std::size_t>(i)])];
        const double dt = std::abs(to_seconds(en.stamp - ep.stamp));
        if (dt > best) break;
        if (&en == &ep || !en.known) continue;
        best = dt;
        out = pose_of(en.x);
        break;
      }
    }
    return out;
  }

  // Places what the queue reaches through co-visibility.
  void run_queue() {
    while (!pq.empty()) {
      const int oi = pq.top().second;
      pq.pop();
      const Obs& o = g.obs[static_cast<std::size_t>(oi)];
      Epoch& ep = g.epochs[static_cast<std::size_t>(o.epoch)];
      TagVar& tv = g.tags[o.ro.id];
      if (ep.known == tv.known) continue;
      if (ep.known) {
        // Place the tag; of its two IPPE solutions take the one that best explains every observation
        // of this tag from keyframes already placed (the planar flip, decided by more views).
        const Pose3 X_WC = pose_of(ep.x) * g.X_GC[static_cast<std::size_t>(o.ro.camera)];
        int best = 0;
        double best_err = std::numeric_limits<double>::infinity();
        for (int s = 0; s < o.ro.cand.count; ++s) {
          const Pose3 T = X_WC * o.ro.cand.X_CT[s];
          double err = 0;
          for (int oj : tv.obs) {
            const Obs& k = g.obs[static_cast<std::size_t>(oj)];
            const Epoch& ek = g.epochs[static_cast<std::size_t>(k.epoch)];
            if (!ek.known) continue;
            err += std::min(g.obs_rms(k, pose_of(ek.x), T), P.init_reject_px * 4.0);
          }
          if (err < best_err) best_err = err, best = s;
        }
        set_tag(o.ro.id, X_WC * o.ro.cand.X_CT[best]);
        push_tag(o.ro.id);
      } else {
        // Place the keyframe from every placed tag it sees, robustly, with IMU gravity for flips.
        std::vector<RigObs> ros = placed_tag_views(ep);
        // With odometry, a keyframe that sees a single placed tag waits for the dead-reckoning chain:
        // one small tag's planar flip, taken wrongly, would turn everything chained after it.
        // (The first keyframe of all, placed from the reference tag, has no chain to wait for.)
        if (g.odo.active() && ros.size() < 2 && report->keyframes_initialized > 0) continue;
        const RigSolveResult r = solve_rig_pose(ros, *g.cameras, rig_options_for(ep));
        if (!r.ok) continue;  // retried when another of its tags is placed
        // The depth sensor vetoes a placement far from its reading (a misread id seen alone).
        if (ep.depth_m &&
            std::abs(r.X_WG.translation().z() + (r.X_WG.linear() * P.depth_sensor_in_rig_m).z() -
                     *ep.depth_m) > kInitMaxDepthError_m) {
          continue;
        }
        set_epoch(o.epoch, r.X_WG);
        push_epoch(o.epoch);
        repush_neighbours(o.epoch);
      }
    }
  }

  // With the neighbour flip vote: the unplaced keyframes next in time to a newly placed one are
  // tried again (a single-tag keyframe that was ambiguous may now be decided by it).
  void repush_neighbours(int e) {
    if (!(P.flip_neighbour_max_s > 0)) return;
    const Time t = g.epochs[static_cast<std::size_t>(e)].stamp;
    const auto it = std::lower_bound(g.kfs.begin(), g.kfs.end(), t, [&](int k, Time s) {
      return g.epochs[static_cast<std::size_t>(k)].stamp < s;
    });
    const auto at = static_cast<std::ptrdiff_t>(it - g.kfs.begin());
    for (std::ptrdiff_t i : {at - 1, at + 1}) {
      if (i < 0 || i >= static_cast<std::ptrdiff_t>(g.kfs.size())) continue;
      const int n = g.kfs[static_cast<std::size_t>(i)];
      const Epoch& en = g.epochs[static_cast<std::size_t>(n)];
      if (en.known || std::abs(to_seconds(en.stamp - t)) > P.flip_neighbour_max_s) continue;
      for (int oi : en.obs) {
        if (g.tags[g.obs[static_cast<std::size_t>(oi)].ro.id].known) pq.push({g.obs[static_cast<std::size_t>(oi)].quality, oi});
      }
    }
  }

  // Solves the graph placed so far (observations consistent with it).
  void solve_placed() {
    solve_map_problem(
        g, rec, P,
        [&](const Obs& o) {
          const Epoch& ep = g.epochs[static_cast<std::size_t>(o.epoch)];
          const TagVar& tv = g.tags[o.ro.id];
          return ep.known && tv.known && g.obs_rms(o, pose_of(ep.x), pose_of(tv.q, tv.p)) < P.init_reject_px;
        },
        OP.init_solve_iterations, nullptr, nullptr);
    ++report->incremental_solves;
    placed_since_solve = 0;
  }

  bool known_at_kf(std::size_t i) const { return g.epochs[static_cast<std::size_t>(g.kfs[i])].known; }

  // One step of the chain from keyframe i towards i + dir, or nullopt without a link.
  std::optional<std::pair<Pose3, const OdometryLink*>> chain_step(std::size_t i, int dir, const Pose3& T) {
    const std::size_t j = dir > 0 ? i + 1 : i - 1;
    const std::optional<OdometryLink>& l =
        dir > 0 ? g.link_between(g.kfs[i], g.kfs[j]) : g.link_between(g.kfs[j], g.kfs[i]);
    if (!l) return std::nullopt;
    return std::make_pair(dir > 0 ? T * g.odo.link_pose(*l) : T * g.odo.link_pose(*l).inverse(), &*l);
  }

  // 4a, one placement: false when the chain reaches no further.
  bool place_by_odometry() {
    const double extra_bias = std::hypot(
        report->gyro_bias_from_stationary_start ? g.odo.bias_priors.front().sigma : OP.gyro_bias_sigma_rad_s,
        wander_init);
    struct Cand {
      std::size_t i;
      Pose3 T;
      double sigma;  // position, per axis (m)
      double quality;
    };
    // Fronts: (placed keyframe, direction).
    std::vector<std::pair<std::size_t, int>> fronts;
    for (std::size_t i = 0; i < K; ++i) {
      if (!known_at_kf(i)) continue;
      if (i + 1 < K && !known_at_kf(i + 1)) fronts.emplace_back(i, +1);
      if (i > 0 && !known_at_kf(i - 1)) fronts.emplace_back(i, -1);
    }
    // Position sigma of a chain of links: dead reckoning's grows with the summed time and distance;
    // pose odometry's links carry their own (variances add).
    auto chain_sigma = [&](double T_s, double d_m, double var_pose) {
      return g.odo.dr ? link_sigmas(OP, T_s, d_m, extra_bias).second : std::sqrt(var_pose);
    };
    auto pose_var = [](const OdometryLink& l) { return l.pose_sigma ? l.pose_sigma->second * l.pose_sigma->second : 0.0; };
    double min_sigma = std::numeric_limits<double>::infinity();
    for (const auto& [i0, dir] : fronts) {
      if (const auto st = chain_step(i0, dir, pose_of(g.epochs[static_cast<std::size_t>(g.kfs[i0])].x))) {
        min_sigma = std::min(min_sigma, chain_sigma(st->second->d.duration_s, st->second->d.distance_m,
                                                    pose_var(*st->second)));
      }
    }
    if (!std::isfinite(min_sigma)) return false;
    std::vector<Cand> cands;
    for (const auto& [i0, dir] : fronts) {
      Pose3 T = pose_of(g.epochs[static_cast<std::size_t>(g.kfs[i0])].x);
      double T_s = 0, d_m = 0, var_pose = 0;
      for (std::size_t i = i0;;) {
        if ((dir < 0 && i == 0) || (dir > 0 && i + 1 >= K)) break;
        const std::size_t j = dir > 0 ? i + 1 : i - 1;
        if (known_at_kf(j)) break;
        const auto st = chain_step(i, dir, T);
        if (!st) break;
        T = st->first;
        T_s += st->second->d.duration_s;
        d_m += st->second->d.distance_m;
        var_pose += pose_var(*st->second);
        const double sigma = chain_sigma(T_s, d_m, var_pose);
        if (sigma > 2.0 * min_sigma) break;
        double q = -1;
        for (int oi : g.epochs[static_cast<std::size_t>(g.kfs[j])].obs) {
          const Obs& o = g.obs[static_cast<std::size_t>(oi)];
          if (!g.tags[o.ro.id].known) q = std::max(q, o.quality);
        }
        // A keyframe whose tags are all placed but that vision could not place (one ambiguous tag)
        // is placed by dead reckoning too, after any that bring new tags.
        cands.push_back(Cand{j, T, sigma, std::max(q, 0.0)});
        i = j;
      }
    }
    if (cands.empty()) return false;
    const Cand* best = nullptr;
    for (const Cand& c : cands) {
      if (!best || c.quality > best->quality || (c.quality == best->quality && c.sigma < best->sigma)) best = &c;
    }
    const int e = g.kfs[best->i];
    // A loop closure: the keyframe sees a placed tag that no placed keyframe near it in time has
    // seen (the chain comes back to it). The chain's pose has drifted by then, and the gate below
    // would drop the tag's observations as inconsistent: place the keyframe from vision instead
    // (the chain's pose decides the planar flip) and solve, which spreads the closure's error.
    bool closure = false;
    Pose3 T_place = best->T;
    {
      const Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
      std::vector<RigObs> ros;
      for (int oj : ep.obs) {
        const Obs& k = g.obs[static_cast<std::size_t>(oj)];
        const TagVar& tk = g.tags[k.ro.id];
        if (!tk.known) continue;
        bool recent = false;
        for (int ol : tk.obs) {
          const Epoch& el = g.epochs[static_cast<std::size_t>(g.obs[static_cast<std::size_t>(ol)].epoch)];
          if (el.known && std::abs(to_seconds(el.stamp - ep.stamp)) < OP.loop_closure_min_s) {
            recent = true;
            break;
          }
        }
        if (recent) continue;
        RigObs r = k.ro;
        r.X_WT = pose_of(tk.q, tk.p);
        ros.push_back(r);
      }
      if (!ros.empty()) {
        RigSolveOptions o = rig_options_for(ep);
        o.previous = best->T;
        o.prev_max_rotation_rad = kPi;  // the chain may have drifted far; only the flip is asked
        const RigSolveResult r = solve_rig_pose(ros, *g.cameras, o);
        const bool depth_ok =
            !ep.depth_m || std::abs(r.X_WG.translation().z() +
                                    (r.X_WG.linear() * P.depth_sensor_in_rig_m).z() - *ep.depth_m) <
                               kInitMaxDepthError_m;
        if (r.ok && depth_ok) {
          T_place = r.X_WG;
          closure = true;
        }
      }
    }
    // Pose odometry, not a closure: vision's pose from the placed tags in view (the chain deciding the
    // planar flip) where its position is within three sigmas of the chain's (per axis, so sqrt(3) of
    // that in norm), else the chain's position with vision's rotation. Such an odometry's steps are
    // loose and its rotation the weaker part (TagSLAM's test_22: a T265 at 2 cm / 0.02 rad a step,
    // 0.07-0.11 rad off the tags in a tenth of its steps), and a keyframe started on the chain tens of
    // pixels off its own views would have them dropped by the gate below. A dead-reckoning chain keeps
    // its pose: its short links are tight, and a far single tag's view is not.
    if (!closure && g.odo.pose) {
      const Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
      const std::vector<RigObs> ros = placed_tag_views(ep);
      if (!ros.empty()) {
        RigSolveOptions o = rig_options_for(ep);
        o.previous = best->T;
        o.prev_max_rotation_rad = kPi;
        const RigSolveResult r = solve_rig_pose(ros, *g.cameras, o);
        const double k3 = 3.0 * std::sqrt(3.0);
        const bool near_chain = r.ok && (r.X_WG.translation() - best->T.translation()).norm() < k3 * best->sigma;
        const bool depth_ok =
            !ep.depth_m || std::abs(r.X_WG.translation().z() + (r.X_WG.linear() * P.depth_sensor_in_rig_m).z() -
                                    *ep.depth_m) < kInitMaxDepthError_m;
        if (near_chain && depth_ok) {
          T_place = r.X_WG;
        } else {
          // Vision's position is too far from the chain's (a far single tag fixes its own depth and
          // the rotation about the line of sight poorly): the chain's position, vision's rotation.
          std::vector<RigCornersResidual> res;
          for (const RigObs& ro : ros) res.push_back(make_rig_residual(ro, (*g.cameras)[static_cast<std::size_t>(ro.camera)]));
          RigSolveOptions ho = o;
          ho.hold_position = true;
          ho.compute_covariance = false;
          const RigSolveResult rr = refine_rig_pose(res, std::vector<bool>(res.size(), true), best->T, ho);
          if (rr.ok) T_place = rr.X_WG;
        }
      }
    }
    set_epoch(e, T_place);
    if (closure) {
      ++report->loop_closures;
    } else {
      ++report->keyframes_initialized_by_odometry;
    }
    push_epoch(e);
    run_queue();
    if (closure || ++placed_since_solve >= OP.init_solve_every) solve_placed();
    return true;
  }

  // 4b: a tag from whichever candidate the most placed keyframes agree with.
  void place_tag_by_consensus(int id) {
    TagVar& tv = g.tags[id];
    if (!tv.known || id == P.reference_tag_id) return;
    // Candidates from the best placed views (quality order; at most P.consensus_candidate_views if > 0):
    // scoring each against every view is quadratic in a tag's views.
    std::vector<std::pair<double, int>> placed;
    for (int oi : tv.obs) {
      const Obs& o = g.obs[static_cast<std::size_t>(oi)];
      if (g.epochs[static_cast<std::size_t>(o.epoch)].known) placed.emplace_back(o.quality, oi);
    }
    const std::size_t ncand =
        P.consensus_candidate_views > 0 ? std::min<std::size_t>(placed.size(), static_cast<std::size_t>(P.consensus_candidate_views))
                                        : placed.size();
    std::partial_sort(placed.begin(), placed.begin() + static_cast<std::ptrdiff_t>(ncand), placed.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<Pose3> cands;
    for (std::size_t k = 0; k < ncand; ++k) {
      const Obs& o = g.obs[static_cast<std::size_t>(placed[k].second)];
      const Epoch& ep = g.epochs[static_cast<std::size_t>(o.epoch)];
      const Pose3 X_WC = pose_of(ep.x) * g.X_GC[static_cast<std::size_t>(o.ro.camera)];
      for (int s2 = 0; s2 < o.ro.cand.count; ++s2) cands.push_back(X_WC * o.ro.cand.X_CT[s2]);
    }
    int best_support = -1;
    double best_err = 0;
    Pose3 best = pose_of(tv.q, tv.p);
    cands.push_back(best);
    for (const Pose3& T : cands) {
      int support = 0;
      double err = 0;
      for (int oi : tv.obs) {
        const Obs& o = g.obs[static_cast<std::size_t>(oi)];
        const Epoch& ep = g.epochs[static_cast<std::size_t>(o.epoch)];
        if (!ep.known) continue;
        const double e = g.obs_rms(o, pose_of(ep.x), T);
        if (e < P.init_reject_px) ++support;
        err += std::min(e, P.init_reject_px);
      }
      if (support > best_support || (support == best_support && err < best_err)) {
        best_support = support;
        best_err = err;
        best = T;
      }
    }
    set_tag(id, best);
  }

  MapGraph& g;
  const SurveyRecording& rec;
  const MapBuilderParams& P;
  const MapBuilderParams::Odometry& OP;
  MapBuildReport* report;
  using Edge = std::pair<double, int>;  // quality, observation
  std::priority_queue<Edge> pq;
  RigSolveOptions ropt;
  int placed_since_solve = 0;
  double wander_init = 0.0;
  std::size_t K = 0;
};

}  // namespace

void initialise_graph(MapGraph& g, const SurveyRecording& rec, const MapBuilderParams& P, MapBuildReport* report) {
  GraphInitialiser(g, rec, P, report).run();
}

void gate_initial_observations(MapGraph& g, const MapBuilderParams& P, MapBuildReport* report) {
  // 5. Consistency gate before the graph.
  for (int e : g.kfs) {
    Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
    for (int oi : ep.obs) {
      Obs& o = g.obs[static_cast<std::size_t>(oi)];
      const TagVar& tv = g.tags[o.ro.id];
      if (!ep.known || !tv.known) {
        o.keep = false;
        continue;
      }
      if (!(g.obs_rms(o, pose_of(ep.x), pose_of(tv.q, tv.p)) < P.init_reject_px)) {
        o.keep = false;
        ++report->observations_rejected_init;
      }
    }
  }
  for (auto& [id, tv] : g.tags) {
    if (!tv.known) ++report->tags_unreached;
  }
}

}  // namespace netpen::mapping::internal
