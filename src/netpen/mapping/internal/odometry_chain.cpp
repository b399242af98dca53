#include "netpen/mapping/internal/odometry_chain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace netpen::mapping::internal {

int OdometryChain::seg_of(Time t) const {
  const int k = static_cast<int>(std::floor(to_seconds(t - seg_t0) / seg_len_s));
  return std::clamp(k, 0, nseg - 1);
}

Eigen::Vector3d OdometryChain::bias_of(int k) const {
  const auto& b = bias[static_cast<std::size_t>(k)];
  return Eigen::Vector3d(b[0], b[1], b[2]);
}

PoseOdometry::PoseOdometry(const std::vector<RigOdometrySample>& samples, double max_gap_s)
    : max_gap_(from_seconds(max_gap_s)) {
  for (const RigOdometrySample& x : samples) {
    if (!x.X_OG.matrix().allFinite()) continue;
    if (!s_.empty()) {
      if (x.stamp <= s_.back().stamp) continue;
      if (!(x.rotation_sigma_rad > 0 && std::isfinite(x.rotation_sigma_rad) && x.position_sigma_m > 0 &&
            std::isfinite(x.position_sigma_m))) {
        continue;
      }
    }
    s_.push_back(x);
  }
}

std::size_t PoseOdometry::upper(Time t) const {
  return static_cast<std::size_t>(
      std::upper_bound(s_.begin(), s_.end(), t, [](Time v, const RigOdometrySample& x) { return v < x.stamp; }) -
      s_.begin());
}

bool PoseOdometry::covers(Time t) const {
  if (s_.empty() || t < s_.front().stamp || t > s_.back().stamp) return false;
  const std::size_t j = upper(t);
  if (j == 0) return false;
  if (s_[j - 1].stamp == t) return true;
  return j < s_.size() && s_[j].stamp - s_[j - 1].stamp <= max_gap_;
}

std::optional<Pose3> PoseOdometry::pose_at(Time t) const {
  if (!covers(t)) return std::nullopt;
  const std::size_t j = upper(t);
  const RigOdometrySample& a = s_[j - 1];
  if (a.stamp == t) return a.X_OG;
  const RigOdometrySample& b = s_[j];
  const double u = static_cast<double>(t - a.stamp) / static_cast<double>(b.stamp - a.stamp);
  const Eigen::Quaterniond qa(a.X_OG.linear()), qb(b.X_OG.linear());
  return make_pose(qa.slerp(u, qb).toRotationMatrix(),
                   (1.0 - u) * a.X_OG.translation() + u * b.X_OG.translation());
}

std::optional<OdometryLink> PoseOdometry::link(Time ta, Time tb) const {
  if (!(ta < tb)) return std::nullopt;
  const auto Xa = pose_at(ta), Xb = pose_at(tb);
  if (!Xa || !Xb) return std::nullopt;
  // No link across a gap: every increment between the two stamps within max_gap.
  const std::size_t ja = upper(ta), jb = upper(tb);
  double var_rot = 0, var_pos = 0;
  for (std::size_t j = std::max<std::size_t>(ja, 1); j < s_.size() && j <= jb; ++j) {
    const RigOdometrySample& p = s_[j - 1];
    const RigOdometrySample& x = s_[j];
    // The part of increment (p, x] inside (ta, tb].
    const Time lo = std::max(p.stamp, ta), hi = std::min(x.stamp, tb);
    if (hi <= lo) continue;
    if (x.stamp - p.stamp > max_gap_) return std::nullopt;
    const double f = static_cast<double>(hi - lo) / static_cast<double>(x.stamp - p.stamp);
    var_rot += f * x.rotation_sigma_rad * x.rotation_sigma_rad;
    var_pos += f * x.position_sigma_m * x.position_sigma_m;
  }
  if (!(var_rot > 0 && var_pos > 0)) return std::nullopt;
  const Pose3 d = Xa->inverse() * *Xb;
  OdometryLink l;
  l.d.dR = Eigen::Quaterniond(d.linear());
  l.d.dp = d.translation();
  l.d.duration_s = to_seconds(tb - ta);
  l.d.distance_m = d.translation().norm();
  l.pose_sigma = std::make_pair(std::sqrt(var_rot), std::sqrt(var_pos));
  return l;
}

