// netpen campaign end to end through the real binary: a 3-seed tank-line campaign at a short duration
// on the fixture's map (tank_line_map) with two concurrent runs; one run's summary removed and the
// campaign run again (only that run is redone); a folder of another config refused; the emitted job
// list's shape, one of its lines run by /bin/sh and picked up by --aggregate-only; a timed-out run and a
// failing set listed with their exit codes and log tails.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../common/cli_run.hpp"
#include "netpen/io/atomic_file.hpp"

namespace {
namespace fs = std::filesystem;
using netpen::testing_cli::run_netpen;
using nlohmann::json;

const fs::path kRoot = fs::path(NETPEN_INTEGRATION_MAP).parent_path() / "campaign-test";

json read_json(const fs::path& p) { return json::parse(netpen::io::read_file(p)); }

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

class Campaign : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(NETPEN_INTEGRATION_MAP)) << "made by test_integration_survey_map (fixture tank_line_map)";
  }
  static std::string base_args(const fs::path& out, const std::string& seeds = "3") {
    return "campaign --scenario tank-line --seeds " + seeds + " --duration 12 --map '" + NETPEN_INTEGRATION_MAP +
           "' --out '" + out.string() + "'";
  }
};

TEST_F(Campaign, RunsResumesOnlyWhatIsMissingAndRefusesAnotherConfig) {
  const fs::path out = kRoot / "resume";
  fs::remove_all(out);
  const auto first = run_netpen(base_args(out) + " --jobs 2");
  ASSERT_EQ(first.status, 0) << first.out;
  EXPECT_NE(first.out.find("0 finished (skipped), 3 to run, 2 at a time"), std::string::npos) << first.out;
  const json agg = read_json(out / "campaign.json");
  ASSERT_EQ(agg["sets"].size(), 1u);
  const json& set = agg["sets"][0];
  EXPECT_EQ(set["runs"], 3);
  EXPECT_EQ(set["min_net_distance_m"]["n"], 3) << set.dump(2);
  EXPECT_EQ(set["outcomes"]["failed"], 0);
  EXPECT_EQ(set["outcomes"]["missing"], 0);
  EXPECT_EQ(set["sim_time_s"]["p50"], 12.0);
  for (const char* png : {"errors.png", "min_net_distance.png", "outcomes.png"}) {
    EXPECT_GT(fs::file_size(out / "plots" / png), 1000u) << png;
  }
  EXPECT_TRUE(fs::exists(out / "campaign.yaml"));
  EXPECT_NE(netpen::io::read_file(out / "campaign.md").find("| baseline | 3 |"), std::string::npos);

  const fs::path s1 = out / "runs/baseline/seed-1/summary.json", s2 = out / "runs/baseline/seed-2/summary.json",
                 s3 = out / "runs/baseline/seed-3/summary.json";
  const auto t1 = fs::last_write_time(s1), t3 = fs::last_write_time(s3);
  const json old2 = read_json(s2);
  fs::remove(s2);
  { std::ofstream(out / "runs/baseline/seed-2/leftover.txt") << "half-done\n"; }

  const auto again = run_netpen(base_args(out) + " --jobs 2");
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("2 finished (skipped), 1 to run"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("runs/baseline/seed-2:"), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find("runs/baseline/seed-1:"), std::string::npos) << again.out;
  EXPECT_EQ(fs::last_write_time(s1), t1);
  EXPECT_EQ(fs::last_write_time(s3), t3);
  EXPECT_FALSE(fs::exists(out / "runs/baseline/seed-2/leftover.txt")) << "a half-done folder is redone from scratch";
  const json new2 = read_json(s2);
  EXPECT_EQ(new2["min_net_distance_m"], old2["min_net_distance_m"]);  // same seed, same run
  EXPECT_EQ(new2["localization_rmse_m"], old2["localization_rmse_m"]);
  EXPECT_EQ(read_json(out / "campaign.json")["sets"][0]["min_net_distance_m"], set["min_net_distance_m"]);

  const auto other = run_netpen("campaign --scenario tank-line --seeds 3 --duration 11 --map '" +
                                std::string(NETPEN_INTEGRATION_MAP) + "' --out '" + out.string() + "'");
  EXPECT_EQ(other.status, 2) << other.out;
  EXPECT_NE(other.out.find("duration_s: 12 in the folder, 11 requested"), std::string::npos) << other.out;
  EXPECT_EQ(fs::last_write_time(s1), t1);
}

