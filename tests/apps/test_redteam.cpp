// The red-team findings of issue 19 ("bad input end to end"), each kept as an end-to-end check of
// the real `netpen` binary: a crash, a runaway output, a lost or inconsistent output folder, an
// ignored signal, a silently wrong result. Each test failed (or hung) on the binary it was found on.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../common/cli_run.hpp"


namespace netpen {
namespace {

namespace fs = std::filesystem;
using testing_cli::CliRun;
using testing_cli::run_netpen;

fs::path make_temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("netpen_redteam_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A binary PGM of w x h mid-grey pixels.
void write_pgm(const fs::path& p, int w, int h) {
  std::ofstream out(p, std::ios::binary);
  out << "P5\n" << w << " " << h << "\n255\n" << std::string(static_cast<std::size_t>(w) * h, '\x80');
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// Files netpen leaves behind when an atomic write is cut short: .NAME.tmp.PID
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path().string());
  }
  return out;
}

// ---- crashes ----------------------------------------------------------------------------------

// libapriltag's quad threshold segfaulted on images under 5 rows at decimate 2 (3 at decimate 1);
// one such file killed a whole folder. Now it is skipped with a counted warning and a non-zero exit.
TEST(RedTeam, DetectSkipsImagesTooSmallForTheDetectorAndFinishesTheBatch) {
  const fs::path dir = make_temp_dir("detect_tiny");
  write_pgm(dir / "a_good.pgm", 64, 48);
  write_pgm(dir / "b_2rows.pgm", 640, 2);
  write_pgm(dir / "c_2cols.pgm", 2, 480);
  write_pgm(dir / "d_good.pgm", 80, 60);
  for (const char* dec : {"1", "2"}) {
    const CliRun r = run_netpen(std::string("detect --json --decimate ") + dec + " " + q(dir));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("b_2rows.pgm: image is 640x2, smaller than the detector's minimum"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("c_2cols.pgm: image is 2x480"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"too_small\":2"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("d_good.pgm"), std::string::npos) << "the batch goes on after a bad file: " << r.out;
    EXPECT_NE(r.out.find("2 image(s) too small to search"), std::string::npos) << r.out;
  }
  // The red team's case: 4 rows at decimate 2 (the default).
  const fs::path four = make_temp_dir("detect_tiny_one") / "four.pgm";
  write_pgm(four, 640, 4);
  const CliRun one = run_netpen("detect " + q(four));
  EXPECT_EQ(one.status, 1) << one.out;
  EXPECT_NE(one.out.find("four.pgm: image is 640x4, smaller than the detector's minimum 7x7 at decimate 2"),
            std::string::npos)
      << one.out;
}

// ---- runaway output ---------------------------------------------------------------------------

// A launch 1000 km away wrote a 10.9 GB reference.csv before the geofence check rejected it.
TEST(RedTeam, PlanRejectsALaunchOutsideTheGeofenceBeforeWriting) {
  const fs::path dir = make_temp_dir("plan_far");
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun r = run_netpen("plan --scenario tank-line --launch 1000000,0,0,0 --out " + q(dir / "out"));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(30));
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_NE(r.out.find("--launch (1000000.000000, 0.000000, 0.000000) is outside the geofence"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "reference.csv"));
}

// ---- silently wrong ---------------------------------------------------------------------------

// CLI11's Range and PositiveNumber let "nan" through: `--duration nan` ran 0 s and exited 0.
TEST(RedTeam, NonFiniteNumbersOnTheCommandLineAreRejected) {
  const fs::path dir = make_temp_dir("cli_nan");
  const std::vector<std::string> cases{
      "run --scenario tank-line --duration nan",          "run --scenario tank-line --duration inf",
      "plant --constant 0,0,0,0,0,0 --duration nan",      "plant --constant 0,0,0,0,0,nan --duration 1",
      "plant --constant 0,0,0,0,0,0 --duration 1 --initial-depth inf",
      "plan --scenario tank-line --rate-hz nan",          "plan --scenario tank-line --launch 1,1,nan,0",
      "detect --decimate nan " + q(dir),                  "ekf-study --scenario tank-line --settle -inf",
  };
  for (const auto& c : cases) {
    const CliRun r = run_netpen(c + " --out " + q(dir / "o"));
    EXPECT_EQ(r.status, 105) << c << "\n" << r.out;  // CLI11's validation error
    EXPECT_NE(r.out.find("must be a finite number"), std::string::npos) << c << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(dir / "o"));
}

// --current-mean SPEED@DIR: anything else is refused (exit 2) before the run, naming the value.
TEST(RedTeam, RunRejectsABadCurrentMean) {
  const fs::path dir = make_temp_dir("cli_current");
  for (const std::string v : {"0.3", "x@10", "0.3@", "nan@0", "0.3@inf", "-0.1@0", "6@0", "0.3@10deg"}) {
    const CliRun r = run_netpen("run --scenario tank-line --true-map --no-plots --duration 1 --current-mean '" + v +
                                "' --out " + q(dir / "o"));
    EXPECT_EQ(r.status, 2) << v << "\n" << r.out;
    EXPECT_NE(r.out.find("--current-mean '" + v + "'"), std::string::npos) << v << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(dir / "o" / "summary.json"));
}

// linear_damping[3]: 1e6 made `plant` write an all-NaN state.csv and exit 0.
TEST(RedTeam, PlantRejectsAVehicleTooStiffForItsStep) {
  const fs::path dir = make_temp_dir("plant_stiff");
  std::string v = slurp(fs::path(NETPEN_CONFIG_DIR) / "vehicles" / "bluerov2.yaml");
  const std::string line = "linear_damping: [4.03, 6.22, 5.18, 0.07, 0.07, 0.07]";
  ASSERT_NE(v.find(line), std::string::npos);
  v.replace(v.find(line), line.size(), "linear_damping: [4.03, 6.22, 5.18, 1e6, 0.07, 0.07]");
  write_text(dir / "stiff.yaml", v);
  const CliRun r = run_netpen("plant --vehicle " + q(dir / "stiff.yaml") +
                              " --constant 0,0,0,0,0,0 --duration 1 --out " + q(dir / "o"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("stiff.yaml: Plant: the linear damping is too stiff for rate_hz"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "o" / "state.csv"));
}

// An empty tag map ran to exit 0 with MAE 0.0000 though the mission never started.
TEST(RedTeam, RunRejectsAnEmptyTagMap) {
  const fs::path dir = make_temp_dir("run_empty_map");
  write_text(dir / "empty.yaml", "bodies: []\n");
  const CliRun r = run_netpen("run --scenario tank-line --no-plots --duration 5 --map " + q(dir / "empty.yaml") +
                              " --out " + q(dir / "o"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("empty.yaml:1: bodies: the map holds no tags"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "o" / "summary.json"));
}

// ---- output lost or inconsistent --------------------------------------------------------------

// With the log on a full disk the run exited 0; and the previous run's summary.json stayed beside
// the new, partial log.
TEST(RedTeam, RunFailsOnALogWriteErrorAndLeavesNoStaleSummary) {
  const fs::path dir = make_temp_dir("run_full_disk");
  const fs::path out = dir / "o";
  fs::create_directories(out);
  write_text(out / "summary.json", "{\"stale\": true}\n");
  fs::create_symlink("/dev/full", out / "log.csv");
  const CliRun r = run_netpen("run --scenario tank-line --true-map --no-plots --duration 3 --out " + q(out));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("log.csv: write failed: No space left on device"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "summary.json")) << "a failed run must not leave the previous run's summary";
  EXPECT_TRUE(temporaries(out).empty());
}

// ---- signals ----------------------------------------------------------------------------------

struct Spawned {
  pid_t pid = -1;
  fs::path output;
  std::string read() const { return slurp(output); }
  int wait_status() const {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
  }
};

Spawned spawn_netpen(const std::vector<std::string>& args, const fs::path& output) {
  Spawned s;
  s.output = output;
  s.pid = testing_cli::spawn_netpen(args, output.string());
  return s;
}

template <class Pred>
bool wait_for(Pred pred, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

// SIGHUP (a closed terminal or ssh session) killed the run with nothing flushed; it is now handled
// as Ctrl-C: exit 130, a summary marked interrupted.
TEST(RedTeam, SighupStopsARunLikeCtrlC) {
  const fs::path dir = make_temp_dir("run_sighup");
  const Spawned p = spawn_netpen({"run", "--scenario", "tank-line", "--true-map", "--no-plots", "--duration", "600",
                                  "--out", (dir / "o").string()},
                                 dir / "output.txt");
  ASSERT_GT(p.pid, 0);
  wait_for(
      [&] {
        std::error_code ec;
        return fs::exists(dir / "o" / "log.csv") && fs::file_size(dir / "o" / "log.csv", ec) > 20000;
      },
      std::chrono::seconds(120));
  ASSERT_EQ(::kill(p.pid, SIGHUP), 0);
  const int status = p.wait_status();
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status) << "\n" << p.read();
  EXPECT_EQ(WEXITSTATUS(status), 130) << p.read();
  const nlohmann::json s = nlohmann::json::parse(slurp(dir / "o" / "summary.json"));
  EXPECT_TRUE(s.at("interrupted").get<bool>());
  EXPECT_TRUE(temporaries(dir / "o").empty());
}

// Ctrl-C during the survey part of `netpen run` (no --map) left the output folder empty: the
// partial recording is now kept, and the message says where.
TEST(RedTeam, CtrlCDuringTheSurveyKeepsThePartialRecording) {
  const fs::path dir = make_temp_dir("run_survey_sigint");
  const Spawned p = spawn_netpen({"run", "--scenario", "tank-line", "--no-plots", "--out", (dir / "o").string()},
                                 dir / "output.txt");
  ASSERT_GT(p.pid, 0);
  ASSERT_TRUE(wait_for([&] { return p.read().find("flying the survey") != std::string::npos; },
                       std::chrono::seconds(60)))
      << p.read();
  std::this_thread::sleep_for(std::chrono::seconds(3));  // some survey frames
  ASSERT_EQ(::kill(p.pid, SIGINT), 0);
  const int status = p.wait_status();
  ASSERT_TRUE(WIFEXITED(status)) << p.read();
  EXPECT_EQ(WEXITSTATUS(status), 130) << p.read();
  EXPECT_NE(p.read().find("the partial recording is kept in"), std::string::npos) << p.read();
  EXPECT_TRUE(fs::exists(dir / "o" / "survey" / "recording.yaml")) << p.read();
  EXPECT_TRUE(temporaries(dir / "o").empty());
}

}  // namespace
}  // namespace netpen