const std::optional<OdometryLink>& OdometryChain::link(int ea, int eb, Time ta, Time tb) {
  auto it = link_cache.find({ea, eb});
  if (it != link_cache.end()) return it->second;
  std::optional<OdometryLink> l;
  if (pose && !dr && to_seconds(tb - ta) <= max_link_s) {
    l = pose->link(ta, tb);
  } else if (dr && to_seconds(tb - ta) <= max_link_s) {
    const int k = seg_of(ta + (tb - ta) / 2);
    if (auto d = dr->integrate(ta, tb, b_lin[static_cast<std::size_t>(k)])) {
      l = OdometryLink{*d, k, b_lin[static_cast<std::size_t>(k)], std::nullopt};
    }
  }
  return link_cache.emplace(std::make_pair(ea, eb), std::move(l)).first->second;
}

Pose3 OdometryChain::link_pose(const OdometryLink& l) const {
  const Eigen::Vector3d db = bias_of(l.seg) - l.b0;
  return make_pose((l.d.dR * exp_q(l.d.J_R * db)).toRotationMatrix(), l.d.dp + l.d.J_p * db);
}

void OdometryChain::relinearize() {
  for (int k = 0; k < nseg; ++k) b_lin[static_cast<std::size_t>(k)] = bias_of(k);
  link_cache.clear();
}

OdometryChain make_odometry_chain(const SurveyRecording& rec, const MapBuilderParams::Odometry& OP, bool use_odometry,
                                  MapBuildReport* report) {
  OdometryChain oc;
  oc.max_link_s = OP.max_link_s;
  std::optional<DeadReckoner>& dr = oc.dr;
  if (use_odometry && OP.enabled && !rec.dvl.empty()) {
    dr.emplace(rec.imu, rec.dvl, OP.dvl_max_gap_s);
    if (!dr->usable()) dr.reset();
  }
  if (!dr && use_odometry && OP.enabled && !rec.rig_odometry.empty()) {
    oc.pose.emplace(rec.rig_odometry, OP.pose_max_gap_s);
    if (!oc.pose->usable()) oc.pose.reset();
  }
  if (dr) {
    oc.seg_t0 = rec.imu.front().stamp;
    oc.total_s = std::max(to_seconds(rec.imu.back().stamp - oc.seg_t0), 1e-3);
    if (OP.bias_segment_s > 0 && OP.gyro_bias_random_walk > 0) {
      oc.nseg = std::max(1, static_cast<int>(std::ceil(oc.total_s / OP.bias_segment_s - 1e-9)));
    }
    oc.seg_len_s = oc.total_s / oc.nseg;
  }
  const int nseg = oc.nseg;
  const double total_s = oc.total_s, seg_len_s = oc.seg_len_s;
  oc.bias.assign(static_cast<std::size_t>(nseg), std::array<double, 3>{0, 0, 0});
  oc.b_lin.assign(static_cast<std::size_t>(nseg), Eigen::Vector3d::Zero());
  if (dr) {
    const auto spans = dr->stationary_spans(OP.stationary_max_speed_m_s, OP.stationary_min_s, OP.stationary_trim_s,
                                            OP.gyro_noise_density, rec.dvl);
    for (const auto& sp : spans) {
      // The estimate's white noise, plus how far the bias wanders from the span: over the whole
      // survey with one constant bias, within its segment with piecewise-constant ones.
      const double wander_var = std::pow(OP.gyro_bias_random_walk, 2) * (nseg == 1 ? total_s : seg_len_s / 3.0);
      oc.bias_priors.push_back(BiasPrior{oc.seg_of(sp.t0 + (sp.t1 - sp.t0) / 2), sp.mean_gyro,
                                         std::sqrt(std::pow(OP.gyro_noise_density, 2) / sp.length_s() + wander_var)});
    }
    report->stationary_spans = static_cast<int>(spans.size());
    report->gyro_bias_from_stationary_start = !spans.empty();
    // A weak prior anchors the chain of segments when no span does (and costs nothing when one does).
    oc.bias_priors.push_back(BiasPrior{0, spans.empty() ? Eigen::Vector3d::Zero() : spans.front().mean_gyro,
                                       OP.gyro_bias_sigma_rad_s});
    // Linearisation point and initial value: the nearest span's estimate.
    for (int k = 0; k < nseg; ++k) {
      const Time mid = oc.seg_t0 + from_seconds((k + 0.5) * seg_len_s);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& sp : spans) {
        const double d = std::abs(to_seconds(sp.t0 + (sp.t1 - sp.t0) / 2 - mid));
        if (d < best) best = d, oc.b_lin[static_cast<std::size_t>(k)] = sp.mean_gyro;
      }
      for (int i = 0; i < 3; ++i) {
        oc.bias[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] = oc.b_lin[static_cast<std::size_t>(k)][i];
      }
    }
  }
  return oc;
}

}  // namespace netpen::mapping::internal
