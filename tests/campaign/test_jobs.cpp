// The job list (sets x seeds), the `netpen run` arguments, the shell lines for GNU parallel / Slurm
// (run through a real /bin/sh), campaign.yaml, and the resume plan on fake run folders.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "netpen/campaign/jobs.hpp"
#include "netpen/campaign/store.hpp"
#include "netpen/io/atomic_file.hpp"

namespace netpen::campaign {
namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("netpen-test-campaign-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

CampaignConfig two_fault_config() {
  CampaignConfig c;
  c.scenario = "tank-line";
  c.seeds = 3;
  c.seed_start = 5;
  c.faults = {"no_tags@20+10", "thruster_weak@30,thruster=2,scale=0.5"};
  c.duration_s = 12.5;
  c.map = "/maps/tank map.yaml";
  return c;
}

TEST(FaultList, SplitsTrimsAndRejectsEmptyDuplicateOrQuotedItems) {
  EXPECT_EQ(parse_fault_list(" no_tags@20+10 ; imu_dropout@25+2"),
            (std::vector<std::string>{"no_tags@20+10", "imu_dropout@25+2"}));
  EXPECT_TRUE(parse_fault_list("").empty());
  EXPECT_TRUE(parse_fault_list("  ").empty());
  EXPECT_THROW(parse_fault_list("a@1;;b@2"), std::invalid_argument);
  EXPECT_THROW(parse_fault_list("a@1;"), std::invalid_argument);
  EXPECT_THROW(parse_fault_list("a@1;a@1"), std::invalid_argument);
  EXPECT_THROW(parse_fault_list("a@1,k='x'"), std::invalid_argument);
}

TEST(Jobs, SetsTimesSeedsBaselineFirstWithFileSafeNames) {
  const CampaignConfig c = two_fault_config();
  const auto sets = make_sets(c);
  ASSERT_EQ(sets.size(), 3u);
  EXPECT_EQ(sets[0].name, "baseline");
  EXPECT_FALSE(sets[0].fault_spec);
  EXPECT_EQ(sets[1].name, "fault-1_no_tags_20+10");
  EXPECT_EQ(sets[2].name, "fault-2_thruster_weak_30_thruster=2_scale=0.5");
  EXPECT_EQ(*sets[2].fault_spec, "thruster_weak@30,thruster=2,scale=0.5");
  const auto jobs = make_jobs(c);
  ASSERT_EQ(jobs.size(), 9u);
  EXPECT_EQ(jobs[0].rel_dir, fs::path("runs/baseline/seed-5"));
  EXPECT_EQ(jobs[2].seed, 7u);
  EXPECT_EQ(jobs[3].rel_dir, fs::path("runs/fault-1_no_tags_20+10/seed-5"));
  EXPECT_EQ(*jobs[8].fault_spec, "thruster_weak@30,thruster=2,scale=0.5");
}

TEST(Jobs, RunArgumentsPassEverySettingThrough) {
  CampaignConfig c = two_fault_config();
  c.controller = "pid";
  const auto jobs = make_jobs(c);
  EXPECT_EQ(run_arguments(c, jobs[3], "/out/runs/x/seed-5"),
            (std::vector<std::string>{"run", "--scenario", "tank-line", "--seed", "5", "--out", "/out/runs/x/seed-5",
                                      "--no-plots", "--map", "/maps/tank map.yaml", "--duration", "12.5",
                                      "--controller", "pid", "--no-mcap", "--fault", "no_tags@20+10"}));
  CampaignConfig bare;
  bare.scenario = "tank-loop";
  bare.seeds = 1;
  bare.mcap = true;
  EXPECT_EQ(run_arguments(bare, make_jobs(bare)[0], "d"),
            (std::vector<std::string>{"run", "--scenario", "tank-loop", "--seed", "1", "--out", "d", "--no-plots"}));
}

// --draw-current: a deterministic function of the seed alone, uniform over [0, max] x [0, 360): the
// same seed flies the same current in every set, and the draws cover the range.
TEST(Jobs, DrawnCurrentIsPerSeedInRangeAndPassedAsCurrentMean) {
  const double max = 0.3;
  double lo = 1e9, hi = -1e9, sum = 0, dir_lo = 1e9, dir_hi = -1e9;
  const int n = 2000;
  for (int seed = 1; seed <= n; ++seed) {
    const DrawnCurrent d = drawn_current(static_cast<std::uint64_t>(seed), max);
    const DrawnCurrent again = drawn_current(static_cast<std::uint64_t>(seed), max);
    EXPECT_EQ(d.speed_m_s, again.speed_m_s);
    EXPECT_EQ(d.direction_deg, again.direction_deg);
    ASSERT_GE(d.speed_m_s, 0.0);
    ASSERT_LE(d.speed_m_s, max);
    ASSERT_GE(d.direction_deg, 0.0);
    ASSERT_LT(d.direction_deg, 360.0);
    lo = std::min(lo, d.speed_m_s);
    hi = std::max(hi, d.speed_m_s);
    dir_lo = std::min(dir_lo, d.direction_deg);
    dir_hi = std::max(dir_hi, d.direction_deg);
    sum += d.speed_m_s;
  }
  // Uniform: the mean is max/2 within 4 standard errors (sigma = max/sqrt(12)/sqrt(n)); the extremes
  // come within 1 % of the ends.
  EXPECT_NEAR(sum / n, max / 2, 4 * max / std::sqrt(12.0) / std::sqrt(static_cast<double>(n)));
  EXPECT_LT(lo, 0.01 * max);
  EXPECT_GT(hi, 0.99 * max);
  EXPECT_LT(dir_lo, 3.6);
  EXPECT_GT(dir_hi, 356.4);
  CampaignConfig c = two_fault_config();
  c.draw_current_max_m_s = max;
  const auto jobs = make_jobs(c);
  const auto a = run_arguments(c, jobs[0], "d");
  const auto b = run_arguments(c, jobs[3], "d");  // the same seed in the fault set
  ASSERT_GE(a.size(), 2u);
  EXPECT_EQ(a[a.size() - 2], "--current-mean");
  const DrawnCurrent d = drawn_current(jobs[0].seed, max);
  char want[96];
  std::snprintf(want, sizeof want, "%.6f@%.3f", d.speed_m_s, d.direction_deg);
  EXPECT_EQ(a.back(), want);
  EXPECT_EQ(jobs[0].seed, jobs[3].seed);
  EXPECT_EQ(b.back(), want);
  // Recorded in campaign.yaml, and a different draw is a different campaign.
  const CampaignConfig back = parse_config(io::YamlNode::parse_string(config_to_yaml(c, "", ""), "campaign.yaml"));
  ASSERT_TRUE(back.draw_current_max_m_s);
  EXPECT_DOUBLE_EQ(*back.draw_current_max_m_s, max);
  CampaignConfig other = c;
  other.draw_current_max_m_s.reset();
  const auto diff = config_differences(c, other);
  ASSERT_EQ(diff.size(), 1u);
  EXPECT_EQ(diff[0], "draw_current_max_m_s: 0.29999999999999999 in the folder, (none) requested");
}

TEST(CampaignJobs, PerturbationsArePassedToEveryRunAndRecorded) {
  CampaignConfig c = two_fault_config();
  c.perturbations = "camera,tags.scale";
  for (const Job& j : make_jobs(c)) {
    const auto a = run_arguments(c, j, "d");
    ASSERT_GE(a.size(), 2u);
    EXPECT_EQ(a[a.size() - 2], "--perturbations");
    EXPECT_EQ(a.back(), "camera,tags.scale");
  }
  const CampaignConfig back = parse_config(io::YamlNode::parse_string(config_to_yaml(c, "", ""), "campaign.yaml"));
  EXPECT_EQ(back.perturbations, "camera,tags.scale");
  CampaignConfig other = c;
  other.perturbations.clear();
  const auto diff = config_differences(c, other);
  ASSERT_EQ(diff.size(), 1u);
  EXPECT_EQ(diff[0], "perturbations: camera,tags.scale in the folder, (none) requested");
  // Without the option nothing is passed.
  const auto plain = run_arguments(two_fault_config(), make_jobs(two_fault_config())[0], "d");
  EXPECT_EQ(std::count(plain.begin(), plain.end(), std::string("--perturbations")), 0);
}

TEST(CampaignJobs, AWorldSeedIsPassedToEveryRunAndRecorded) {
  CampaignConfig c = two_fault_config();
  c.map = "/maps/sea.yaml";
  c.world_seed = 7;
  for (const Job& j : make_jobs(c)) {
    const auto a = run_arguments(c, j, "d");
    ASSERT_GE(a.size(), 2u);
    EXPECT_EQ(a[a.size() - 2], "--world-seed");
    EXPECT_EQ(a.back(), "7");  // every seed flies seed 7's world
    EXPECT_EQ(std::count(a.begin(), a.end(), std::string("--map")), 1);
  }
  const CampaignConfig back = parse_config(io::YamlNode::parse_string(config_to_yaml(c, "", ""), "campaign.yaml"));
  ASSERT_TRUE(back.world_seed);
  EXPECT_EQ(*back.world_seed, 7u);
  CampaignConfig other = c;
  other.world_seed.reset();
  const auto diff = config_differences(c, other);
  ASSERT_EQ(diff.size(), 1u);
  EXPECT_EQ(diff[0], "world_seed: 7 in the folder, (none) requested");
  // A folder written before world_seed existed (no key) reads as none.
  const CampaignConfig old = parse_config(io::YamlNode::parse_string(
      "scenario: tank-line\nseeds: 2\nseed_start: 1\nfaults: []\nduration_s: ~\nmap: \"\"\ncontroller: \"\"\n"
      "mcap: false\ndraw_current_max_m_s: ~\nperturbations: \"\"\n",
      "campaign.yaml"));
  EXPECT_FALSE(old.world_seed);
  const auto plain = run_arguments(two_fault_config(), make_jobs(two_fault_config())[0], "d");
  EXPECT_EQ(std::count(plain.begin(), plain.end(), std::string("--world-seed")), 0);
}

TEST(ShellQuote, BareWhenSafeSingleQuotedOtherwise) {
  EXPECT_EQ(shell_quote("no_tags@20+10,k=v"), "no_tags@20+10,k=v");
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(shell_quote("$HOME;rm"), "'$HOME;rm'");
}

// The emitted line, run by /bin/sh with /bin/echo standing in for netpen: the arguments arrive intact
// (blanks and a quote in the paths), the output goes to run.log, the exit code to exit_code.
TEST(JobShellLine, RunsUnderShWithEveryArgumentIntact) {
  const fs::path out = temp_dir("shell line") / "it's here";
  CampaignConfig c = two_fault_config();
  const Job job = make_jobs(c)[4];
  const fs::path dir = out / job.rel_dir;
  fs::create_directories(dir);
  { std::ofstream(dir / "stale.csv") << "old\n"; }
  const std::string line = job_shell_line("/bin/echo", c, job, out, 60);
  EXPECT_NE(line.find("timeout -k 30 60 /bin/echo run"), std::string::npos) << line;
  ASSERT_EQ(std::system(("/bin/sh -c " + shell_quote(line)).c_str()), 0) << line;
  EXPECT_FALSE(fs::exists(dir / "stale.csv")) << "the half-done folder is cleared first";
  EXPECT_EQ(io::read_file(dir / "exit_code"), "0\n");
  std::string expected;
  for (const auto& a : run_arguments(c, job, dir)) expected += (expected.empty() ? "" : " ") + a;
  EXPECT_EQ(io::read_file(dir / "run.log"), expected + "\n");
  // A failing command's exit code is recorded and returned.
  const std::string failing = job_shell_line("/bin/false", c, job, out, 60);
  const int st = std::system(("/bin/sh -c " + shell_quote(failing)).c_str());
  EXPECT_EQ(WEXITSTATUS(st), 1);
  EXPECT_EQ(io::read_file(dir / "exit_code"), "1\n");
  fs::remove_all(out.parent_path());
}

TEST(Sbatch, AnArrayOverTheLinesOfJobsTxt) {
  const std::string s = sbatch_script("/data/camp", 30, 3600);
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_NE(s.find("#SBATCH --array=1-30\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --time=0-01:02:00\n"), std::string::npos) << s;  // 3600 + 30 + 60 s, in minutes up
  EXPECT_NE(s.find("sed -n \"${SLURM_ARRAY_TASK_ID}p\" /data/camp/jobs.txt"), std::string::npos) << s;
  EXPECT_NE(s.find("eval \"$line\""), std::string::npos);
}

TEST(CampaignYaml, RoundTripsAndNamesEveryDifference) {
  const CampaignConfig c = two_fault_config();
  const std::string text = config_to_yaml(c, "0.1.0", "v0.1-3-gabc");
  const CampaignConfig back = parse_config(io::YamlNode::parse_string(text, "campaign.yaml"));
  EXPECT_TRUE(config_differences(c, back).empty());
  EXPECT_EQ(back.seeds, 3);
  EXPECT_EQ(back.seed_start, 5u);
  EXPECT_EQ(back.faults, c.faults);
  ASSERT_TRUE(back.duration_s);
  EXPECT_DOUBLE_EQ(*back.duration_s, 12.5);
  EXPECT_EQ(back.map, c.map);

  CampaignConfig other = c;
  other.seeds = 100;  // more seeds: the same campaign, extended
  other.mcap = true;
  EXPECT_TRUE(config_differences(c, other).empty());
  other.duration_s.reset();
  other.faults.pop_back();
  const auto d = config_differences(c, other);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "faults: no_tags@20+10;thruster_weak@30,thruster=2,scale=0.5 in the folder, no_tags@20+10 requested");
  EXPECT_EQ(d[1], "duration_s: 12.5 in the folder, (none) requested");

  CampaignConfig none;
  none.scenario = "x";
  none.seeds = 1;
  const CampaignConfig none_back = parse_config(io::YamlNode::parse_string(config_to_yaml(none, "", ""), "c.yaml"));
  EXPECT_FALSE(none_back.duration_s);
  EXPECT_TRUE(none_back.faults.empty());
  // A hand-edited file with a typo is a ConfigError naming the key, not a silently different campaign.
  EXPECT_THROW(parse_config(io::YamlNode::parse_string(text + "seedz: 4\n", "campaign.yaml")), io::ConfigError);
}

TEST(Resume, OnlyAFinishedSummarySkipsARun) {
  const fs::path out = temp_dir("resume");
  CampaignConfig c;
  c.scenario = "tank-line";
  c.seeds = 6;
  const auto jobs = make_jobs(c);
  const auto put = [&](int i, const std::string& file, const std::string& text) {
    fs::create_directories(out / jobs[i].rel_dir);
    io::write_file_atomic(out / jobs[i].rel_dir / file, text);
  };
  put(0, "summary.json", R"({"sim_time_s": 50.1, "fsm_final_state": "Done", "interrupted": false})");
  put(1, "summary.json", R"({"sim_time_s": 50.1, "fsm_final)");  // cut mid-write
  put(2, "summary.json", R"({"sim_time_s": 20.0, "interrupted": true})");
  put(3, "run.log", "survey ...\n");                                 // started, no summary
  put(4, "summary.json", R"({"fsm_final_state": "Done"})");          // no sim_time_s
  // jobs[5]: no folder at all
  const ResumePlan plan = plan_resume(out, jobs);
  ASSERT_EQ(plan.done.size(), 1u);
  EXPECT_EQ(plan.done[0].seed, 1u);
  ASSERT_EQ(plan.to_run.size(), 5u);
  EXPECT_EQ(plan.to_run[0].seed, 2u);
  EXPECT_EQ(plan.to_run[4].seed, 6u);
  clear_run_folder(out / jobs[3].rel_dir);
  EXPECT_TRUE(fs::is_empty(out / jobs[3].rel_dir));

  const auto targets = fresh_targets(out);
  ASSERT_EQ(targets.size(), 1u);
  EXPECT_EQ(targets[0], out / "runs");
  fs::remove_all(out);
}

}  // namespace
}  // namespace netpen::campaign
