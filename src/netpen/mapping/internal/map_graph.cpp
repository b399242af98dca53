#include "netpen/mapping/internal/map_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "netpen/core/tag_geometry.hpp"
#include "netpen/mapping/internal/manifolds.hpp"
#include "netpen/mapping/internal/pinhole.hpp"

namespace netpen::mapping::internal {

Pose3 pose_of(const std::array<double, 4>& q, const Eigen::Vector3d& p) { return make_pose(from_qstore(q.data()), p); }
Pose3 pose_of(const std::array<double, 7>& x) {
  return make_pose(from_qstore(x.data()), Eigen::Vector3d(x[4], x[5], x[6]));
}

double min_edge_px(const std::array<Eigen::Vector2d, 4>& c) {
  double m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) m = std::min(m, (c[(i + 1) % 4] - c[i]).norm());
  return m;
}

void MapGraph::set_cameras(const std::vector<vision::CameraModel>& cams) {
  cameras = &cams;
  const std::size_t ncam = cams.size();
  X_GC.assign(ncam, Pose3::Identity());
  X_CG.assign(ncam, Pose3::Identity());
  for (std::size_t c = 0; c < ncam; ++c) {
    X_GC[c] = cams[c].X_GC();
    X_CG[c] = X_GC[c].inverse();
  }
  cam_q.assign(ncam, std::array<double, 4>{});
  cam_p.assign(ncam, Eigen::Vector3d::Zero());
  for (std::size_t c = 0; c < ncam; ++c) {
    cam_q[c] = to_qstore(X_GC[c].linear());
    cam_p[c] = X_GC[c].translation();
  }
}

const std::optional<OdometryLink>& MapGraph::link_between(int ea, int eb) {
  return odo.link(ea, eb, epochs[static_cast<std::size_t>(ea)].stamp, epochs[static_cast<std::size_t>(eb)].stamp);
}

double MapGraph::obs_rms(const Obs& o, const Pose3& X_WG, const Pose3& X_WT) const {
  const Pose3 X_CT = X_CG[static_cast<std::size_t>(o.ro.camera)] * X_WG.inverse() * X_WT;
  return corners_rms_px(Pinhole::of((*cameras)[static_cast<std::size_t>(o.ro.camera)]), X_CT, o.ro.size_m,
                        o.ro.ideal_px);
}

TagCornersResidual MapGraph::make_residual(const Obs& o) const {
  TagCornersResidual r;
  for (int i = 0; i < 4; ++i) r.p_tag[i] = tag_corner_in_tag(i, o.ro.size_m);
  r.u_meas = o.ro.ideal_px;
  r.W = o.ro.W;
  const Pinhole ph = Pinhole::of((*cameras)[static_cast<std::size_t>(o.ro.camera)]);
  r.fx = ph.fx;
  r.fy = ph.fy;
  r.cx = ph.cx;
  r.cy = ph.cy;
  return r;
}

double MapGraph::residual_rms_px(const Obs& o, double sigma_px) const {
  const Epoch& ep = epochs[static_cast<std::size_t>(o.epoch)];
  const TagVar& tv = tags.at(o.ro.id);
  const auto c = static_cast<std::size_t>(o.ro.camera);
  const TagCornersResidual r = make_residual(o);
  double res[8];
  if (!r(ep.x.data(), tv.q.data(), tv.p.data(), cam_q[c].data(), cam_p[c].data(), res)) {
    return std::numeric_limits<double>::infinity();
  }
  double s = 0;
  for (double v : res) s += v * v;
  return std::sqrt(s / 4.0) * sigma_px;
}

void collect_observations(const SurveyRecording& rec, const MapBuilderParams& P,
                          const std::function<double(int)>& size_of, MapGraph* g, MapBuildReport* report,
                          PreparedObsCache* cache) {
  const std::size_t ncam = rec.cameras.size();
  std::vector<Epoch>& epochs = g->epochs;
  std::vector<Obs>& obs = g->obs;
  std::map<int, TagVar>& tags = g->tags;
  std::vector<std::size_t> order(rec.frames.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) {
                     return rec.frames[a].capture_stamp < rec.frames[b].capture_stamp;
                   });
  report->frames = static_cast<int>(rec.frames.size());
  for (std::size_t fi : order) {
    const DetectionFrame& f = rec.frames[fi];
    if (epochs.empty() || epochs.back().stamp != f.capture_stamp) {
      epochs.emplace_back();
      epochs.back().stamp = f.capture_stamp;
    }
    const int e = static_cast<int>(epochs.size()) - 1;
    for (const TagObservation& t : f.tags) {
      ++report->observations;
      if (f.camera_index < 0 || f.camera_index >= static_cast<int>(ncam) || t.id < 0 || t.hamming > P.max_hamming ||
          !(t.decision_margin >= P.min_decision_margin)) {
        ++report->observations_invalid;
        continue;
      }
      Obs o;
      o.epoch = e;
      o.ro.camera = f.camera_index;
      o.ro.size_m = size_of(t.id);
      const vision::CameraModel& cam = rec.cameras[static_cast<std::size_t>(f.camera_index)];
      const auto key = std::make_tuple(f.capture_stamp, f.camera_index, t.id,
                                       static_cast<std::size_t>(&t - f.tags.data()));
      std::optional<RigObs>* cached = nullptr;
      if (cache) {
        const auto it = cache->entries.find(key);
        if (it != cache->entries.end()) cached = &it->second;
      }
      if (cached) {
        if (!*cached) {
          ++report->observations_invalid;
          continue;
        }
        o.ro = **cached;
        o.ro.size_m = size_of(t.id);
      } else {
        const bool ok = prepare_rig_obs(cam, t, P.corner_sigma_px, &o.ro);
        if (cache) cache->entries[key] = ok ? std::optional<RigObs>(o.ro) : std::nullopt;
        if (!ok) {
          ++report->observations_invalid;
          continue;
        }
      }
      const double edge = min_edge_px(o.ro.ideal_px);
      if (edge < P.min_tag_size_px) {
        ++report->observations_invalid;
        continue;
      }
      o.quality = edge * std::min(o.ro.cand.ambiguity_ratio, 10.0);
      epochs[static_cast<std::size_t>(e)].obs.push_back(static_cast<int>(obs.size()));
      ++tags[t.id].seen;
      obs.push_back(o);
    }
  }
  // Drop epochs without usable observations (but those the pose odometry covers).
  {
    const PoseOdometry* po = g->odo.pose ? &*g->odo.pose : nullptr;
    std::vector<Epoch> kept;
    std::vector<int> remap(epochs.size(), -1);
    for (std::size_t e = 0; e < epochs.size(); ++e) {
      if (epochs[e].obs.empty() && !(po && po->covers(epochs[e].stamp))) continue;
      remap[e] = static_cast<int>(kept.size());
      kept.push_back(std::move(epochs[e]));
    }
    for (auto& o : obs) o.epoch = remap[static_cast<std::size_t>(o.epoch)];
    epochs = std::move(kept);
  }
  report->epochs = static_cast<int>(epochs.size());
}

}  // namespace netpen::mapping::internal
