// netpen ekf-study: the EKF's closed-loop acceptance figures (issue #5), in one command.
//   accuracy   the scenario as it is: fused position RMSE against the localizer's per-frame RMSE,
//              and the body-velocity RMSE of the 200 Hz output fed to the controller;
//   latency    camera latency 0 ms against 150 ms (capture to delivery), same seeds otherwise;
//   dropout    every detection removed for 5 s, with and without the DVL, over N seeds: the
//              position error curve, the error after 5 s, and the average position NEES against
//              the two-sided 95 % chi-square bounds (3 N dof).
// Every run uses the same tag map (given, reused from OUT/map.yaml, or surveyed and built first)
// and the estimated state in the loop; truth is read only for the errors. Writes OUT/study.json
// and PNG plots, prints a table.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "commands.hpp"
#include "netpen/estimation/consistency.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/plot.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/sil_runner.hpp"
#include "run_support.hpp"
#include "signals.hpp"

namespace netpen::app {
namespace {

constexpr double kDropoutLength_s = 5.0;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

struct StudyOptions {
  std::string scenario;
  std::string map;
  std::string out;
  int seeds = 20;
  int accuracy_seeds = 3;
  double duration_s = 28.0;
  double dropout_start_s = 15.0;
  double settle_s = 5.0;
  bool no_plots = false;
};

struct Variant {
  std::string name;
  double latency_s = -1.0;  // capture to delivery; < 0: the scenario's
  bool dvl = false;
  bool dropout = false;
};

// Figures of one run, from its summary and its 200 Hz samples.
struct RunFigures {
  double fused_rmse_m = kNan;        // after settle_s
  double vel_rmse_m_s = kNan;        // after settle_s
  double summary_fused_rmse_m = kNan;
  double summary_frame_rmse_m = kNan;
  double summary_vel_rmse_m_s = kNan;
  std::int64_t ekf_resets = 0;
  std::vector<mission::LogSample> samples;
};

double sq(double x) { return x * x; }

bool finite_sample(const mission::LogSample& s) { return s.pos_err_W_m.allFinite() && s.vel_err_B_m_s.allFinite(); }

RunFigures figures_of(const mission::RunResult& r, double settle_s) {
  RunFigures f;
  double se_p = 0.0, se_v = 0.0;
  long n = 0;
  for (const auto& s : r.samples) {
    if (s.t_s < settle_s || !finite_sample(s)) continue;
    se_p += s.pos_err_W_m.squaredNorm();
    se_v += s.vel_err_B_m_s.squaredNorm();
    ++n;
  }
  if (n > 0) {
    f.fused_rmse_m = std::sqrt(se_p / static_cast<double>(n));
    f.vel_rmse_m_s = std::sqrt(se_v / static_cast<double>(n));
  }
  const auto& j = r.summary;
  f.summary_fused_rmse_m = j.value("localization_rmse_m", kNan);
  f.summary_frame_rmse_m = j.value("localizer_frame_rmse_m", kNan);
  f.summary_vel_rmse_m_s = j.value("localization_velocity_rmse_m_s", kNan);
  if (j.contains("ekf")) f.ekf_resets = j["ekf"].value("resets", std::int64_t{0});
  f.samples = r.samples;
  return f;
}

mission::Scenario variant_scenario(const mission::Scenario& base, const Variant& v, double dropout_start_s) {
  mission::Scenario sc = base;
  if (v.latency_s >= 0.0) {
    sc.sim.camera_sim.latency_s = v.latency_s;
    sc.sim.camera_sim.processing_delay_s = 0.0;
  }
  sc.sim.sensors.dvl.enabled = v.dvl;
  sc.evaluation.detection_dropouts_s.clear();
  if (v.dropout) sc.evaluation.detection_dropouts_s.push_back({dropout_start_s, kDropoutLength_s});
  return sc;
}

// The sample closest to t (samples are at the control rate, in time order).
const mission::LogSample* sample_at(const std::vector<mission::LogSample>& v, double t) {
  const mission::LogSample* best = nullptr;
  for (const auto& s : v) {
    if (best == nullptr || std::abs(s.t_s - t) < std::abs(best->t_s - t)) best = &s;
  }
  return best;
}

double nees_position(const mission::LogSample& s) {
  if (!finite_sample(s) || !s.pos_cov_W_m2.allFinite()) return kNan;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(s.pos_cov_W_m2);
  if (ldlt.info() != Eigen::Success) return kNan;
  return s.pos_err_W_m.dot(ldlt.solve(s.pos_err_W_m));
}

double mean_of(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  return v.empty() ? kNan : m / static_cast<double>(v.size());
}

double max_of(const std::vector<double>& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (double x : v) m = std::max(m, x);
  return v.empty() ? kNan : m;
}

// Dropout analysis of one variant over its seeds.
struct DropoutFigures {
  std::vector<double> curve_t, curve_rms_m, curve_sigma_m;  // RMS error over seeds; sqrt(mean trace P)
  std::vector<double> nees_t, nees_mean;                    // average NEES over seeds
  std::vector<double> err_end_m;                            // per seed, at dropout start + 5 s
  std::vector<double> probe_t, probe_nees;
  double fraction_in_bounds = kNan;
  int seeds = 0;
};

DropoutFigures analyse_dropout(const std::vector<RunFigures>& runs, double start_s, const estimation::NeesBounds& b) {
  DropoutFigures d;
  d.seeds = static_cast<int>(runs.size());
  if (runs.empty()) return d;
  // Common time base: the first run's samples from 2 s before the dropout to 3 s after it.
  for (const auto& s : runs.front().samples) {
    if (s.t_s < start_s - 2.0 || s.t_s > start_s + kDropoutLength_s + 3.0) continue;
    double se = 0.0, tr = 0.0, nees = 0.0;
    int n = 0, n_nees = 0;
    for (const auto& r : runs) {
      const mission::LogSample* x = sample_at(r.samples, s.t_s);
      if (x == nullptr || std::abs(x->t_s - s.t_s) > 1e-6 || !finite_sample(*x)) continue;
      se += x->pos_err_W_m.squaredNorm();
      tr += x->pos_cov_W_m2.trace();
      ++n;
      const double e = nees_position(*x);
      if (std::isfinite(e)) {
        nees += e;
        ++n_nees;
      }
    }
    if (n == 0) continue;
    d.curve_t.push_back(s.t_s - start_s);
    d.curve_rms_m.push_back(std::sqrt(se / n));
    d.curve_sigma_m.push_back(std::sqrt(tr / n));
    if (n_nees == static_cast<int>(runs.size())) {
      d.nees_t.push_back(s.t_s - start_s);
      d.nees_mean.push_back(nees / n_nees);
    }
  }
  for (const auto& r : runs) {
    const mission::LogSample* x = sample_at(r.samples, start_s + kDropoutLength_s);
    d.err_end_m.push_back(x != nullptr && finite_sample(*x) ? x->pos_err_W_m.norm() : kNan);
  }
  long in = 0, total = 0;
  for (std::size_t k = 0; k < d.nees_t.size(); ++k) {
    if (d.nees_t[k] < 0.0 || d.nees_t[k] > kDropoutLength_s) continue;
    ++total;
    if (d.nees_mean[k] >= b.lower && d.nees_mean[k] <= b.upper) ++in;
  }
  if (total > 0) d.fraction_in_bounds = static_cast<double>(in) / static_cast<double>(total);
  for (double pt : {-1.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0}) {
    double best = kNan, best_dt = 1e9;
    for (std::size_t k = 0; k < d.nees_t.size(); ++k) {
      if (std::abs(d.nees_t[k] - pt) < best_dt) {
        best_dt = std::abs(d.nees_t[k] - pt);
        best = d.nees_mean[k];
      }
    }
    d.probe_t.push_back(pt);
    d.probe_nees.push_back(best);
  }
  return d;
}

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json array_of(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(number_or_null(x));
  return a;
}

io::PlotSeries series(const std::string& title, const std::vector<double>& x, const std::vector<double>& y,
                      const std::string& style) {
  io::PlotSeries s;
  s.title = title;
  s.style = style;
  for (std::size_t k = 0; k < x.size() && k < y.size(); ++k) {
    if (std::isfinite(y[k])) s.rows.push_back({x[k], y[k]});
  }
  return s;
}

void write_plots(const std::filesystem::path& out, const DropoutFigures& with, const DropoutFigures& without,
                 const estimation::NeesBounds& b, const std::vector<RunFigures>& lat0,
                 const std::vector<RunFigures>& lat150) {
  std::string err;
  io::Plot p;
  p.title = "5 s detection dropout: position error (RMS over " + std::to_string(with.seeds) + " seeds)";
  p.xlabel = "time since the dropout started (s)";
  p.ylabel = "position error (m)";
  p.extra_commands = {"set key top left", "set grid", "set logscale y",
                      "set arrow from 0, graph 0 to 0, graph 1 nohead dt 2",
                      "set arrow from 5, graph 0 to 5, graph 1 nohead dt 2"};
  p.series.push_back(series("IMU + depth (no DVL): error", without.curve_t, without.curve_rms_m, "lines lw 2 lc rgb '#c0392b'"));
  p.series.push_back(series("no DVL: EKF sigma (sqrt tr P)", without.curve_t, without.curve_sigma_m, "lines dt 2 lc rgb '#c0392b'"));
  p.series.push_back(series("IMU + depth + DVL: error", with.curve_t, with.curve_rms_m, "lines lw 2 lc rgb '#2471a3'"));
  p.series.push_back(series("DVL: EKF sigma (sqrt tr P)", with.curve_t, with.curve_sigma_m, "lines dt 2 lc rgb '#2471a3'"));
  if (!io::render_plot(p, out / "ekf_dropout.png", &err)) std::fprintf(stderr, "plot: %s\n", err.c_str());

  io::Plot q;
  q.title = "Average position NEES over " + std::to_string(with.seeds) + " seeds, 95 % chi-square bounds (" +
            std::to_string(static_cast<int>(b.dof)) + " dof)";
  q.xlabel = "time since the dropout started (s)";
  q.ylabel = "average NEES (3 dof)";
  q.extra_commands = {"set key top left", "set grid", "set logscale y"};
  q.series.push_back(series("no DVL", without.nees_t, without.nees_mean, "lines lw 2 lc rgb '#c0392b'"));
  q.series.push_back(series("DVL", with.nees_t, with.nees_mean, "lines lw 2 lc rgb '#2471a3'"));
  const std::vector<double> tb{with.nees_t.empty() ? -2.0 : with.nees_t.front(),
                               with.nees_t.empty() ? 8.0 : with.nees_t.back()};
  q.series.push_back(series("95 % bounds", tb, {b.lower, b.lower}, "lines dt 2 lc rgb 'black'"));
  q.series.push_back(series("", tb, {b.upper, b.upper}, "lines dt 2 lc rgb 'black'"));
  if (!io::render_plot(q, out / "ekf_dropout_nees.png", &err)) std::fprintf(stderr, "plot: %s\n", err.c_str());

  if (!lat0.empty() && !lat150.empty()) {
    io::Plot l;
    l.title = "Fused position error, camera latency 0 vs 150 ms (seed " + std::to_string(1) + ")";
    l.xlabel = "time (s)";
    l.ylabel = "position error (m)";
    l.extra_commands = {"set key top right", "set grid"};
    std::vector<double> t0, e0, t1, e1;
    for (const auto& s : lat0.front().samples) {
      if (finite_sample(s)) t0.push_back(s.t_s), e0.push_back(s.pos_err_W_m.norm());
    }
    for (const auto& s : lat150.front().samples) {
      if (finite_sample(s)) t1.push_back(s.t_s), e1.push_back(s.pos_err_W_m.norm());
    }
    l.series.push_back(series("0 ms", t0, e0, "lines lc rgb '#2471a3'"));
    l.series.push_back(series("150 ms", t1, e1, "lines lc rgb '#c0392b'"));
    if (!io::render_plot(l, out / "ekf_latency.png", &err)) std::fprintf(stderr, "plot: %s\n", err.c_str());
  }
}

nlohmann::json runs_json(const std::vector<RunFigures>& runs, const std::vector<std::uint64_t>& seeds) {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const RunFigures& f = runs[k];
    a.push_back({{"seed", seeds[k]},
                 {"fused_rmse_m", number_or_null(f.fused_rmse_m)},
                 {"velocity_rmse_m_s", number_or_null(f.vel_rmse_m_s)},
                 {"summary_localization_rmse_m", number_or_null(f.summary_fused_rmse_m)},
                 {"summary_localizer_frame_rmse_m", number_or_null(f.summary_frame_rmse_m)},
                 {"summary_localization_velocity_rmse_m_s", number_or_null(f.summary_vel_rmse_m_s)},
                 {"ekf_resets", f.ekf_resets}});
  }
  return a;
}

// RMS over runs of a per-run RMSE (the pooled RMSE when the runs have equal length).
double pooled(const std::vector<RunFigures>& runs, double RunFigures::*field) {
  double s = 0.0;
  int n = 0;
  for (const auto& r : runs) {
    if (std::isfinite(r.*field)) s += sq(r.*field), ++n;
  }
  return n ? std::sqrt(s / n) : kNan;
}

void run_study(const StudyOptions& o) {
  const mission::Scenario base = mission::load_scenario(o.scenario);
  if (o.dropout_start_s + kDropoutLength_s + 1.0 > o.duration_s) {
    throw CommandError("--duration must extend at least 1 s past the dropout (start " +
                       std::to_string(o.dropout_start_s) + " s + 5 s)");
  }
  const std::filesystem::path out =
      o.out.empty() ? std::filesystem::path("results") / ("ekf-study-" + base.name) : std::filesystem::path(o.out);
  std::filesystem::create_directories(out);
  std::string map_arg = o.map;
  if (map_arg.empty() && !base.map_path && std::filesystem::exists(out / "map.yaml")) {
    map_arg = (out / "map.yaml").string();
    std::fprintf(stderr, "reusing the tag map %s\n", map_arg.c_str());
  }
  const mapping::TagMap map = obtain_map(base, map_arg, out, std::nullopt);
  const auto* stop = install_interrupt_handler();

  const double scenario_latency_s = base.sim.camera_sim.latency_s + base.sim.camera_sim.processing_delay_s;
  const Variant nominal{"accuracy", -1.0, base.sim.sensors.dvl.enabled, false};
  const Variant lat0{"latency_0ms", 0.0, base.sim.sensors.dvl.enabled, false};
  const Variant lat150{"latency_150ms", 0.150, base.sim.sensors.dvl.enabled, false};
  const Variant drop_dvl{"dropout_dvl", -1.0, true, true};
  const Variant drop_nodvl{"dropout_no_dvl", -1.0, false, true};
  struct Job {
    const Variant* v;
    std::uint64_t seed;
  };
  std::vector<Job> jobs;
  for (const Variant* v : {&nominal, &lat0, &lat150}) {
    for (int s = 1; s <= o.accuracy_seeds; ++s) jobs.push_back({v, static_cast<std::uint64_t>(s)});
  }
  for (int s = 1; s <= o.seeds; ++s) {
    jobs.push_back({&drop_nodvl, static_cast<std::uint64_t>(s)});
    jobs.push_back({&drop_dvl, static_cast<std::uint64_t>(s)});
  }

  std::map<std::string, std::vector<RunFigures>> results;
  std::map<std::string, std::vector<std::uint64_t>> seeds_of;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    const Job& j = jobs[k];
    mission::RunOptions ro;
    ro.seed = j.seed;
    ro.duration_s = o.duration_s;
    ro.show_progress = false;
    ro.write_plots = false;
    ro.stop_requested = stop;
    const mission::Scenario sc = variant_scenario(base, *j.v, o.dropout_start_s);
    const mission::RunResult r = mission::run_mission(sc, map, ro);
    if (r.interrupted) throw CommandError("interrupted", 130);
    RunFigures f = figures_of(r, o.settle_s);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[%zu/%zu] %-15s seed %2llu: fused RMSE %.4f m, velocity RMSE %.4f m/s, frame RMSE %.4f m  (%.0f s elapsed)\n",
                k + 1, jobs.size(), j.v->name.c_str(), static_cast<unsigned long long>(j.seed), f.fused_rmse_m,
                f.vel_rmse_m_s, f.summary_frame_rmse_m, wall);
    results[j.v->name].push_back(std::move(f));
    seeds_of[j.v->name].push_back(j.seed);
  }

  const estimation::NeesBounds bounds = estimation::average_nees_bounds(3, o.seeds, 0.95);
  const DropoutFigures with = analyse_dropout(results[drop_dvl.name], o.dropout_start_s, bounds);
  const DropoutFigures without = analyse_dropout(results[drop_nodvl.name], o.dropout_start_s, bounds);
  const auto& acc = results[nominal.name];
  const auto& l0 = results[lat0.name];
  const auto& l150 = results[lat150.name];
  const double acc_fused = pooled(acc, &RunFigures::fused_rmse_m);
  const double acc_frame = pooled(acc, &RunFigures::summary_frame_rmse_m);
  const double acc_sfused = pooled(acc, &RunFigures::summary_fused_rmse_m);
  const double acc_vel = pooled(acc, &RunFigures::vel_rmse_m_s);
  const double l0_rmse = pooled(l0, &RunFigures::fused_rmse_m), l150_rmse = pooled(l150, &RunFigures::fused_rmse_m);
  const double rise = l150_rmse / l0_rmse - 1.0;
  std::int64_t resets = 0;
  for (const auto& [name, runs] : results) {
    for (const auto& r : runs) resets += r.ekf_resets;
  }

  nlohmann::json j;
  j["scenario"] = base.name;
  j["duration_s"] = o.duration_s;
  j["settle_s"] = o.settle_s;
  j["scenario_camera_latency_s"] = scenario_latency_s;
  j["scenario_dvl_enabled"] = base.sim.sensors.dvl.enabled;
  j["output_rate_hz"] = base.onboard.stack.control_hz;
  j["ekf_resets_total"] = resets;
  j["accuracy"] = {{"seeds", o.accuracy_seeds},
                   {"fused_rmse_m", number_or_null(acc_fused)},
                   {"fused_rmse_whole_run_m", number_or_null(acc_sfused)},
                   {"localizer_frame_rmse_m", number_or_null(acc_frame)},
                   {"velocity_rmse_m_s", number_or_null(acc_vel)},
                   {"fused_no_worse_than_frames", acc_sfused <= acc_frame},
                   {"velocity_below_1cm_s", acc_vel < 0.01},
                   {"runs", runs_json(acc, seeds_of[nominal.name])}};
  j["latency"] = {{"seeds", o.accuracy_seeds},
                  {"rmse_0ms_m", number_or_null(l0_rmse)},
                  {"rmse_150ms_m", number_or_null(l150_rmse)},
                  {"velocity_rmse_0ms_m_s", number_or_null(pooled(l0, &RunFigures::vel_rmse_m_s))},
                  {"velocity_rmse_150ms_m_s", number_or_null(pooled(l150, &RunFigures::vel_rmse_m_s))},
                  {"rise_fraction", number_or_null(rise)},
                  {"within_10_percent", rise <= 0.10},
                  {"runs_0ms", runs_json(l0, seeds_of[lat0.name])},
                  {"runs_150ms", runs_json(l150, seeds_of[lat150.name])}};
  auto dropout_json = [&](const DropoutFigures& d, const std::vector<RunFigures>& runs, const std::string& name) {
    return nlohmann::json{{"seeds", d.seeds},
                          {"error_after_5s_mean_m", number_or_null(mean_of(d.err_end_m))},
                          {"error_after_5s_max_m", number_or_null(max_of(d.err_end_m))},
                          {"error_after_5s_per_seed_m", array_of(d.err_end_m)},
                          {"nees_probe_t_s", array_of(d.probe_t)},
                          {"nees_probe_mean", array_of(d.probe_nees)},
                          {"nees_fraction_of_window_in_bounds", number_or_null(d.fraction_in_bounds)},
                          {"curve_t_s", array_of(d.curve_t)},
                          {"curve_rms_error_m", array_of(d.curve_rms_m)},
                          {"curve_sigma_m", array_of(d.curve_sigma_m)},
                          {"runs", runs_json(runs, seeds_of[name])}};
  };
  j["dropout"] = {{"start_s", o.dropout_start_s},
                  {"length_s", kDropoutLength_s},
                  {"nees_dim", 3},
                  {"nees_dof", bounds.dof},
                  {"nees_bounds_95", {bounds.lower, bounds.upper}},
                  {"with_dvl", dropout_json(with, results[drop_dvl.name], drop_dvl.name)},
                  {"without_dvl", dropout_json(without, results[drop_nodvl.name], drop_nodvl.name)}};
  io::write_file_atomic(out / "study.json", j.dump(2) + "\n");
  if (!o.no_plots) write_plots(out, with, without, bounds, l0, l150);

  std::printf("\nEKF study, %s, %.0f s runs (metrics after %.0f s), estimate output at %.0f Hz\n", base.name.c_str(),
              o.duration_s, o.settle_s, base.onboard.stack.control_hz);
  std::printf("  %-52s %10s\n", "figure", "value");
  std::printf("  %-52s %8.4f m\n", "fused position RMSE (scenario, after settling)", acc_fused);
  std::printf("  %-52s %8.4f m\n", "fused position RMSE (whole run, summary.json)", acc_sfused);
  std::printf("  %-52s %8.4f m\n", "localizer per-frame RMSE (whole run)", acc_frame);
  std::printf("  %-52s %8.4f m/s\n", "body-velocity RMSE", acc_vel);
  std::printf("  %-52s %8.4f / %.4f m  (%+.1f %%)\n", "position RMSE, latency 0 / 150 ms", l0_rmse, l150_rmse,
              100.0 * rise);
  std::printf("  %-52s %8.4f m (max %.4f)\n", "dropout: error after 5 s, DVL (mean over seeds)", mean_of(with.err_end_m),
              max_of(with.err_end_m));
  std::printf("  %-52s %8.4f m (max %.4f)\n", "dropout: error after 5 s, no DVL", mean_of(without.err_end_m),
              max_of(without.err_end_m));
  std::printf("  average position NEES over %d seeds, 95 %% bounds [%.3f, %.3f] (chi-square, %d dof):\n", o.seeds,
              bounds.lower, bounds.upper, static_cast<int>(bounds.dof));
  std::printf("    t - start (s):");
  for (double t : with.probe_t) std::printf(" %7.1f", t);
  std::printf("\n    DVL:          ");
  for (double v : with.probe_nees) std::printf(" %7.2f", v);
  std::printf("   in bounds %.0f %% of the window\n    no DVL:       ", 100.0 * with.fraction_in_bounds);
  for (double v : without.probe_nees) std::printf(" %7.2f", v);
  std::printf("   in bounds %.0f %% of the window\n", 100.0 * without.fraction_in_bounds);
  std::printf("  EKF resets over all runs: %lld\n", static_cast<long long>(resets));
  std::printf("outputs: %s/{study.json,ekf_dropout.png,ekf_dropout_nees.png,ekf_latency.png}\n", out.c_str());
}

}  // namespace

