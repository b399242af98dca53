#include "netpen/campaign/plots.hpp"

#include <algorithm>
#include <cmath>

#include "netpen/campaign/stats.hpp"

namespace netpen::campaign {
namespace {

std::string gp_label(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '_' || c == '@' || c == '^' || c == '{' || c == '}') out += "\\\\";  // no enhanced-text markup
    out += c;
  }
  return out;
}

// A series title: io::render_plot quotes it (escaping '\\'), so one backslash reaches gnuplot's
// enhanced-text parser and keeps '_' or '@' literal.
std::string series_title(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '@' || c == '^' || c == '{' || c == '}') out += '\\';
    out += c;
  }
  return out;
}

std::string xtics(const std::vector<std::string>& labels) {
  std::string s = "set xtics rotate by -20 (";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    s += (i ? ", " : "") + std::string("\"") + gp_label(labels[i]) + "\" " + std::to_string(i);
  }
  return s + ")";
}

}  // namespace

std::vector<CampaignFigure> campaign_figures(const CampaignAggregate& a) {
  std::vector<CampaignFigure> figs;

  CampaignFigure errors{"errors", {}};
  const std::vector<std::pair<std::string, std::string>> labels{{"mae_x_m", "MAE x, net-normal (m)"},
                                                               {"mae_z_m", "MAE z, depth (m)"},
                                                               {"mae_yaw_rad", "MAE yaw (rad)"},
                                                               {"localization_rmse_m", "localization RMSE (m)"}};
  for (const auto& [key, label] : labels) {
    io::Plot p;
    p.title = "per-run " + label + ": empirical CDF over runs";
    p.xlabel = label;
    p.ylabel = "fraction of runs";
    p.extra_commands = {"set yrange [0:1.05]", "set key bottom right"};
    for (const SetAggregate& s : a.sets) {
      io::PlotSeries ser;
      ser.title = series_title(s.set.name);
      ser.style = "steps lw 2";
      const auto it = s.metrics.find(key);
      if (it != s.metrics.end()) {
        const auto pts = ecdf(it->second);
        if (!pts.empty()) ser.rows.push_back({pts.front().first, 0.0});
        for (const auto& [x, f] : pts) ser.rows.push_back({x, f});
      }
      p.series.push_back(ser);
    }
    errors.panels.push_back(p);
  }
  figs.push_back(errors);

  io::Plot dist;
  dist.title = "minimum true distance to the net per run";
  dist.xlabel = "min net distance (m)";
  dist.ylabel = "runs";
  dist.extra_commands = {"set key top left", "set yrange [0:*]"};
  double lo = INFINITY, hi = -INFINITY;
  for (const SetAggregate& s : a.sets) {
    for (double v : s.min_net_distance_m) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (std::isfinite(lo)) {
    if (hi - lo < 1e-3) lo -= 0.005, hi += 0.005;
    for (const SetAggregate& s : a.sets) {
      io::PlotSeries ser;
      ser.title = series_title(s.set.name);
      ser.style = "histeps lw 2";
      for (const auto& [x, n] : histogram(s.min_net_distance_m, lo, hi, 20)) ser.rows.push_back({x, static_cast<double>(n)});
      dist.series.push_back(ser);
    }
  }
  figs.push_back({"min_net_distance", {dist}});

  io::Plot out;
  out.title = "outcomes per set";
  out.ylabel = "runs";
  out.width_px = std::max(1000, 160 * static_cast<int>(a.sets.size()));
  const std::vector<std::string> kinds{"Done", "Hold", "Abort", "other", "failed", "timeout", "interrupted"};
  const double w = 0.8 / static_cast<double>(kinds.size());
  std::vector<std::string> names;
  for (const SetAggregate& s : a.sets) names.push_back(s.set.name);
  out.extra_commands = {"set style fill solid 0.8 border -1", "set boxwidth " + std::to_string(w * 0.95),
                        "set yrange [0:*]", "set xrange [-0.6:" + std::to_string(a.sets.size() - 0.4) + "]",
                        "set key outside right", xtics(names)};
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    io::PlotSeries ser;
    ser.title = kinds[k];
    ser.style = "boxes";
    for (std::size_t i = 0; i < a.sets.size(); ++i) {
      const SetAggregate& s = a.sets[i];
      auto state = [&](const std::string& n) {
        const auto it = s.final_states.find(n);
        return it == s.final_states.end() ? 0 : it->second;
      };
      const int n = kinds[k] == "other"     ? s.done - state("Done") - state("Hold") - state("Abort")
                    : kinds[k] == "failed"  ? s.failed
                    : kinds[k] == "timeout" ? s.timeout
                    : kinds[k] == "interrupted" ? s.interrupted
                                                : state(kinds[k]);
      if (n > 0) ser.rows.push_back({static_cast<double>(i) + (static_cast<double>(k) - 3.0) * w, static_cast<double>(n)});
    }
    out.series.push_back(ser);
  }
  figs.push_back({"outcomes", {out}});

  std::vector<std::string> rows;
  io::PlotSeries rec{"recovered runs", "points pt 7 ps 1.2", {}, "1:2"};
  for (const SetAggregate& s : a.sets) {
    for (const FaultAggregate& f : s.faults) {
      const double x = static_cast<double>(rows.size());
      rows.push_back(f.spec + " (" + std::to_string(f.not_recovered) + " not recovered)");
      for (double t : f.recovered_s) rec.rows.push_back({x, t});
    }
  }
  if (!rows.empty()) {
    io::Plot p;
    p.title = "time to recover after each fault (s after its end; permanent faults: after its start)";
    p.ylabel = "recovery time (s)";
    p.width_px = std::max(1000, 200 * static_cast<int>(rows.size()));
    p.extra_commands = {"set yrange [0:*]", "set xrange [-0.6:" + std::to_string(rows.size() - 0.4) + "]",
                        xtics(rows), "set bmargin 8"};
    p.series.push_back(rec);
    figs.push_back({"recovery", {p}});
  }
  return figs;
}

}  // namespace netpen::campaign
