#include "netpen/campaign/aggregate.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "netpen/campaign/stats.hpp"

namespace netpen::campaign {
namespace {

using nlohmann::json;

std::optional<double> number_at(const json& j, const std::vector<std::string>& path) {
  const json* p = &j;
  for (const auto& k : path) {
    if (!p->is_object() || !p->contains(k)) return std::nullopt;
    p = &(*p)[k];
  }
  if (!p->is_number()) return std::nullopt;
  const double v = p->get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

std::string string_at(const json& j, const std::string& key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

json maybe(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::optional<int> parse_exit_code(const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  try {
    std::size_t used = 0;
    const int v = std::stoi(*text, &used);
    for (std::size_t i = used; i < text->size(); ++i) {
      if (!std::isspace(static_cast<unsigned char>((*text)[i]))) return std::nullopt;
    }
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void add_fault_row(std::vector<FaultAggregate>& faults, const json& row) {
  if (!row.is_object()) return;
  const std::string name = string_at(row, "name");
  const std::string spec = string_at(row, "spec").empty() ? name : string_at(row, "spec");
  auto it = std::find_if(faults.begin(), faults.end(), [&](const FaultAggregate& f) { return f.spec == spec; });
  if (it == faults.end()) {
    faults.push_back({});
    it = faults.end() - 1;
    it->name = name;
    it->spec = spec;
  }
  FaultAggregate& f = *it;
  ++f.rows;
  if (row.contains("survived") && row["survived"].is_boolean()) {
    ++f.survived_known;
    if (row["survived"].get<bool>()) ++f.survived;
  }
  if (auto v = number_at(row, {"peak_position_error_m"})) f.peak_position_error_m.push_back(*v);
  if (auto v = number_at(row, {"peak_net_distance_error_m"})) f.peak_net_distance_error_m.push_back(*v);
  if (row.contains("recovered_s")) {
    if (auto v = number_at(row, {"recovered_s"})) f.recovered_s.push_back(*v);
    else if (row["recovered_s"].is_null()) ++f.not_recovered;
  }
  if (row.contains("fsm_reaction") && row["fsm_reaction"].is_array()) {
    for (const auto& t : row["fsm_reaction"]) {
      const std::string from = string_at(t, "from"), to = string_at(t, "to");
      if (!from.empty() || !to.empty()) ++f.fsm_reactions[from + "->" + to];
    }
  }
}

void add_done_run(SetAggregate& s, const json& sum) {
  ++s.done;
  std::string outcome = string_at(sum, "outcome");
  if (outcome.empty()) outcome = string_at(sum, "fsm_final_state");
  if (outcome.empty()) outcome = "(unknown)";
  ++s.final_states[outcome];
  if (sum.contains("contacts") && sum["contacts"].contains("by_surface") && sum["contacts"]["by_surface"].is_object()) {
    for (const auto& [surface, steps] : sum["contacts"]["by_surface"].items()) {
      if (steps.is_number_integer()) s.contact_steps_by_surface[surface] += steps.get<long long>();
    }
  }
  if (auto net = number_at(sum, {"contacts", "by_surface", "net"}); net && *net > 0) {
    ++s.net_contact_runs;
    s.net_contact_steps += static_cast<long long>(*net);
  }
  if (auto d = number_at(sum, {"min_net_distance_m"}); d && *d >= 0.0) s.min_net_distance_m.push_back(*d);
  // A run with no scored steps reports its MAE as 0: that is no figure, so it is left out.
  const auto samples = number_at(sum, {"errors", "samples"});
  for (const auto& m : kErrorMetrics) {
    if (m.rfind("mae_", 0) == 0 && samples && *samples <= 0) continue;
    if (auto v = number_at(sum, {m})) s.metrics[m].push_back(*v);
  }
  if (auto v = number_at(sum, {"sim_time_s"})) s.metrics["sim_time_s"].push_back(*v);
  if (auto v = number_at(sum, {"timing", "wall_time_s"})) s.metrics["wall_time_s"].push_back(*v);
  if (sum.contains("faults") && sum["faults"].is_array()) {
    for (const auto& row : sum["faults"]) add_fault_row(s.faults, row);
  }
}

json quantile_json(const std::vector<double>& v, const std::vector<std::string>& keys) {
  const Quantiles q = quantiles(v);
  json j;
  j["n"] = q.n;
  for (const auto& k : keys) {
    const double x = k == "min" ? q.min : k == "p5" ? q.p5 : k == "p50" || k == "median" ? q.p50 : k == "p95" ? q.p95
                   : k == "p99" ? q.p99 : q.max;
    j[k] = maybe(x);
  }
  return j;
}

std::string fmt(double v, const char* f = "%.4f") {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string set_label(const SetAggregate& s) {
  return s.set.fault_spec ? s.set.name + " (`" + *s.set.fault_spec + "`)" : s.set.name;
}

int count_state(const SetAggregate& s, const std::string& state) {
  const auto it = s.final_states.find(state);
  return it == s.final_states.end() ? 0 : it->second;
}

}  // namespace

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::kDone: return "done";
    case RunStatus::kFailed: return "failed";
    case RunStatus::kTimeout: return "timeout";
    case RunStatus::kInterrupted: return "interrupted";
    case RunStatus::kMissing: return "missing";
  }
  return "?";
}

std::optional<json> finished_summary(const std::string& text, std::string* why) {
  const auto no = [&](const std::string& reason) -> std::optional<json> {
    if (why) *why = reason;
    return std::nullopt;
  };
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return no("summary.json does not parse (half-written?)");
  if (!j.is_object()) return no("summary.json is not a JSON object");
  if (!j.contains("sim_time_s") || !j["sim_time_s"].is_number()) return no("summary.json has no sim_time_s");
  if (j.contains("interrupted") && j["interrupted"].is_boolean() && j["interrupted"].get<bool>()) {
    return no("summary.json is marked interrupted");
  }
  return j;
}

RunRecord classify_run(const Job& job, const RunFacts& facts) {
  RunRecord r;
  r.job = job;
  r.log_tail = facts.log_tail;
  r.exit_code = parse_exit_code(facts.exit_code_text);
  if (facts.exit_code_text && !r.exit_code) {
    r.status = RunStatus::kFailed;
    r.problem = "unreadable exit_code file";
    return r;
  }
  if (r.exit_code && *r.exit_code == 124) {
    r.status = RunStatus::kTimeout;
    r.problem = "killed at the run timeout";
    return r;
  }
  std::string why;
  if (facts.summary_text) {
    if (auto s = finished_summary(*facts.summary_text, &why)) {
      r.status = RunStatus::kDone;
      r.summary = std::move(*s);
      return r;
    }
  } else {
    why = "no summary.json";
  }
  const bool interrupted_summary = why == "summary.json is marked interrupted";
  if ((r.exit_code && *r.exit_code == 130) || interrupted_summary) {
    r.status = RunStatus::kInterrupted;
    r.problem = interrupted_summary ? why : "exit code 130 (stopped by a signal)";
    return r;
  }
  if (r.exit_code || facts.summary_text) {
    r.status = RunStatus::kFailed;
    r.problem = r.exit_code ? "exit code " + std::to_string(*r.exit_code) + ", " + why : why;
    return r;
  }
  r.status = RunStatus::kMissing;
  r.problem = facts.folder_exists ? "no exit code and no summary (running, or its campaign was killed)" : "not run";
  return r;
}

CampaignAggregate aggregate(const CampaignConfig& config, const std::vector<RunRecord>& records) {
  CampaignAggregate a;
  a.config = config;
  for (const RunSet& set : make_sets(config)) {
    SetAggregate s;
    s.set = set;
    for (const RunRecord& r : records) {
      if (r.job.set != set.name) continue;
      ++s.runs;
      switch (r.status) {
        case RunStatus::kDone: add_done_run(s, r.summary); continue;
        case RunStatus::kFailed: ++s.failed; break;
        case RunStatus::kTimeout: ++s.timeout; break;
        case RunStatus::kInterrupted: ++s.interrupted; break;
        case RunStatus::kMissing: ++s.missing; break;
      }
      s.problems.push_back(r);
    }
    std::sort(s.problems.begin(), s.problems.end(),
              [](const RunRecord& x, const RunRecord& y) { return x.job.seed < y.job.seed; });
    a.sets.push_back(std::move(s));
  }
  return a;
}

json to_json(const CampaignAggregate& a) {
  json j;
  j["scenario"] = a.config.scenario;
  j["seeds"] = a.config.seeds;
  j["seed_start"] = a.config.seed_start;
  j["duration_s"] = a.config.duration_s ? json(*a.config.duration_s) : json(nullptr);
  j["controller"] = a.config.controller;
  j["map"] = a.config.map;
  j["percentiles"] =
      "linear interpolation between order statistics (Hyndman & Fan type 7; R's default, numpy's 'linear')";
  j["sets"] = json::array();
  for (const SetAggregate& s : a.sets) {
    json js;
    js["name"] = s.set.name;
    js["fault"] = s.set.fault_spec ? json(*s.set.fault_spec) : json(nullptr);
    js["runs"] = s.runs;
    int other = s.done;
    for (const char* k : {"Done", "Hold", "Abort"}) other -= count_state(s, k);
    js["outcomes"] = {{"Done", count_state(s, "Done")}, {"Hold", count_state(s, "Hold")},
                      {"Abort", count_state(s, "Abort")}, {"other", other},
                      {"failed", s.failed}, {"timeout", s.timeout},
                      {"interrupted", s.interrupted}, {"missing", s.missing}};
    js["final_states"] = s.final_states;
    js["net_contacts"] = {{"runs_with_any", s.net_contact_runs}, {"steps", s.net_contact_steps}};
    js["contact_steps_by_surface"] = s.contact_steps_by_surface;
    js["min_net_distance_m"] = quantile_json(s.min_net_distance_m, {"min", "p5", "median"});
    json errors = json::object();
    for (const auto& m : kErrorMetrics) {
      const auto it = s.metrics.find(m);
      errors[m] = quantile_json(it == s.metrics.end() ? std::vector<double>{} : it->second, {"p50", "p95", "p99", "max"});
    }
    js["errors"] = errors;
    for (const char* m : {"sim_time_s", "wall_time_s"}) {
      const auto it = s.metrics.find(m);
      js[m] = quantile_json(it == s.metrics.end() ? std::vector<double>{} : it->second, {"min", "p50", "max"});
    }
    js["faults"] = json::array();
    for (const FaultAggregate& f : s.faults) {
      json jf;
      jf["name"] = f.name;
      jf["spec"] = f.spec;
      jf["runs"] = f.rows;
      jf["survived"] = f.survived;
      jf["survived_fraction"] = f.survived_known ? json(static_cast<double>(f.survived) / f.survived_known) : json(nullptr);
      jf["peak_position_error_m"] = quantile_json(f.peak_position_error_m, {"p50", "p95", "max"});
      jf["peak_net_distance_error_m"] = quantile_json(f.peak_net_distance_error_m, {"p50", "p95", "max"});
      json rec = quantile_json(f.recovered_s, {"p50", "p95", "max"});
      rec["recovered"] = f.recovered_s.size();
      rec["not_recovered"] = f.not_recovered;
      jf["recovered_s"] = rec;
      jf["fsm_reactions"] = f.fsm_reactions;
      js["faults"].push_back(jf);
    }
    js["problems"] = json::array();
    for (const RunRecord& r : s.problems) {
      js["problems"].push_back({{"seed", r.job.seed}, {"dir", r.job.rel_dir.string()}, {"status", to_string(r.status)},
                                {"exit_code", r.exit_code ? json(*r.exit_code) : json(nullptr)},
                                {"problem", r.problem}, {"log_tail", r.log_tail}});
    }
    j["sets"].push_back(js);
  }
  return j;
}

std::string to_markdown(const CampaignAggregate& a) {
  std::ostringstream md;
  md << "# Campaign: " << a.config.scenario << ", " << a.config.seeds << " seeds from " << a.config.seed_start;
  if (a.config.duration_s) md << ", " << fmt(*a.config.duration_s, "%g") << " s";
  md << "\n\nPercentiles: linear interpolation between order statistics (Hyndman & Fan type 7). "
        "Error figures are per-run values (one per finished run), their spread over the runs.\n\n";
  md << "## Outcomes\n\n"
     << "| set | runs | Done | Hold | Abort | other | failed | timeout | interrupted | missing | runs with net contact "
        "| net contact steps | min net distance min / p5 / median (m) |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const SetAggregate& s : a.sets) {
    const int other = s.done - count_state(s, "Done") - count_state(s, "Hold") - count_state(s, "Abort");
    const Quantiles d = quantiles(s.min_net_distance_m);
    md << "| " << set_label(s) << " | " << s.runs << " | " << count_state(s, "Done") << " | " << count_state(s, "Hold")
       << " | " << count_state(s, "Abort") << " | " << other << " | " << s.failed << " | " << s.timeout << " | "
       << s.interrupted << " | " << s.missing << " | " << s.net_contact_runs << " | " << s.net_contact_steps << " | "
       << fmt(d.min, "%.3f") << " / " << fmt(d.p5, "%.3f") << " / " << fmt(d.p50, "%.3f") << " |\n";
  }
  md << "\n## Errors (over runs)\n\n"
     << "| set | figure | runs | p50 | p95 | p99 | max |\n|---|---|---:|---:|---:|---:|---:|\n";
  for (const SetAggregate& s : a.sets) {
    for (const auto& m : kErrorMetrics) {
      const auto it = s.metrics.find(m);
      const Quantiles q = quantiles(it == s.metrics.end() ? std::vector<double>{} : it->second);
      md << "| " << s.set.name << " | `" << m << "` | " << q.n << " | " << fmt(q.p50, "%.5f") << " | " << fmt(q.p95, "%.5f")
         << " | " << fmt(q.p99, "%.5f") << " | " << fmt(q.max, "%.5f") << " |\n";
    }
  }
  bool any_fault = false;
  for (const SetAggregate& s : a.sets) any_fault = any_fault || !s.faults.empty();
  if (any_fault) {
    md << "\n## Faults\n\n"
       << "| set | fault | runs | survived | peak position error p50 / p95 / max (m) | recovered | recovery p50 / p95 / "
          "max (s) | FSM reactions (transitions over all runs) |\n|---|---|---:|---:|---|---:|---|---|\n";
    for (const SetAggregate& s : a.sets) {
      for (const FaultAggregate& f : s.faults) {
        const Quantiles pe = quantiles(f.peak_position_error_m);
        const Quantiles rt = quantiles(f.recovered_s);
        std::string reactions;
        for (const auto& [kind, n] : f.fsm_reactions) reactions += (reactions.empty() ? "" : ", ") + kind + " " + std::to_string(n);
        md << "| " << s.set.name << " | `" << f.spec << "` | " << f.rows << " | " << f.survived << "/" << f.survived_known
           << " | " << fmt(pe.p50) << " / " << fmt(pe.p95) << " / " << fmt(pe.max) << " | " << f.recovered_s.size() << "/"
           << f.recovered_s.size() + static_cast<std::size_t>(f.not_recovered) << " | " << fmt(rt.p50, "%.2f") << " / "
           << fmt(rt.p95, "%.2f") << " / " << fmt(rt.max, "%.2f") << " | " << (reactions.empty() ? "none" : reactions)
           << " |\n";
      }
    }
  }
  bool any_problem = false;
  for (const SetAggregate& s : a.sets) any_problem = any_problem || !s.problems.empty();
  if (any_problem) {
    md << "\n## Runs not done\n\n";
    for (const SetAggregate& s : a.sets) {
      for (const RunRecord& r : s.problems) {
        md << "- `" << r.job.rel_dir.string() << "`: " << to_string(r.status);
        if (r.exit_code) md << ", exit code " << *r.exit_code;
        md << " (" << r.problem << ")\n";
        if (!r.log_tail.empty()) {
          md << "\n  ```\n";
          std::istringstream lines(r.log_tail);
          for (std::string line; std::getline(lines, line);) md << "  " << line << "\n";
          md << "  ```\n\n";
        }
      }
    }
  }
  return md.str();
}

}  // namespace netpen::campaign
