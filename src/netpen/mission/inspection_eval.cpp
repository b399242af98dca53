#include "netpen/mission/inspection_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace netpen::mission {

double percentile7(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

InspectionEval evaluate_inspection(const findings::FindingMapper& mapper, const NetFrame& world_net,
                                   const std::vector<sim::NetDamage>& truth, const InspectionEvalParams& params) {
  InspectionEval ev;
  struct Placed {
    int id;
    NetDamageKind kind;
    double arc_m, depth_m;
  };
  std::vector<Placed> found;
  for (const findings::Finding& f : mapper.findings()) {
    if (!f.confirmed) continue;
    const NetPoint w = world_net.project(mapper.net().point_W_m(f.arc_m, f.depth_m));
    found.push_back({f.id, f.kind, w.arc_m, f.depth_m});
  }
  ev.findings = static_cast<int>(found.size());
  struct Pair {
    double d;
    std::size_t t, f;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < truth.size(); ++t) {
    const double radius = params.match_radius_m + 0.5 * truth[t].size_m;
    for (std::size_t k = 0; k < found.size(); ++k) {
      if (!findings::kinds_compatible(truth[t].kind, found[k].kind)) continue;
      const double da = world_net.arc_difference_m(found[k].arc_m, truth[t].arc_m);
      const double dz = found[k].depth_m - truth[t].depth_m;
      const double d = std::hypot(da, dz);
      if (d <= radius) pairs.push_back({d, t, k});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> truth_to(truth.size(), -1);
  std::vector<bool> used(found.size(), false);
  for (const Pair& p : pairs) {
    if (truth_to[p.t] >= 0 || used[p.f]) continue;
    truth_to[p.t] = static_cast<int>(p.f);
    used[p.f] = true;
  }
  for (std::size_t t = 0; t < truth.size(); ++t) {
    DamageMatch m;
    m.damage_id = truth[t].id;
    m.kind = truth[t].kind;
    m.size_m = truth[t].size_m;
    m.arc_m = truth[t].arc_m;
    m.depth_m = truth[t].depth_m;
    if (truth_to[t] >= 0) {
      const Placed& f = found[static_cast<std::size_t>(truth_to[t])];
      m.finding_id = f.id;
      m.arc_error_m = world_net.arc_difference_m(f.arc_m, truth[t].arc_m);
      m.depth_error_m = f.depth_m - truth[t].depth_m;
    }
    ev.matches.push_back(m);
  }
  for (std::size_t k = 0; k < found.size(); ++k)
    if (!used[k]) ev.false_finding_ids.push_back(found[k].id);
  ev.false_findings = static_cast<int>(ev.false_finding_ids.size());
  const findings::CoverageMap& cov = mapper.coverage();
  int seen = 0;
  for (int r = 0; r < cov.depth_cells(); ++r)
    for (int c = 0; c < cov.arc_cells(); ++c) seen += cov.seen(r, c) ? 1 : 0;
  ev.seen_area_m2 = seen * cov.cell_arc_m() * cov.cell_depth_m();
  return ev;
}

nlohmann::json InspectionEval::to_json(const InspectionEvalParams& params, double band_seen_fraction) const {
  using nlohmann::json;
  const auto& edges = params.size_bin_edges_m;
  auto bin_name = [&](std::size_t b) {
    auto cm = [](double m) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", std::round(m * 1000.0) / 10.0);
      return std::string(buf);
    };
    if (b == 0) return "lt_" + cm(edges[0]) + "cm";
    if (b == edges.size()) return "ge_" + cm(edges.back()) + "cm";
    return cm(edges[b - 1]) + "_" + cm(edges[b]) + "cm";
  };
  json recall = json::object();
  for (const NetDamageKind kind : {NetDamageKind::kHole, NetDamageKind::kTornTwine, NetDamageKind::kFouling}) {
    json by_size = json::object();
    int total = 0, hit = 0;
    for (std::size_t b = 0; b <= edges.size(); ++b) {
      int n = 0, k = 0;
      for (const DamageMatch& m : matches) {
        if (m.kind != kind) continue;
        std::size_t mb = 0;
        while (mb < edges.size() && m.size_m >= edges[mb]) ++mb;
        if (mb != b) continue;
        ++n;
        k += m.finding_id >= 0 ? 1 : 0;
      }
      total += n;
      hit += k;
      if (n > 0) by_size[bin_name(b)] = {{"truth", n}, {"found", k}, {"recall", static_cast<double>(k) / n}};
    }
    if (total > 0)
      recall[to_string(kind)] = {{"truth", total}, {"found", hit}, {"recall", static_cast<double>(hit) / total},
                                 {"by_size", by_size}};
  }
  std::vector<double> ea, ez;
  json list = json::array();
  for (const DamageMatch& m : matches) {
    if (m.finding_id >= 0) {
      ea.push_back(std::abs(m.arc_error_m));
      ez.push_back(std::abs(m.depth_error_m));
    }
    list.push_back({{"damage_id", m.damage_id},
                    {"kind", to_string(m.kind)},
                    {"size_m", m.size_m},
                    {"arc_m", m.arc_m},
                    {"depth_m", m.depth_m},
                    {"finding_id", m.finding_id >= 0 ? json(m.finding_id) : json(nullptr)},
                    {"arc_error_m", m.finding_id >= 0 ? json(m.arc_error_m) : json(nullptr)},
                    {"depth_error_m", m.finding_id >= 0 ? json(m.depth_error_m) : json(nullptr)}});
  }
  auto stats = [](const std::vector<double>& v) {
    if (v.empty()) return json(nullptr);
    return json{{"p50", percentile7(v, 0.5)}, {"p95", percentile7(v, 0.95)}, {"max", *std::max_element(v.begin(), v.end())},
                {"samples", v.size()}};
  };
  json j;
  j["truth_damage"] = matches.size();
  j["findings"] = findings;
  j["false_findings"] = false_findings;
  j["false_finding_ids"] = false_finding_ids;
  j["seen_area_m2"] = seen_area_m2;
  j["false_per_100m2_seen"] = seen_area_m2 > 0.0 ? json(100.0 * false_findings / seen_area_m2) : json(nullptr);
  j["recall"] = recall;
  j["position_error"] = {{"along_net_m", stats(ea)}, {"depth_m", stats(ez)}};
  j["band_seen_fraction"] = band_seen_fraction;
  j["match_radius_m"] = params.match_radius_m;
  j["matches"] = list;
  return j;
}

}  // namespace netpen::mission
