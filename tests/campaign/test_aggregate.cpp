// Classification of run folders and the per-set aggregation, on hand-made summaries whose figures
// are chosen so that every table entry can be computed by hand.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "netpen/campaign/aggregate.hpp"
#include "netpen/campaign/plots.hpp"

namespace netpen::campaign {
namespace {
using nlohmann::json;

RunFacts facts(std::optional<std::string> summary, std::optional<std::string> exit_code, std::string log = "") {
  RunFacts f;
  f.folder_exists = true;
  f.summary_text = std::move(summary);
  f.exit_code_text = std::move(exit_code);
  f.log_tail = std::move(log);
  return f;
}

const std::string kDone = R"({"sim_time_s": 50, "fsm_final_state": "Done", "interrupted": false})";

TEST(Classify, TheRulesInOrder) {
  const Job j{"baseline", std::nullopt, 1, "runs/baseline/seed-1"};
  EXPECT_EQ(classify_run(j, facts(kDone, "0\n")).status, RunStatus::kDone);
  EXPECT_EQ(classify_run(j, facts(kDone, std::nullopt)).status, RunStatus::kDone);  // GNU parallel without exit_code
  EXPECT_EQ(classify_run(j, facts(kDone, "124\n")).status, RunStatus::kTimeout);
  EXPECT_EQ(classify_run(j, facts(std::nullopt, "124")).status, RunStatus::kTimeout);
  EXPECT_EQ(classify_run(j, facts(R"({"sim_time_s": 3, "interrupted": true})", "130")).status,
            RunStatus::kInterrupted);
  EXPECT_EQ(classify_run(j, facts(std::nullopt, "130")).status, RunStatus::kInterrupted);
  const RunRecord failed = classify_run(j, facts(std::nullopt, "2\n", "netpen: configuration error: x\n"));
  EXPECT_EQ(failed.status, RunStatus::kFailed);
  ASSERT_TRUE(failed.exit_code);
  EXPECT_EQ(*failed.exit_code, 2);
  EXPECT_EQ(failed.problem, "exit code 2, no summary.json");
  EXPECT_EQ(failed.log_tail, "netpen: configuration error: x\n");
  EXPECT_EQ(classify_run(j, facts(R"({"sim_time_s": 5)", std::nullopt)).status, RunStatus::kFailed);  // half-written
  EXPECT_EQ(classify_run(j, facts(std::nullopt, "banana")).status, RunStatus::kFailed);
  EXPECT_EQ(classify_run(j, facts(std::nullopt, std::nullopt)).status, RunStatus::kMissing);
  EXPECT_EQ(classify_run(j, RunFacts{}).problem, "not run");
}

json summary(const std::string& state, double mae_x, double min_net, int net_steps) {
  return {{"sim_time_s", 50.0}, {"fsm_final_state", state}, {"interrupted", false},
          {"mae_x_m", mae_x}, {"mae_z_m", 2 * mae_x}, {"mae_yaw_rad", 0.01}, {"localization_rmse_m", mae_x / 2},
          {"errors", {{"samples", 400}}}, {"min_net_distance_m", min_net},
          {"contacts", {{"steps", 10 + net_steps}, {"by_surface", net_steps ? json{{"water_surface", 10}, {"net", net_steps}}
                                                                          : json{{"water_surface", 10}}}}},
          {"timing", {{"wall_time_s", 12.0}}}};
}

RunRecord done(const std::string& set, std::uint64_t seed, json s) {
  RunRecord r;
  r.job = {set, std::nullopt, seed, "runs/" + set + "/seed-" + std::to_string(seed)};
  r.status = RunStatus::kDone;
  r.summary = std::move(s);
  return r;
}

TEST(Aggregate, OutcomesContactsDistancesAndErrorPercentiles) {
  CampaignConfig c;
  c.scenario = "tank-line";
  c.seeds = 6;
  std::vector<RunRecord> rs{done("baseline", 1, summary("Done", 0.001, 0.50, 0)),
                            done("baseline", 2, summary("Done", 0.004, 0.40, 0)),
                            done("baseline", 3, summary("Hold", 0.002, 0.10, 7)),
                            done("baseline", 4, summary("Return", 0.003, 0.30, 2))};
  json no_scored = summary("Abort", 0.0, -1.0, 0);  // no scored steps, no distance: neither is a figure
  no_scored["errors"]["samples"] = 0;
  rs.push_back(done("baseline", 5, no_scored));
  RunRecord failed;
  failed.job = {"baseline", std::nullopt, 6, "runs/baseline/seed-6"};
  failed.status = RunStatus::kFailed;
  failed.exit_code = 139;
  failed.problem = "exit code 139, no summary.json";
  failed.log_tail = "Segmentation fault\n";
  rs.push_back(failed);

  const CampaignAggregate a = aggregate(c, rs);
  ASSERT_EQ(a.sets.size(), 1u);
  const json j = to_json(a)["sets"][0];
  EXPECT_EQ(j["runs"], 6);
  EXPECT_EQ(j["outcomes"]["Done"], 2);
  EXPECT_EQ(j["outcomes"]["Hold"], 1);
  EXPECT_EQ(j["outcomes"]["Abort"], 1);
  EXPECT_EQ(j["outcomes"]["other"], 1);  // Return
  EXPECT_EQ(j["outcomes"]["failed"], 1);
  EXPECT_EQ(j["net_contacts"]["runs_with_any"], 2);
  EXPECT_EQ(j["net_contacts"]["steps"], 9);
  EXPECT_EQ(j["contact_steps_by_surface"]["water_surface"], 50);
  // min net distance over 0.10 0.30 0.40 0.50 (the -1 is "none"): p5 h = 0.15 -> 0.10 + 0.15 * 0.20.
  EXPECT_EQ(j["min_net_distance_m"]["n"], 4);
  EXPECT_DOUBLE_EQ(j["min_net_distance_m"]["min"].get<double>(), 0.10);
  EXPECT_DOUBLE_EQ(j["min_net_distance_m"]["p5"].get<double>(), 0.13);
  EXPECT_DOUBLE_EQ(j["min_net_distance_m"]["median"].get<double>(), 0.35);
  // MAE x over 0.001..0.004 (run 5 has no scored steps): p95 h = 2.85 -> 0.003 + 0.85 * 0.001.
  const json& ex = j["errors"]["mae_x_m"];
  EXPECT_EQ(ex["n"], 4);
  EXPECT_NEAR(ex["p50"].get<double>(), 0.0025, 1e-15);
  EXPECT_NEAR(ex["p95"].get<double>(), 0.00385, 1e-15);
  EXPECT_NEAR(ex["max"].get<double>(), 0.004, 1e-15);
  EXPECT_EQ(j["errors"]["localization_rmse_m"]["n"], 5);  // not a per-scored-step figure: run 5 counts
  ASSERT_EQ(j["problems"].size(), 1u);
  EXPECT_EQ(j["problems"][0]["exit_code"], 139);
  EXPECT_EQ(j["problems"][0]["log_tail"], "Segmentation fault\n");

  const std::string md = to_markdown(a);
  EXPECT_NE(md.find("| baseline | 6 | 2 | 1 | 1 | 1 | 1 | 0 | 0 | 0 | 2 | 9 | 0.100 / 0.130 / 0.350 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("`runs/baseline/seed-6`: failed, exit code 139"), std::string::npos) << md;
  EXPECT_NE(md.find("  Segmentation fault"), std::string::npos) << md;
  EXPECT_EQ(md.find("## Faults"), std::string::npos);
}

json fault_row(bool survived, std::optional<double> recovered, double peak) {
  return {{"name", "no_tags"}, {"spec", "no_tags@20+10"}, {"start_s", 20.0}, {"end_s", 30.0}, {"params", json::object()},
          {"fsm_reaction", {{{"t_s", 21.0}, {"from", "FollowNet"}, {"to", "Hold"}, {"reason", "lost"}},
                            {{"t_s", 31.0}, {"from", "Hold"}, {"to", "FollowNet"}, {"reason", "back"}}}},
          {"peak_position_error_m", peak}, {"peak_net_distance_error_m", peak / 2},
          {"recovered_s", recovered ? json(*recovered) : json(nullptr)}, {"survived", survived}};
}

TEST(Aggregate, FaultRowsSurvivalPeaksRecoveryAndReactions) {
  CampaignConfig c;
  c.scenario = "tank-line";
  c.seeds = 3;
  c.faults = {"no_tags@20+10"};
  std::vector<RunRecord> rs;
  const std::string set = make_sets(c)[1].name;
  for (int i = 0; i < 3; ++i) {
    json s = summary("Done", 0.002, 0.4, 0);
    s["outcome"] = i == 2 ? "Abort" : "Done";  // `outcome` wins over fsm_final_state
    s["faults"] = json::array({fault_row(i != 2, i == 2 ? std::nullopt : std::optional<double>(1.0 + 2 * i), 0.1 * (i + 1))});
    RunRecord r = done(set, i + 1, s);
    r.job.fault_spec = c.faults[0];
    rs.push_back(r);
  }
  const CampaignAggregate a = aggregate(c, rs);
  ASSERT_EQ(a.sets.size(), 2u);
  EXPECT_EQ(a.sets[0].runs, 0);  // the baseline has no records here
  const json j = to_json(a)["sets"][1];
  EXPECT_EQ(j["fault"], "no_tags@20+10");
  EXPECT_EQ(j["outcomes"]["Done"], 2);
  EXPECT_EQ(j["outcomes"]["Abort"], 1);
  ASSERT_EQ(j["faults"].size(), 1u);
  const json& f = j["faults"][0];
  EXPECT_EQ(f["runs"], 3);
  EXPECT_NEAR(f["survived_fraction"].get<double>(), 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(f["peak_position_error_m"]["p50"].get<double>(), 0.2, 1e-15);
  EXPECT_NEAR(f["peak_position_error_m"]["max"].get<double>(), 0.3, 1e-15);
  EXPECT_EQ(f["recovered_s"]["recovered"], 2);
  EXPECT_EQ(f["recovered_s"]["not_recovered"], 1);
  EXPECT_DOUBLE_EQ(f["recovered_s"]["p50"].get<double>(), 2.0);  // of 1 and 3
  EXPECT_DOUBLE_EQ(f["recovered_s"]["max"].get<double>(), 3.0);
  EXPECT_EQ(f["fsm_reactions"]["FollowNet->Hold"], 3);
  EXPECT_EQ(f["fsm_reactions"]["Hold->FollowNet"], 3);
  EXPECT_TRUE(to_json(a)["sets"][0]["errors"]["mae_x_m"]["p50"].is_null());

  const std::string md = to_markdown(a);
  EXPECT_NE(md.find("| fault-1_no_tags_20+10 | `no_tags@20+10` | 3 | 2/3 | 0.2000 / 0.2900 / 0.3000 | 2/3 | 2.00 / 2.90 / 3.00 | "
                    "FollowNet->Hold 3, Hold->FollowNet 3 |"),
            std::string::npos)
      << md;

  const auto figs = campaign_figures(a);
  ASSERT_EQ(figs.size(), 4u);
  EXPECT_EQ(figs[3].name, "recovery");
  ASSERT_EQ(figs[3].panels.size(), 1u);
  EXPECT_EQ(figs[3].panels[0].series[0].rows.size(), 2u);  // the two recovered runs
  EXPECT_EQ(figs[0].panels.size(), kErrorMetrics.size());
}

}  // namespace
}  // namespace netpen::campaign
