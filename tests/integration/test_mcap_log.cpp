// run.mcap of a SIL run (issue 18): a short seeded tank-line writes OUT/run.mcap beside its other
// outputs, and the file is checked with netpen's reader (summary and indexes, per-topic counts
// against the run's own counters and rates, a connected tf tree, the estimate Odometry equal to
// estimate.tum after the ENU conversion) and with Foxglove's libraries (tests/interop/mcap_check.mjs:
// @mcap/core indexed and streamed, every message decoded by @foxglove/rosmsg2-serialization from the
// file's schemas). Crash safety (issue 19): a `netpen run` killed with SIGKILL leaves run.mcap (written
// in place) readable by the lenient reader up to its last complete chunk, log.csv readable up to its
// last complete row, and no summary.json.
#include <signal.h>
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
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "netpen/mapping/tag_map.hpp"
#include "netpen/mcap/reader.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/sil_runner.hpp"
#include "netpen/ros2msg/messages.hpp"

namespace netpen::mission {
namespace {

namespace rm = ros2msg;

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("netpen-mcaplog-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

int run_command(const std::string& cmd, std::string& out) {
  out.clear();
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> b{};
  while (std::fgets(b.data(), static_cast<int>(b.size()), p)) out += b.data();
  return ::pclose(p);
}

struct TumRow {
  double t_s;
  std::array<double, 7> v;  // x y z qx qy qz qw
};

std::vector<TumRow> read_tum(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::vector<TumRow> rows;
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    TumRow r{};
    ss >> r.t_s;
    for (double& x : r.v) ss >> x;
    rows.push_back(r);
  }
  return rows;
}

class McapLog : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(NETPEN_INTEGRATION_MAP)) {
      GTEST_FAIL() << NETPEN_INTEGRATION_MAP << " is missing: ctest makes it first (fixture tank_line_map)";
    }
    const Scenario sc = load_scenario(std::string(NETPEN_CONFIG_DIR) + "/scenarios/tank-line.yaml");
    const mapping::TagMap map = mapping::load_tag_map(NETPEN_INTEGRATION_MAP);
    dir_ = new std::filesystem::path(fresh_dir("run"));
    RunOptions o;
    o.seed = 1;
    o.duration_s = 15.0;
    o.out_dir = *dir_;
    o.write_plots = false;
    o.show_progress = false;
    summary_ = new nlohmann::json(run_mission(sc, map, o).summary);
    frames_ = new std::vector<std::string>(sc.onboard.installation.frames());
    control_hz_ = sc.onboard.stack.control_hz;
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete summary_;
    delete frames_;
  }
  static std::filesystem::path* dir_;
  static nlohmann::json* summary_;
  static std::vector<std::string>* frames_;
  static double control_hz_;
};
double McapLog::control_hz_ = 0.0;
std::filesystem::path* McapLog::dir_ = nullptr;
nlohmann::json* McapLog::summary_ = nullptr;
std::vector<std::string>* McapLog::frames_ = nullptr;

