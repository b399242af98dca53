#pragma once
// The keyframe selector of the map builder.
//
// Contract: walks the epochs in order and marks epochs[e].keyframe. An epoch is a keyframe if it is
// the first; or sees a tag, or a pair of tags together, that no earlier keyframe saw; or comes more
// than max_interval_s after the last keyframe; or shares no (tag, camera) with the last keyframe;
// or, through the first such common tag, the camera moved by more than min_translation_m or
// min_rotation_deg since the last keyframe (X_CkCe = X_CT(kf) * X_CT(e)^-1, best IPPE
// candidates). Reads only obs[i].ro.id / camera / cand.X_CT[0] and the epochs' stamps and
// obs lists.
#include <vector>

#include "netpen/mapping/internal/map_graph.hpp"

namespace netpen::mapping::internal {

struct KeyframeRule {
  double min_translation_m = 0.0;
  double min_rotation_deg = 0.0;
  double max_interval_s = 0.0;
};

void select_keyframes(const KeyframeRule& rule, const std::vector<Obs>& obs, std::vector<Epoch>* epochs);

}  // namespace netpen::mapping::internal
