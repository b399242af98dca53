#include "netpen/mapping/internal/keyframes.hpp"

#include <algorithm>
#include <set>
#include <utility>

#include "netpen/core/angles.hpp"

namespace netpen::mapping::internal {

void select_keyframes(const KeyframeRule& rule, const std::vector<Obs>& obs, std::vector<Epoch>* epochs) {
  std::vector<Epoch>& E = *epochs;
  std::set<int> seen;
  std::set<std::pair<int, int>> pairs;
  int last = -1;
  for (std::size_t e = 0; e < E.size(); ++e) {
    Epoch& ep = E[e];
    std::vector<int> ids;
    for (int oi : ep.obs) ids.push_back(obs[static_cast<std::size_t>(oi)].ro.id);
    std::sort(ids.begin(), ids.end());
    bool kf = last < 0;
    for (int id : ids) kf = kf || !seen.count(id);
    for (std::size_t a = 0; a < ids.size() && !kf; ++a) {
      for (std::size_t b = a + 1; b < ids.size() && !kf; ++b) kf = !pairs.count({ids[a], ids[b]});
    }
    if (!kf && to_seconds(ep.stamp - E[static_cast<std::size_t>(last)].stamp) > rule.max_interval_s) kf = true;
    if (!kf) {
      // Motion through a tag seen by the same camera in both: X_CkCe = X_CT(kf) * X_CT(e)^-1.
      bool common = false;
      for (int oi : ep.obs) {
        const Obs& o = obs[static_cast<std::size_t>(oi)];
        for (int oj : E[static_cast<std::size_t>(last)].obs) {
          const Obs& k = obs[static_cast<std::size_t>(oj)];
          if (k.ro.id != o.ro.id || k.ro.camera != o.ro.camera) continue;
          common = true;
          const Pose3 d = k.ro.cand.X_CT[0] * o.ro.cand.X_CT[0].inverse();
          if (d.translation().norm() > rule.min_translation_m ||
              Eigen::AngleAxisd(d.linear()).angle() > deg_to_rad(rule.min_rotation_deg)) {
            kf = true;
          }
          break;
        }
        if (common) break;
      }
      if (!common) kf = true;
    }
    if (!kf) continue;
    ep.keyframe = true;
    last = static_cast<int>(e);
    for (std::size_t a = 0; a < ids.size(); ++a) {
      seen.insert(ids[a]);
      for (std::size_t b = a + 1; b < ids.size(); ++b) pairs.insert({ids[a], ids[b]});
    }
  }
}

}  // namespace netpen::mapping::internal
