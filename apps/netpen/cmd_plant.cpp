// netpen plant: the truth plant open loop from thruster commands, to check the model against logs.
//   netpen plant --vehicle FILE (--commands FILE.csv | --constant "c1,...,c6") --duration S --out DIR
// Commands are normalised [-1, 1] in ArduSub order M1..M6 ("-1,-1,1,1,0,0" is full forward surge).
// A commands CSV has a header with t_s and m1..m6; each row holds from its t_s until the next
// (zero-order hold; zero before the first row). Writes DIR/state.csv and DIR/summary.json.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/config_paths.hpp"
#include "netpen/io/csv.hpp"
#include "netpen/io/progress.hpp"
#include "netpen/model/vehicle_params.hpp"
#include "netpen/sim/plant.hpp"

namespace netpen::app {
namespace {

struct PlantOptions {
  std::string vehicle = "bluerov2";
  std::string commands_csv;
  std::vector<double> constant;
  double duration_s = 10.0;
  std::string out;
  double rate_hz = 1000.0;
  double log_rate_hz = 100.0;
  double initial_depth_m = 1.0;
  std::vector<double> current{0.0, 0.0, 0.0};
  bool no_thruster_lag = false;
};

struct CommandSchedule {
  std::vector<double> t_s;
  std::vector<ThrusterCommands> commands;
};

CommandSchedule read_commands(const std::filesystem::path& file) {
  io::CsvTable table;
  try {
    table = io::read_csv(file);
  } catch (const std::exception& e) {
    throw CommandError(std::string("commands CSV: ") + e.what(), 2);
  }
  const int ct = table.column("t_s");
  std::array<int, kThrusterCount> cm{};
  std::string missing = ct < 0 ? "t_s" : "";
  for (int i = 0; i < kThrusterCount; ++i) {
    cm[static_cast<std::size_t>(i)] = table.column("m" + std::to_string(i + 1));
    if (cm[static_cast<std::size_t>(i)] < 0) missing += (missing.empty() ? "" : ", ") + ("m" + std::to_string(i + 1));
  }
  if (!missing.empty()) {
    throw CommandError(file.string() + ":1: header lacks column(s) " + missing + " (expected t_s,m1,...,m6)", 2);
  }
  CommandSchedule s;
  std::vector<std::string> bad;
  double last_t = -1.0;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    const std::string where = file.string() + ":" + std::to_string(r + 2) + ": ";
    const double t = row[static_cast<std::size_t>(ct)];
    std::string why;
    if (!std::isfinite(t) || t < 0.0) why = "t_s must be finite and >= 0";
    else if (t <= last_t) why = "t_s must increase strictly";
    ThrusterCommands c{};
    for (int i = 0; i < kThrusterCount && why.empty(); ++i) {
      const double v = row[static_cast<std::size_t>(cm[static_cast<std::size_t>(i)])];
      if (!std::isfinite(v) || v < -1.0 || v > 1.0) {
        why = "m" + std::to_string(i + 1) + " must be in [-1, 1]";
      }
      c[static_cast<std::size_t>(i)] = v;
    }
    if (!why.empty()) {
      bad.push_back(where + why);
      continue;
    }
    last_t = t;
    s.t_s.push_back(t);
    s.commands.push_back(c);
  }
  if (!bad.empty()) {
    std::string msg = std::to_string(bad.size()) + " bad row(s) in the commands CSV:";
    for (std::size_t i = 0; i < bad.size() && i < 10; ++i) msg += "\n  " + bad[i];
    if (bad.size() > 10) msg += "\n  ...";
    throw CommandError(msg, 2);
  }
  if (s.t_s.empty()) throw CommandError(file.string() + ": no command rows", 2);
  return s;
}

void run_plant(const PlantOptions& o) {
  if (o.commands_csv.empty() == o.constant.empty()) {
    throw CommandError("give exactly one of --commands FILE.csv or --constant \"c1,...,c6\"", 2);
  }
  const std::filesystem::path vehicle_file = io::resolve_config(o.vehicle, "vehicles");
  const model::VehicleParams vehicle = model::load_vehicle_params(vehicle_file);

  CommandSchedule schedule;
  if (!o.constant.empty()) {
    if (o.constant.size() != static_cast<std::size_t>(kThrusterCount)) {
      throw CommandError("--constant needs 6 values (M1..M6), got " + std::to_string(o.constant.size()), 2);
    }
    ThrusterCommands c{};
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!std::isfinite(o.constant[i]) || std::abs(o.constant[i]) > 1.0) {
        throw CommandError("--constant: M" + std::to_string(i + 1) + " must be in [-1, 1]", 2);
      }
      c[i] = o.constant[i];
    }
    schedule.t_s = {0.0};
    schedule.commands = {c};
  } else {
    schedule = read_commands(o.commands_csv);
  }

  sim::PlantParams pp;
  pp.rate_hz = o.rate_hz;
  pp.thruster_dynamics = !o.no_thruster_lag;
  sim::TruthState x0;
  x0.p_WB_m.z() = o.initial_depth_m;
  sim::Plant plant = [&] {
    try {
      return sim::Plant(vehicle, pp, x0);
    } catch (const std::invalid_argument& e) {
      throw CommandError(vehicle_file.string() + ": " + e.what(), 2);
    }
  }();
  const Eigen::Vector3d current(o.current[0], o.current[1], o.current[2]);

  const std::filesystem::path out(o.out);
  std::filesystem::create_directories(out);
  const auto steps = static_cast<long long>(std::llround(o.duration_s * o.rate_hz));
  const long long log_every = std::max(1LL, static_cast<long long>(std::llround(o.rate_hz / o.log_rate_hz)));

  std::ostringstream csv;
  csv.precision(9);
  csv << "t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,u_m_s,v_m_s,w_m_s,p_rad_s,q_rad_s,r_rad_s";
  for (int i = 1; i <= kThrusterCount; ++i) csv << ",cmd_m" << i;
  for (int i = 1; i <= kThrusterCount; ++i) csv << ",thrust_m" << i << "_N";
  csv << ",power_W\n";
  std::size_t k = 0;
  ThrusterCommands active{};
  auto log_row = [&](const ThrusterCommands& c) {
    const auto& s = plant.state();
    const Eigen::Vector3d rpy = rpy_from_rotation(s.q_WB.toRotationMatrix());
    csv << to_seconds(s.stamp) << ',' << s.p_WB_m.x() << ',' << s.p_WB_m.y() << ',' << s.p_WB_m.z() << ',' << rpy.x()
        << ',' << rpy.y() << ',' << rpy.z() << ',' << s.v_B_m_s.x() << ',' << s.v_B_m_s.y() << ',' << s.v_B_m_s.z()
        << ',' << s.w_B_rad_s.x() << ',' << s.w_B_rad_s.y() << ',' << s.w_B_rad_s.z();
    for (double v : c) csv << ',' << v;
    for (double f : plant.thrust_N()) csv << ',' << f;
    csv << ',' << plant.electrical_power_W() << '\n';
  };

  io::ProgressBar bar("plant", o.duration_s);
  const auto wall0 = std::chrono::steady_clock::now();
  double energy_J = 0.0, max_power_W = 0.0;
  log_row(active);
  for (long long n = 0; n < steps; ++n) {
    const double t = to_seconds(plant.state().stamp);
    while (k < schedule.t_s.size() && schedule.t_s[k] <= t + 1e-12) active = schedule.commands[k++];
    plant.step(active, current, Vector6d::Zero(), plant.dt_s());
    const double p = plant.electrical_power_W();
    energy_J += p * plant.dt_s();
    max_power_W = std::max(max_power_W, p);
    if ((n + 1) % log_every == 0) log_row(active);
    if (n % 1000 == 0) bar.update(to_seconds(plant.state().stamp));
  }
  bar.finish();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  io::write_file_atomic(out / "state.csv", csv.str());

  const auto& s = plant.state();
  const Eigen::Vector3d rpy = rpy_from_rotation(s.q_WB.toRotationMatrix());
  nlohmann::json j;
  j["vehicle"] = vehicle.name;
  j["vehicle_file"] = vehicle_file.string();
  j["commands"] = o.commands_csv.empty() ? std::string("constant") : o.commands_csv;
  j["duration_s"] = to_seconds(s.stamp);
  j["rate_hz"] = o.rate_hz;
  j["steps"] = steps;
  j["thruster_lag"] = !o.no_thruster_lag;
  j["current_W_m_s"] = o.current;
  j["u_m_s"] = s.v_B_m_s.x();
  j["v_m_s"] = s.v_B_m_s.y();
  j["w_m_s"] = s.v_B_m_s.z();
  j["p_rad_s"] = s.w_B_rad_s.x();
  j["q_rad_s"] = s.w_B_rad_s.y();
  j["r_rad_s"] = s.w_B_rad_s.z();
  j["final_position_m"] = {s.p_WB_m.x(), s.p_WB_m.y(), s.p_WB_m.z()};
  j["final_rpy_rad"] = {rpy.x(), rpy.y(), rpy.z()};
  j["mean_power_W"] = s.stamp > 0 ? energy_J / to_seconds(s.stamp) : 0.0;
  j["max_power_W"] = max_power_W;
  j["energy_Wh"] = energy_J / 3600.0;
  j["rejected_commands"] = plant.rejected_commands();
  j["wall_time_s"] = wall_s;
  j["realtime_factor"] = wall_s > 0 ? to_seconds(s.stamp) / wall_s : 0.0;
  io::write_file_atomic(out / "summary.json", j.dump(2) + "\n");
  std::printf("plant %s, %.3f s at %.0f Hz: u %.4f v %.4f w %.4f m/s, r %.4f rad/s, mean power %.1f W\n",
              vehicle.name.c_str(), to_seconds(s.stamp), o.rate_hz, s.v_B_m_s.x(), s.v_B_m_s.y(), s.v_B_m_s.z(),
              s.w_B_rad_s.z(), j["mean_power_W"].get<double>());
  std::printf("wrote %s, %s\n", (out / "state.csv").string().c_str(), (out / "summary.json").string().c_str());
}

}  // namespace