TEST_F(Campaign, EmitsJobListsThatRunUnderShAndAggregateOnly) {
  const fs::path out = kRoot / "emit";
  fs::remove_all(out);
  const auto emit = run_netpen(base_args(out) + " --emit-jobs gnu-parallel");
  ASSERT_EQ(emit.status, 0) << emit.out;
  EXPECT_NE(emit.out.find("parallel --jobs"), std::string::npos) << emit.out;
  EXPECT_NE(emit.out.find("campaign --aggregate-only --out"), std::string::npos) << emit.out;
  EXPECT_FALSE(fs::exists(out / "runs")) << "emit mode runs nothing";
  const auto lines = lines_of(out / "jobs.txt");
  ASSERT_EQ(lines.size(), 3u);
  for (int k = 1; k <= 3; ++k) {
    const std::string& l = lines[static_cast<std::size_t>(k - 1)];
    EXPECT_EQ(l.rfind("rm -rf ", 0), 0u) << l;
    EXPECT_NE(l.find(" run --scenario tank-line --seed " + std::to_string(k) + " --out "), std::string::npos) << l;
    EXPECT_NE(l.find("/runs/baseline/seed-" + std::to_string(k) + "/run.log 2>&1; rc=$?;"), std::string::npos) << l;
  }
  // One line run as GNU parallel would, then aggregated.
  std::ofstream(out / "line2.sh") << lines[1] << "\n";
  ASSERT_EQ(std::system(("/bin/sh '" + (out / "line2.sh").string() + "'").c_str()), 0);
  EXPECT_EQ(netpen::io::read_file(out / "runs/baseline/seed-2/exit_code"), "0\n");
  const auto agg = run_netpen("campaign --aggregate-only --no-plots --out '" + out.string() + "'");
  ASSERT_EQ(agg.status, 0) << agg.out;
  const json set = read_json(out / "campaign.json")["sets"][0];
  EXPECT_EQ(set["runs"], 3);
  EXPECT_EQ(set["min_net_distance_m"]["n"], 1);
  EXPECT_EQ(set["outcomes"]["missing"], 2);

  // Slurm, re-emitted for 4 seeds: only the runs not finished are listed (1, 3 and the new 4).
  const auto slurm = run_netpen(base_args(out, "4") + " --emit-jobs slurm");
  ASSERT_EQ(slurm.status, 0) << slurm.out;
  EXPECT_NE(slurm.out.find("3 run(s)"), std::string::npos) << slurm.out;
  EXPECT_NE(slurm.out.find("sbatch "), std::string::npos) << slurm.out;
  EXPECT_EQ(lines_of(out / "jobs.txt").size(), 3u);
  const std::string sbatch = netpen::io::read_file(out / "campaign.sbatch");
  EXPECT_NE(sbatch.find("#SBATCH --array=1-3\n"), std::string::npos) << sbatch;
  EXPECT_NE(sbatch.find("${SLURM_ARRAY_TASK_ID}p"), std::string::npos) << sbatch;
}

TEST_F(Campaign, TimeoutAndFailedRunsAreListedWithExitCodeAndLog) {
  const fs::path out = kRoot / "failures";
  fs::remove_all(out);
  // The baseline cannot fly 60 s in 3 s of wall time; a fault nobody knows fails its run at once.
  const auto r = run_netpen("campaign --scenario tank-line --seeds 1 --duration 60 --run-timeout-s 3 --no-plots "
                            "--faults 'bogus_fault@1' --map '" + std::string(NETPEN_INTEGRATION_MAP) +
                            "' --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const json agg = read_json(out / "campaign.json");
  ASSERT_EQ(agg["sets"].size(), 2u);
  EXPECT_EQ(agg["sets"][0]["outcomes"]["timeout"], 1) << agg.dump(2);
  EXPECT_EQ(agg["sets"][0]["problems"][0]["exit_code"], 124);
  const json& bad = agg["sets"][1];
  EXPECT_EQ(bad["fault"], "bogus_fault@1");
  EXPECT_EQ(bad["outcomes"]["failed"], 1) << bad.dump(2);
  EXPECT_NE(bad["problems"][0]["exit_code"], 0);
  EXPECT_NE(bad["problems"][0]["log_tail"].get<std::string>().find("fault"), std::string::npos) << bad.dump(2);
  const std::string md = netpen::io::read_file(out / "campaign.md");
  EXPECT_NE(md.find("`runs/baseline/seed-1`: timeout, exit code 124"), std::string::npos) << md;
  EXPECT_NE(md.find("`runs/fault-1_bogus_fault_1/seed-1`: failed, exit code"), std::string::npos) << md;
}

}  // namespace
