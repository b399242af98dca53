#include "netpen/mission/fault_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "netpen/planning/mission.hpp"

namespace netpen::mission {
namespace {

constexpr double kHoldS = 2.0;           // the error must stay below the threshold this long
constexpr double kReactionTailS = 10.0;  // FSM transitions counted up to end_s + this
constexpr double kMinThresholdM = 0.02;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

nlohmann::json nullable(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

FaultReport::FaultReport(const sim::FaultSchedule& schedule, const sim::WorldSpec& world)
    : schedule_(schedule), world_(world) {}

void FaultReport::on_control(const ControlEvent& e) {
  if (const auto& tr = e.step.mission.transition) {
    transitions_.push_back({to_seconds(tr->stamp), planning::to_string(tr->from), planning::to_string(tr->to), tr->reason});
  }
  if (schedule_.empty()) return;
  Sample s;
  s.t_s = to_seconds(e.step.stamp);
  const NavState& nav = e.step.nav;
  if (nav.valid && nav.p_WB_m.allFinite()) {
    s.pos_err_m = (nav.p_WB_m - e.truth.p_WB_m).norm();
    s.net_err_m = std::abs(sim::distance_to_net_m(world_, nav.p_WB_m) - e.net_distance_m);
  } else {
    s.pos_err_m = s.net_err_m = std::nan("");
  }
  for (const sim::Contact& c : sim::detect_contacts(world_, e.truth.X_WB())) {
    s.net_contact = s.net_contact || c.surface == sim::ContactSurface::kNet;
  }
  samples_.push_back(s);
}

void FaultReport::on_event(Time t, const std::string& text) { events_.push_back({{"t_s", to_seconds(t)}, {"what", text}}); }

double FaultReport::recovery_time_s(const std::vector<Sample>& samples, double ref_s, double threshold_m, double hold_s) {
  bool have = false;
  double since = 0.0;
  for (const Sample& s : samples) {
    if (s.t_s < ref_s) continue;
    if (!(s.pos_err_m < threshold_m)) {  // NaN (no estimate) is not recovered
      have = false;
      continue;
    }
    if (!have) {
      have = true;
      since = s.t_s;
    }
    if (s.t_s - since >= hold_s) return since - ref_s;
  }
  return -1.0;
}

void FaultReport::summarize(nlohmann::json& out) const {
  out["events"] = events_;
  nlohmann::json rows = nlohmann::json::array();
  const auto& faults = schedule_.faults();
  double first_start = std::numeric_limits<double>::infinity();
  for (const auto& f : faults) first_start = std::min(first_start, f.start_s);
  std::vector<double> pre;
  for (const Sample& s : samples_) {
    if (s.t_s < first_start && std::isfinite(s.pos_err_m)) pre.push_back(s.pos_err_m);
  }
  const double p99 = percentile(pre, 0.99);
  const double threshold = std::isfinite(p99) ? std::max(kMinThresholdM, 2.0 * p99) : kMinThresholdM;
  const std::string outcome = out.value("fsm_final_state", std::string());
  // An Abort caused by a non-finite estimate is a crash, not a failsafe.
  bool crashed = false;
  if (outcome == "Abort") {
    for (const Tr& t : transitions_) {
      if (t.to == "Abort") crashed = t.reason.find("invalid") != std::string::npos || t.reason.find("non-finite") != std::string::npos;
    }
  }
  for (const auto& f : faults) {
    nlohmann::json r;
    r["name"] = sim::fault_name(f.kind);
    r["spec"] = f.spec;
    r["start_s"] = f.start_s;
    r["end_s"] = f.permanent() ? nlohmann::json(nullptr) : nlohmann::json(f.end_s());
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [k, v] : f.params) {
      if (k == "thruster" || k == "tag") {
        params[k] = static_cast<int>(v);
      } else {
        params[k] = v;
      }
    }
    r["params"] = params;
    const double reaction_end = f.permanent() ? std::numeric_limits<double>::infinity() : f.end_s() + kReactionTailS;
    nlohmann::json reaction = nlohmann::json::array();
    for (const Tr& t : transitions_) {
      if (t.t_s >= f.start_s && t.t_s <= reaction_end) {
        reaction.push_back({{"t_s", t.t_s}, {"from", t.from}, {"to", t.to}, {"reason", t.reason}});
      }
    }
    r["fsm_reaction"] = reaction;
    const double ref = f.permanent() ? f.start_s : f.end_s();
    const double rec = recovery_time_s(samples_, ref, threshold, kHoldS);
    // A permanent fault goes on acting after the error first settles: its peak is over the rest of the run.
    const double peak_end = rec >= 0.0 && !f.permanent() ? ref + rec : std::numeric_limits<double>::infinity();
    double peak_pos = std::nan(""), peak_net = std::nan("");
    bool contact = false;
    for (const Sample& s : samples_) {
      if (s.t_s < f.start_s) continue;
      contact = contact || s.net_contact;
      if (s.t_s > peak_end) continue;
      if (std::isfinite(s.pos_err_m)) peak_pos = std::isnan(peak_pos) ? s.pos_err_m : std::max(peak_pos, s.pos_err_m);
      if (std::isfinite(s.net_err_m)) peak_net = std::isnan(peak_net) ? s.net_err_m : std::max(peak_net, s.net_err_m);
    }
    r["peak_position_error_m"] = nullable(peak_pos);
    r["peak_net_distance_error_m"] = nullable(peak_net);
    r["recovered_s"] = rec >= 0.0 ? nlohmann::json(rec) : nlohmann::json(nullptr);
    r["recovery_threshold_m"] = threshold;
    r["survived"] = !contact && !crashed;
    rows.push_back(r);
  }
  out["faults"] = rows;
}

}  // namespace netpen::mission