void register_plant(CLI::App& app) {
  auto o = std::make_shared<PlantOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plant",
      "Simulate the 6-DoF plant open loop from normalised thruster commands (M1..M6, ArduSub order).\n"
      "Example: netpen plant --vehicle bluerov2 --constant \"-1,-1,1,1,0,0\" --duration 20 --out out/surge");
  cmd->add_option("--vehicle", o->vehicle, "vehicle NAME (config/vehicles/NAME.yaml) or FILE")->capture_default_str();
  auto* csv = cmd->add_option("--commands", o->commands_csv,
                              "CSV with header t_s,m1,...,m6 (zero-order hold, commands in [-1, 1])")
                  ->check(CLI::ExistingFile);
  auto* cst = cmd->add_option("--constant", o->constant, "six constant commands \"c1,...,c6\" in [-1, 1]")->check(kFinite)
                  ->delimiter(',')
                  ->expected(kThrusterCount);
  csv->excludes(cst);
  cst->excludes(csv);
  cmd->add_option("--duration", o->duration_s, "simulated time in s")->check(kFinite)->required()->check(CLI::Range(1e-3, 1e6));
  cmd->add_option("--out", o->out, "output directory (state.csv, summary.json)")->required();
  cmd->add_option("--rate-hz", o->rate_hz, "RK4 integration rate")->check(kFinite)->check(CLI::Range(10.0, 100000.0))->capture_default_str();
  cmd->add_option("--log-rate-hz", o->log_rate_hz, "state.csv row rate")->check(kFinite)->check(CLI::Range(0.1, 100000.0))->capture_default_str();
  cmd->add_option("--initial-depth", o->initial_depth_m, "start depth in m (NED z)")->check(kFinite)->capture_default_str();
  cmd->add_option("--current", o->current, "constant current \"vx,vy,vz\" in the world frame (NED, m/s)")->check(kFinite)
      ->delimiter(',')
      ->expected(3);
  cmd->add_flag("--no-thruster-lag", o->no_thruster_lag, "thrust follows the static T200 map instantly");
  cmd->callback([o] { run_plant(*o); });
}

}  // namespace netpen::app
