#pragma once
// Evaluation of the onboard inspection against the world's damage truth (sim side: never onboard;
// docs/inspection.md, "Evaluation against truth"). Each confirmed finding's believed (arc, depth)
// is turned into a point of the believed net in W and projected onto the WORLD's net (whose
// polygon may differ from the believed one); truth damage is matched to findings there.
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/core/net_frame.hpp"
#include "netpen/findings/finding_mapper.hpp"
#include "netpen/sim/net_damage.hpp"

namespace netpen::mission {

struct InspectionEvalParams {
  double match_radius_m = 0.3;        // a finding matches a truth damage within this + half its size
  // Size bins of the recall (upper edges, m): 2-3 cm, 5 cm, 10 cm, 50 cm and beyond.
  std::vector<double> size_bin_edges_m = {0.04, 0.075, 0.3};
};

struct DamageMatch {
  int damage_id = 0;
  NetDamageKind kind = NetDamageKind::kHole;
  double size_m = 0.0;
  double arc_m = 0.0;            // the damage's place on the world net
  double depth_m = 0.0;
  int finding_id = -1;           // -1: missed
  double arc_error_m = 0.0;      // finding - truth, along the world net
  double depth_error_m = 0.0;
};

struct InspectionEval {
  std::vector<DamageMatch> matches;  // one per truth damage
  int findings = 0;
  int false_findings = 0;           // confirmed findings matching no truth damage
  std::vector<int> false_finding_ids;
  double seen_area_m2 = 0.0;        // net area the coverage map calls seen (believed net)
  nlohmann::json to_json(const InspectionEvalParams& params, double band_seen_fraction) const;
};

// Greedy matching, nearest pairs first; kinds must be compatible (findings::kinds_compatible).
InspectionEval evaluate_inspection(const findings::FindingMapper& mapper, const NetFrame& world_net,
                                   const std::vector<sim::NetDamage>& truth, const InspectionEvalParams& params);

// Type-7 percentile (linear between order statistics); NaN for no values.
double percentile7(std::vector<double> values, double p);

}  // namespace netpen::mission
