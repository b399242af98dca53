// netpen plan --scenario NAME|FILE --out DIR: the inspection plan of a scenario without flying it.
// Writes DIR/path.csv (the offset loop), DIR/reference.csv (the reference the FSM would follow with
// perfect tracking and localization) and DIR/plan.png (top view: net, tags, offset path, launch).
// Column meanings and kind codes are documented in docs/planning.md.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "netpen/core/angles.hpp"
#include "netpen/io/csv.hpp"
#include "netpen/io/plot.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/planning/geofence.hpp"
#include "netpen/planning/mission_params.hpp"
#include "netpen/planning/net_boundary.hpp"
#include "netpen/planning/offset_path.hpp"
#include "netpen/planning/trajectory.hpp"

namespace netpen::app {
namespace {

// Bound on reference.csv (about 0.4 GB): 55 h of plan at the default 10 Hz.
constexpr double kMaxReferenceRows = 2e6;

struct PlanOptions {
  std::string scenario;
  std::string out;
  double rate_hz = 10.0;
  std::vector<double> launch;  // x, y, z, yaw; empty = the scenario's initial_state
};

void write_path_csv(const std::filesystem::path& file, const planning::NetBoundary& net,
                    const planning::OffsetPath& path) {
  io::CsvWriter csv(file, {"s_m", "x_m", "y_m", "yaw_rad", "primitive", "kind", "net_edge", "net_distance_m"});
  const double step = std::max(0.01, path.length_m() / 20000.0);
  double s0 = 0.0;
  for (std::size_t i = 0; i < path.primitives.size(); ++i) {
    const auto& p = path.primitives[i];
    const double L = p.length_m();
    const int n = std::max(1, static_cast<int>(std::ceil(L / step)));
    const bool last = i + 1 == path.primitives.size();
    for (int k = 0; k <= n; ++k) {
      if (k == n && !last) break;  // the next primitive starts here
      const double s = L * k / n;
      const Eigen::Vector2d q = p.point_at(s);
      const Eigen::Vector2d nn = p.net_normal_at(s);
      const int edge = p.net_edge >= 0 ? net.source_edge(static_cast<std::size_t>(p.net_edge)) : -1;
      csv.write_row({s0 + s, q.x(), q.y(), std::atan2(nn.y(), nn.x()), static_cast<double>(i),
                     p.kind == planning::PathPrimitive::Kind::kLine ? 0.0 : 1.0, static_cast<double>(edge),
                     net.signed_distance_m(q)});
    }
    s0 += L;
  }
}

void write_reference_csv(const std::filesystem::path& file, const planning::Trajectory& traj, double rate_hz) {
  io::CsvWriter csv(file, {"t_s", "x_m", "y_m", "z_m", "yaw_rad", "vx_m_s", "vy_m_s", "vz_m_s", "yaw_rate_rad_s",
                           "ax_m_s2", "ay_m_s2", "az_m_s2", "yaw_accel_rad_s2", "segment", "kind", "layer", "lap",
                           "net_edge", "along_track_m", "net_normal_x", "net_normal_y", "cruising"});
  const double T = traj.duration_s();
  const long n = static_cast<long>(std::ceil(T * rate_hz));
  for (long i = 0; i <= n; ++i) {
    const double t = std::min(T, static_cast<double>(i) / rate_hz);
    const Reference r = traj.sample_at(t);
    const planning::SegmentInfo info = traj.info_at(t);
    std::vector<double> row{t};
    for (int k = 0; k < 4; ++k) row.push_back(r.eta_d[k]);
    for (int k = 0; k < 4; ++k) row.push_back(r.eta_dot_d[k]);
    for (int k = 0; k < 4; ++k) row.push_back(r.eta_ddot_d[k]);
    row.insert(row.end(), {static_cast<double>(info.index), static_cast<double>(info.kind),
                           static_cast<double>(info.layer), static_cast<double>(info.lap),
                           static_cast<double>(info.net_edge), info.along_track_m, info.net_normal_W.x(),
                           info.net_normal_W.y(), info.cruising ? 1.0 : 0.0});
    csv.write_row(row);
  }
}

// Top view with east to the right and north up (gnuplot x = NED y, gnuplot y = NED x).
bool write_plot(const std::filesystem::path& png, const mission::Scenario& sc, const planning::OffsetPath& path,
                const planning::Trajectory& traj, const Vector4d& launch, std::string* err) {
  io::Plot p;
  p.title = sc.name + ": inspection plan (stand-off " + std::to_string(path.standoff_m).substr(0, 5) + " m)";
  p.xlabel = "east y (m)";
  p.ylabel = "north x (m)";
  p.equal_axes = true;
  p.extra_commands = {"set key outside right top", "set grid"};
  if (sc.onboard.tank) {
    const auto& t = *sc.onboard.tank;
    io::PlotSeries tank{"tank walls", "lines lw 1 lc rgb '#999999'", {}, "2:1"};
    tank.rows = {{0, 0}, {t.length_m, 0}, {t.length_m, t.width_m}, {0, t.width_m}, {0, 0}};
    p.series.push_back(tank);
  }
  io::PlotSeries net{"net", "lines lw 2 lc rgb '#444444'", {}, "2:1"};
  for (const auto& v : sc.onboard.net.polygon_W_m) net.rows.push_back({v.x(), v.y()});
  if (!net.rows.empty()) net.rows.push_back(net.rows.front());
  p.series.push_back(net);
  io::PlotSeries off{"offset path", "lines lw 1.5 lc rgb '#1f77b4'", {}, "2:1"};
  for (const auto& q : path.sample(std::max(0.01, path.length_m() / 4000.0))) off.rows.push_back({q.x(), q.y()});
  p.series.push_back(off);
  // The planned reference (approach and return legs show as the thin line from the launch point).
  io::PlotSeries ref{"reference", "lines dt 2 lw 1 lc rgb '#2ca02c'", {}, "2:1"};
  const double T = traj.duration_s();
  for (double t = 0; t <= T; t += std::max(0.1, T / 20000.0)) {
    const Reference r = traj.sample_at(t);
    ref.rows.push_back({r.eta_d[0], r.eta_d[1]});
  }
  p.series.push_back(ref);
  // Facing arrows (body x, toward the net) at the start of every straight.
  io::PlotSeries face{"facing (body x)", "vectors head filled size screen 0.008,20 lc rgb '#ff7f0e'", {}, "2:1:4:3"};
  const double arrow = 0.15 * std::max(0.3, path.standoff_m);
  for (const auto& seg : traj.segments()) {
    if (seg.kind != planning::SegmentKind::kStraight || seg.layer > 0) continue;
    const Reference r = seg.sample(0.5 * (seg.t0_s + seg.t1_s()));
    face.rows.push_back({r.eta_d[0], r.eta_d[1], arrow * std::cos(r.eta_d[3]), arrow * std::sin(r.eta_d[3])});
  }
  if (!face.rows.empty()) p.series.push_back(face);
  io::PlotSeries net_tags{"net tags", "points pt 5 ps 0.8 lc rgb '#d62728'", {}, "2:1"};
  io::PlotSeries other_tags{"wall/floor tags", "points pt 4 ps 0.8 lc rgb '#9467bd'", {}, "2:1"};
  for (const auto& t : sc.sim.world.tags) {  // where the world has them (truth)
    const auto x = t.X_WT.translation();
    (t.mount == sim::TagMount::kNet ? net_tags : other_tags).rows.push_back({x.x(), x.y()});
  }
  if (!net_tags.rows.empty()) p.series.push_back(net_tags);
  if (!other_tags.rows.empty()) p.series.push_back(other_tags);
  p.series.push_back({"launch", "points pt 7 ps 1.5 lc rgb '#000000'", {{launch[0], launch[1]}}, "2:1"});
  return io::render_plot(p, png, err);
}

void run_plan(const PlanOptions& opt) {
  const mission::Scenario sc = mission::load_scenario(opt.scenario);
  planning::NetBoundary net = [&] {
    try {
      return planning::NetBoundary::from_net_spec(sc.onboard.net);
    } catch (const planning::PlanningError& e) {
      throw CommandError(sc.onboard.path.string() + ": net: " + e.what(), 2);
    }
  }();
  // The plan is the onboard stack's: the profile's design net and tank, the mission flown (the
  // scenario's `mission:`, else the profile's; the loader has already checked it against the net).
  const planning::MissionParams& params = sc.onboard.mission;

  Vector4d launch(sc.initial.p_W_m.x(), sc.initial.p_W_m.y(), sc.initial.p_W_m.z(), sc.initial.yaw_rad);
  if (!opt.launch.empty()) {
    if (opt.launch.size() != 4) throw CommandError("--launch takes x,y,z,yaw (4 numbers)", 2);
    launch = Vector4d(opt.launch[0], opt.launch[1], opt.launch[2], opt.launch[3]);
  }
  // A launch outside the geofence breaches it at t = 0: said before planning or writing anything (a
  // launch 1000 km away made a 10.9 GB reference.csv before the breach was reported).
  const planning::Geofence fence(net, params.geofence, sc.onboard.tank);
  if (const auto st = fence.check(launch.head<3>()); !st.ok) {
    throw CommandError(std::string(opt.launch.empty() ? sc.path.string() + ": initial_state" : "--launch") + " (" +
                           std::to_string(launch[0]) + ", " + std::to_string(launch[1]) + ", " +
                           std::to_string(launch[2]) + ") is outside the geofence: " + st.violation +
                           "; nothing written",
                       3);
  }
  planning::OffsetOptions oo;
  oo.reflex_join = params.reflex_join;
  const planning::OffsetPath path = planning::offset_inward(net, params.standoff_m, oo);
  const planning::Trajectory traj = planning::plan_inspection(net, path, params, launch, 0);
  const double rows = std::ceil(traj.duration_s() * opt.rate_hz) + 1.0;
  if (!(rows <= kMaxReferenceRows)) {
    throw CommandError("reference.csv would have " + std::to_string(static_cast<long long>(std::min(rows, 1e18))) +
                           " rows (a " + std::to_string(traj.duration_s()) + " s plan at " +
                           std::to_string(opt.rate_hz) + " Hz), more than the limit of " +
                           std::to_string(static_cast<long>(kMaxReferenceRows)) + "; lower --rate-hz; nothing written",
                       2);
  }
  const auto breach = planning::find_geofence_breach(traj, fence, 0.1);

  const std::filesystem::path out(opt.out);
  std::filesystem::create_directories(out);
  write_path_csv(out / "path.csv", net, path);
  write_reference_csv(out / "reference.csv", traj, opt.rate_hz);
  std::string err;
  const bool plotted = write_plot(out / "plan.png", sc, path, traj, launch, &err);

  std::map<std::string, int> kinds;
  for (const auto& s : traj.segments()) ++kinds[planning::to_string(s.kind)];
  int arcs = 0;
  for (const auto& p : path.primitives) arcs += p.kind == planning::PathPrimitive::Kind::kArc;
  std::printf("scenario      %s (%s)\n", sc.name.c_str(), sc.path.string().c_str());
  std::printf("net           %zu vertices, area %.3f m^2, perimeter %.3f m, inradius %.3f m\n", net.size(),
              net.area_m2(), net.perimeter_m(), net.inradius_m());
  std::printf("offset path   stand-off %.3f m, %zu primitives (%d arcs), length %.3f m\n", params.standoff_m,
              path.primitives.size(), arcs, path.length_m());
  std::printf("trajectory    %.1f s, %zu segments:", traj.duration_s(), traj.segments().size());
  for (const auto& [k, n] : kinds) std::printf(" %s %d", k.c_str(), n);
  std::printf("\n");
  std::printf("wrote         %s, %s%s\n", (out / "path.csv").string().c_str(), (out / "reference.csv").string().c_str(),
              plotted ? (", " + (out / "plan.png").string()).c_str() : "");
  if (!plotted) std::fprintf(stderr, "netpen plan: plot skipped: %s\n", err.c_str());
  if (breach) throw CommandError("the plan breaches the geofence (outputs written for inspection): " + *breach, 3);
}

}  // namespace

void register_plan(CLI::App& app) {
  auto opt = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "Inspection path and reference of a scenario (CSV + top-view PNG)");
  cmd->add_option("--scenario", opt->scenario, "scenario NAME (config/scenarios/NAME.yaml) or FILE")->required();
  cmd->add_option("--out", opt->out, "output directory")->required();
  cmd->add_option("--rate-hz", opt->rate_hz, "reference.csv sample rate")->check(kFinite)->check(CLI::Range(0.1, 1000.0));
  cmd->add_option("--launch", opt->launch, "launch pose x,y,z,yaw (NED m, rad); default: the scenario's initial_state")->check(kFinite)
      ->delimiter(',')
      ->expected(4);
  cmd->callback([opt] {
    try {
      run_plan(*opt);
    } catch (const planning::PlanningError& e) {
      throw CommandError(std::string("planning: ") + e.what(), 2);
    }
  });
}

}  // namespace netpen::app