void register_ekf_study(CLI::App& app) {
  auto o = std::make_shared<StudyOptions>();
  CLI::App* sub = app.add_subcommand(
      "ekf-study", "EKF acceptance in closed loop: accuracy, 150 ms latency, 5 s dropout with/without DVL, NEES.");
  sub->add_option("--scenario", o->scenario, "scenario name (config/scenarios/NAME.yaml) or file")->required();
  sub->add_option("--out", o->out, "output folder (default: results/ekf-study-SCENARIO)");
  sub->add_option("--map", o->map, "tag map from `netpen map` (default: OUT/map.yaml if present, else survey + map)");
  sub->add_option("--seeds", o->seeds, "seeds of the dropout runs, each with and without the DVL (default 20)")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--accuracy-seeds", o->accuracy_seeds, "seeds of the accuracy and latency runs (default 3)")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--duration", o->duration_s, "simulated seconds per run (default 28)")->check(kFinite)->check(CLI::PositiveNumber);
  sub->add_option("--dropout-start", o->dropout_start_s, "start of the 5 s detection dropout in s (default 15)")->check(kFinite)
      ->check(CLI::PositiveNumber);
  sub->add_option("--settle", o->settle_s, "RMSEs from samples after this time in s (default 5)")->check(kFinite)
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-plots", o->no_plots, "skip the PNG plots");
  sub->callback([o] { run_study(*o); });
}

}  // namespace netpen::app