TEST_F(McapLog, TopicsCountsTfTreeAndEstimate) {
  mcap::McapReader r = mcap::McapReader::open(*dir_ / "run.mcap");
  EXPECT_EQ(r.profile(), "ros2");
  const std::vector<std::string> problems = r.check_summary();
  EXPECT_TRUE(problems.empty()) << problems.front();

  std::map<std::string, long> count;
  std::map<std::string, std::string> parent;  // tf tree: child -> parent
  std::map<std::int64_t, rm::nav_msgs::Odometry> estimate;  // by stamp (ns)
  std::set<std::string> states;
  r.read_messages_by_time([&](const mcap::MessageView& m) {
    const std::string& topic = m.channel->topic;
    ++count[topic];
    if (topic == "/tf" || topic == "/tf_static") {
      rm::tf2_msgs::TFMessage tf;
      ASSERT_TRUE(rm::decode(m.data, tf)) << topic;
      for (const auto& ts : tf.transforms) {
        auto [it, fresh] = parent.emplace(ts.child_frame_id, ts.header.frame_id);
        EXPECT_EQ(it->second, ts.header.frame_id) << ts.child_frame_id << " has two parents";
        EXPECT_EQ(ts.header.stamp.sec * 1'000'000'000LL + ts.header.stamp.nanosec, static_cast<long long>(m.log_time));
      }
    } else if (topic == "/netpen/estimate") {
      rm::nav_msgs::Odometry o;
      ASSERT_TRUE(rm::decode(m.data, o));
      EXPECT_EQ(o.header.stamp.sec * 1'000'000'000LL + o.header.stamp.nanosec, static_cast<long long>(m.log_time));
      estimate[static_cast<std::int64_t>(m.log_time)] = o;
    } else if (topic == "/netpen/mission/state") {
      rm::std_msgs::String s;
      ASSERT_TRUE(rm::decode(m.data, s));
      states.insert(s.data);
    }
    EXPECT_EQ(m.log_time, m.publish_time);
  });

  const auto& s = *summary_;
  const double sim_s = s["sim_time_s"].get<double>();
  const long steps = s["stack"]["control_steps"].get<long>();
  EXPECT_NEAR(static_cast<double>(steps), control_hz_ * sim_s, 2.0);
  const std::vector<TumRow> tum = read_tum(*dir_ / "estimate.tum");
  EXPECT_EQ(count["/netpen/estimate"], static_cast<long>(tum.size()));
  EXPECT_EQ(count["/tf"], static_cast<long>(tum.size()));
  EXPECT_GT(count["/netpen/estimate"], steps / 2);
  EXPECT_EQ(count["/netpen/truth"], steps);
  EXPECT_EQ(count["/netpen/wrench"], steps);
  EXPECT_EQ(count["/netpen/thrusters"], steps);
  EXPECT_EQ(count["/netpen/localizer/pose"], s["localizer"]["frames_localized"].get<long>());
  // The state of the first step, then one message per transition after it.
  long later_transitions = 0;
  for (const auto& tr : s["fsm_transitions"]) later_transitions += tr["t_s"].get<double>() > 0.0 ? 1 : 0;
  EXPECT_EQ(count["/netpen/mission/state"], later_transitions + 1) << s["fsm_transitions"].dump();
  EXPECT_GE(count["/netpen/path"], 1);
  EXPECT_NEAR(static_cast<double>(count["/camera/image_raw"]), 2.0 * sim_s, 1.0);  // the default 2 Hz
  EXPECT_EQ(count["/camera/camera_info"], count["/camera/image_raw"]);
  EXPECT_NEAR(static_cast<double>(count["/diagnostics"]), 1.0 * sim_s, 1.5);
  EXPECT_EQ(count["/tf_static"], 1);
  EXPECT_EQ(count["/netpen/markers"], 1);
  EXPECT_TRUE(states.count("FollowNet") || states.count("Approach")) << "states seen: " << states.size();

  // The tree: every frame reaches map; base_link under odom under map; the installation's frames
  // under base_link.
  EXPECT_EQ(parent["odom"], "map");
  EXPECT_EQ(parent["base_link"], "odom");
  for (const std::string& f : *frames_) {
    if (f != "body") {
      EXPECT_EQ(parent[f], "base_link") << f;
    }
  }
  for (const auto& [child, p] : parent) {
    std::string f = child;
    for (int hops = 0; f != "map" && hops < 10; ++hops) f = parent.count(f) ? parent[f] : "(none)";
    EXPECT_EQ(f, "map") << child << " is not connected to map";
  }

  // The estimate equals estimate.tum (ENU/FLU, 6 decimals for positions, 9 for quaternions).
  ASSERT_FALSE(tum.empty());
  long compared = 0;
  for (const TumRow& row : tum) {
    const auto it = estimate.find(std::llround(row.t_s * 1e9));
    ASSERT_NE(it, estimate.end()) << "no Odometry at t = " << row.t_s;
    const auto& p = it->second.pose.pose;
    const std::array<double, 7> got{p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y,
                                    p.orientation.z, p.orientation.w};
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(got[static_cast<std::size_t>(i)], row.v[static_cast<std::size_t>(i)], i < 3 ? 6e-7 : 6e-10) << row.t_s;
    ++compared;
  }
  EXPECT_EQ(compared, count["/netpen/estimate"]);
}

TEST_F(McapLog, IndependentReaderDecodesEveryMessage) {
  const std::filesystem::path interop = NETPEN_INTEROP_DIR;
  std::string out;
  if (run_command("node --version", out) != 0) GTEST_SKIP() << "node is not installed (scripts/install-deps.sh)";
  if (!std::filesystem::exists(interop / "node_modules" / "@mcap" / "core")) {
    GTEST_SKIP() << "no " << (interop / "node_modules") << ": run scripts/install-deps.sh";
  }
  const int rc = run_command("node " + (interop / "mcap_check.mjs").string() + " " + (*dir_ / "run.mcap").string(), out);
  std::printf("%s", out.c_str());
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("mcap_check: OK"), std::string::npos) << out;
  EXPECT_NE(out.find("| /netpen/estimate | nav_msgs/msg/Odometry |"), std::string::npos) << out;
}

TEST(McapLogKilled, SigkillLeavesReadableLogsAndNoSummary) {
  if (!std::filesystem::exists(NETPEN_INTEGRATION_MAP)) GTEST_SKIP() << "no map (fixture tank_line_map)";
  const auto dir = fresh_dir("killed");
  // A summary of an earlier run in the folder must not survive beside the killed run's logs.
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "summary.json") << "{}\n";
  std::ofstream(dir / "onboard.csv") << "stale\n";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string out = dir.string();
    if (!::freopen("/dev/null", "w", stdout) || !::freopen("/dev/null", "w", stderr)) ::_exit(126);
    ::execl(NETPEN_BINARY, NETPEN_BINARY, "run", "--scenario", "tank-line", "--seed", "1", "--duration", "120", "--map",
            NETPEN_INTEGRATION_MAP, "--no-plots", "--out", out.c_str(), "--mcap-image-hz", "20", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill it once run.mcap has grown past a few chunks (or after 60 s at most).
  const std::filesystem::path mcap_path = dir / "run.mcap";
  for (int i = 0; i < 600; ++i) {
    std::error_code ec;
    if (std::filesystem::exists(mcap_path, ec) && std::filesystem::file_size(mcap_path, ec) > (std::uintmax_t{3} << 20)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "netpen run ended before it was killed (status " << status << ")";
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));  // absent, never stale or half-written
  EXPECT_FALSE(std::filesystem::exists(dir / "onboard.csv"));   // written whole at the end, like the summary
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "temporary left: " << e.path();
  }

  // run.mcap: no footer, every complete chunk readable leniently; strict refuses it.
  ASSERT_TRUE(std::filesystem::exists(mcap_path));
  mcap::ReadOptions lenient;
  lenient.strict = false;
  mcap::McapReader r = mcap::McapReader::open(mcap_path, lenient);
  long messages = 0;
  std::uint64_t last_mcap_ns = 0;
  r.read_messages([&](const mcap::MessageView& m) {
    ++messages;
    last_mcap_ns = std::max(last_mcap_ns, m.log_time);
  });
  EXPECT_GT(messages, 100);
  ASSERT_FALSE(r.problems().empty());  // it says the file was never closed
  EXPECT_NE(r.problems().front().find("never closed"), std::string::npos) << r.problems().front();
  EXPECT_THROW(mcap::McapReader::open(mcap_path), mcap::McapError);  // strict: refused

  // log.csv: the header, then rows of as many numbers; only the last line may be cut (no newline).
  std::ifstream in(dir / "log.csv", std::ios::binary);
  ASSERT_TRUE(in);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t nl; (nl = text.find('\n', start)) != std::string::npos; start = nl + 1) {
    lines.push_back(text.substr(start, nl - start));
  }
  ASSERT_GE(lines.size(), 2u) << "log.csv holds no complete row";
  const std::size_t columns = static_cast<std::size_t>(std::count(lines[0].begin(), lines[0].end(), ',')) + 1;
  double last_t_s = -1.0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::istringstream row(lines[i]);
    std::string cell;
    std::size_t n = 0;
    while (std::getline(row, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      ASSERT_TRUE(!cell.empty() && *end == '\0') << "log.csv:" << i + 1 << ": '" << cell << "'";
      if (n == 0) {
        EXPECT_GT(v, last_t_s) << "log.csv:" << i + 1;
        last_t_s = v;
      }
      ++n;
    }
    ASSERT_EQ(n, columns) << "log.csv:" << i + 1;
  }
  // Line-buffered rows: the log reaches at least as far as the MCAP's last complete chunk.
  EXPECT_GE(last_t_s + 0.1, static_cast<double>(last_mcap_ns) * 1e-9);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace netpen::mission
