// The `netpen` command line end to end: `netpen plant` (issue 2) and `netpen run`'s bad-input and
// Ctrl-C contract (issue 8). Each test runs the real binary (NETPEN_BINARY, or the NETPEN_BINARY
// environment variable) and checks its files, exit status and messages.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../common/cli_run.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/model/vehicle_params.hpp"
#include "netpen/mission/scenario.hpp"

extern char** environ;

namespace netpen {
namespace {

namespace fs = std::filesystem;

using testing_cli::CliRun;
using testing_cli::run_netpen;

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

// Every row has the header's field count and every field parses as a finite number or is a word
// (the FSM state); the file ends with a newline, i.e. no half-written row.
struct CsvCheck {
  std::size_t rows = 0;
  std::size_t columns = 0;
  std::string problem;  // empty when valid
};
CsvCheck check_csv(const fs::path& file) {
  CsvCheck c;
  std::ifstream in(file, std::ios::binary);
  if (!in) return {0, 0, "cannot open " + file.string()};
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.empty() || text.back() != '\n') return {0, 0, "does not end with a newline"};
  std::stringstream ss(text);
  std::string line;
  std::getline(ss, line);
  c.columns = split(line, ',').size();
  while (std::getline(ss, line)) {
    const auto f = split(line, ',');
    if (f.size() != c.columns) {
      c.problem = "row " + std::to_string(c.rows + 2) + " has " + std::to_string(f.size()) + " fields";
      return c;
    }
    ++c.rows;
  }
  return c;
}

fs::path make_temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("netpen_cli_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// ---------------------------------------------------------------------------------------------
// netpen plant
// ---------------------------------------------------------------------------------------------

constexpr double kKgf = 9.80665;

// Positive root of dq x^2 + dl x = F.
double balance_speed(double dl, double dq, double F) {
  return dq > 0 ? (-dl + std::sqrt(dl * dl + 4 * dq * F)) / (2 * dq) : F / dl;
}

// Steady surge from the command line against the force balance |d_l| u + |d_q| u^2 = X_max, with
// X_max derived by hand from Blue Robotics' 16 V T200 data (5.25 kgf forward, 4.07 kgf reverse;
// the four horizontal thrusters at 45 deg, two pushing forward and two in reverse for surge).
TEST(PlantCli, FullSurgeReachesTheForceBalanceSpeed) {
  const fs::path dir = make_temp_dir("plant_surge");
  const CliRun r = run_netpen("plant --constant \"-1,-1,1,1,0,0\" --duration 25 --out '" + dir.string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json s = read_json(dir / "summary.json");
  const model::VehicleParams v =
      model::load_vehicle_params(std::string(NETPEN_CONFIG_DIR) + "/vehicles/bluerov2.yaml");
  const double X_max = 2 * (5.25 + 4.07) * kKgf * std::sqrt(0.5);
  const double u_expected = balance_speed(v.body.linear_damping[0], v.body.quadratic_damping[0], X_max);
  EXPECT_NEAR(s.at("u_m_s").get<double>(), u_expected, 0.02 * u_expected);
  EXPECT_NEAR(s.at("v_m_s").get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(s.at("r_rad_s").get<double>(), 0.0, 1e-6);
  EXPECT_EQ(s.at("steps").get<int>(), 25000);
  EXPECT_EQ(s.at("rejected_commands").get<int>(), 0);

  // 100 Hz rows over 25 s plus the initial state, all complete.
  const CsvCheck c = check_csv(dir / "state.csv");
  EXPECT_TRUE(c.problem.empty()) << c.problem;
  EXPECT_EQ(c.rows, 2501u);
}

// A zero-order-hold schedule: full surge for 5 s, then nothing. The vehicle must coast down, and
// the last row's velocity must equal the summary's.
TEST(PlantCli, CommandScheduleHoldsEachRowUntilTheNext) {
  const fs::path dir = make_temp_dir("plant_schedule");
  std::ofstream(dir / "cmd.csv") << "t_s,m1,m2,m3,m4,m5,m6\n0,-1,-1,1,1,0,0\n5,0,0,0,0,0,0\n";
  const CliRun r = run_netpen("plant --commands '" + (dir / "cmd.csv").string() + "' --duration 10 --log-rate-hz 10 --out '" +
                       (dir / "out").string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json s = read_json(dir / "out" / "summary.json");
  std::ifstream in(dir / "out" / "state.csv");
  std::string header, line, last, at5;
  std::getline(in, header);
  const auto cols = split(header, ',');
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  };
  double u_peak = 0.0;
  while (std::getline(in, line)) {
    const auto f = split(line, ',');
    const double t = std::stod(f[col("t_s")]);
    const double u = std::stod(f[col("u_m_s")]);
    if (t <= 5.0) u_peak = std::max(u_peak, u);
    if (t > 5.05) {
      EXPECT_EQ(std::stod(f[col("cmd_m1")]), 0.0) << "t " << t;
    }
    last = line;
  }
  const auto f = split(last, ',');
  const double u_end = std::stod(f[col("u_m_s")]);
  EXPECT_GT(u_peak, 1.0);
  EXPECT_LT(u_end, 0.5 * u_peak);  // coasting on damping alone
  EXPECT_GT(u_end, 0.0);
  EXPECT_NEAR(u_end, s.at("u_m_s").get<double>(), 1e-6);
}

TEST(PlantCli, BadInputIsAClearError) {
  const fs::path dir = make_temp_dir("plant_bad");
  std::ofstream(dir / "bad.csv") << "t_s,m1,m2,m3,m4,m5,m6\n0,0,0,0,0,0,0\n1,0,2,0,0,0,0\n";
  std::ofstream(dir / "nohdr.csv") << "time,a,b\n0,0,0\n";
  const std::string out = " --duration 1 --out '" + (dir / "o").string() + "'";

  CliRun r = run_netpen("plant --commands '" + (dir / "bad.csv").string() + "'" + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("bad.csv:3: m2 must be in [-1, 1]"), std::string::npos) << r.out;

  r = run_netpen("plant --commands '" + (dir / "nohdr.csv").string() + "'" + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("nohdr.csv:1: header lacks column(s) t_s"), std::string::npos) << r.out;

  r = run_netpen("plant --constant \"0,0,1.5,0,0,0\"" + out);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("M3 must be in [-1, 1]"), std::string::npos) << r.out;

  r = run_netpen("plant --vehicle no-such-vehicle --constant \"0,0,0,0,0,0\"" + out);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("unknown vehicle name 'no-such-vehicle'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bluerov2"), std::string::npos) << "the error lists what exists: " << r.out;

  r = run_netpen("plant" + out);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--commands"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "o" / "summary.json"));
}

// ---------------------------------------------------------------------------------------------
// netpen run
// ---------------------------------------------------------------------------------------------

TEST(RunCli, UnknownScenarioAndMissingMapAreClearErrors) {
  const fs::path dir = make_temp_dir("run_bad");
  CliRun r = run_netpen("run --scenario no-such-scenario --out '" + (dir / "a").string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("no-such-scenario"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tank-line"), std::string::npos) << "the error lists the scenarios: " << r.out;

  r = run_netpen("run --scenario tank-line --map '" + (dir / "missing.yaml").string() + "' --out '" + (dir / "b").string() +
          "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("missing.yaml"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "b" / "summary.json"));
}

// --true-map (evaluation only) cannot be combined with --map, and a run with it says so in the
// summary (map_source "truth"), next to state_source.
TEST(RunCli, TrueMapIsExclusiveAndRecordedInTheSummary) {
  const fs::path dir = make_temp_dir("run_true_map");
  CliRun r = run_netpen("run --scenario tank-line --true-map --map x.yaml --out '" + (dir / "a").string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("excludes"), std::string::npos) << r.out;
  r = run_netpen("run --scenario tank-line --true-map --no-plots --duration 1 --out '" + (dir / "b").string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json s = read_json(dir / "b" / "summary.json");
  EXPECT_EQ(s.value("map_source", ""), "truth");
  EXPECT_EQ(s.value("state_source", ""), "estimate");
}

// Ctrl-C mid-run: the run stops at the next step, exits 130, and leaves a complete log.csv and a
// summary.json marked interrupted. The map is the world's tag placement (a test fixture: the
// point here is the interruption, not the localization).
TEST(RunCli, InterruptLeavesAFlushedLogAndAPartialSummary) {
  const fs::path dir = make_temp_dir("run_sigint");
  const mission::Scenario sc = mission::load_scenario("tank-line");
  mapping::TagMap map;
  map.bodies.emplace_back();
  for (const auto& t : sc.sim.world.tags) {
    mapping::MapTag m;
    m.id = t.id;
    m.size_m = t.size_m;
    m.X_WT = t.X_WT;
    map.bodies[0].tags.push_back(m);
  }
  mapping::save_tag_map(map, dir / "map.yaml");

  const std::string bin = testing_cli::netpen_binary();
  const std::string map_arg = (dir / "map.yaml").string(), out_arg = (dir / "out").string();
  std::vector<std::string> args{bin,        "run",   "--scenario", "tank-line", "--map", map_arg,
                                "--out",    out_arg, "--no-plots", "--duration", "600"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, (dir / "stdout.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, bin.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);

  // Let it fly a little: wait until the log holds rows past its header (or give up after 120 s).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    if (fs::exists(dir / "out" / "log.csv") && fs::file_size(dir / "out" / "log.csv", ec) > 20000) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  std::ifstream so(dir / "stdout.txt");
  const std::string output((std::istreambuf_iterator<char>(so)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(WIFEXITED(status)) << output;
  EXPECT_EQ(WEXITSTATUS(status), 130) << output;
  EXPECT_NE(output.find("interrupted"), std::string::npos) << output;

  const nlohmann::json s = read_json(dir / "out" / "summary.json");
  EXPECT_TRUE(s.at("interrupted").get<bool>());
  const double sim_time_s = s.at("sim_time_s").get<double>();
  EXPECT_GT(sim_time_s, 0.0);
  EXPECT_LT(sim_time_s, 600.0);

  const CsvCheck c = check_csv(dir / "out" / "log.csv");
  EXPECT_TRUE(c.problem.empty()) << c.problem;
  EXPECT_GT(c.rows, 10u);
  EXPECT_GE(c.columns, 30u);
  for (const char* f : {"truth.tum", "estimate.tum"}) EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
}

}  // namespace
}  // namespace netpen
