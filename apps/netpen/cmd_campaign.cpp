// netpen campaign: many `netpen run` processes (sets x seeds), resumable, aggregated into tables and
// plots (docs/campaign.md). The job list, resume rules and statistics live in src/netpen/campaign;
// this file parses the options, supervises the child processes and writes the outputs.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#include "commands.hpp"
#include "run_support.hpp"
#include "netpen/campaign/aggregate.hpp"
#include "netpen/campaign/jobs.hpp"
#include "netpen/campaign/plots.hpp"
#include "netpen/campaign/store.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/plot.hpp"
#include "netpen/io/progress.hpp"
#include "netpen/mission/scenario.hpp"
#include "signals.hpp"

#ifndef NETPEN_VERSION
#define NETPEN_VERSION "0.0.0"
#endif
#ifndef NETPEN_GIT_DESCRIBE
#define NETPEN_GIT_DESCRIBE ""
#endif

extern char** environ;

namespace netpen::app {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kTerminateGraceS = 10.0;  // SIGTERM, then SIGKILL after this long

std::string self_binary() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw CommandError("cannot find the netpen binary (/proc/self/exe): " + ec.message());
  return p.string();
}

fs::path absolute_if_file(const std::string& arg) {
  std::error_code ec;
  return fs::is_regular_file(arg, ec) ? fs::absolute(arg).lexically_normal() : fs::path(arg);
}

struct Child {
  pid_t pid = -1;
  campaign::Job job;
  fs::path dir;
  Clock::time_point start;
  std::optional<Clock::time_point> term_sent;
  bool timed_out = false;
  bool stopped = false;  // terminated because the campaign was interrupted
};

// `binary ARGS` in its own process group (a terminal's Ctrl-C reaches only the campaign, which then
// stops its children itself), stdin from /dev/null, stdout and stderr to DIR/run.log.
pid_t spawn_run(const std::string& binary, const std::vector<std::string>& args, const fs::path& dir) {
  std::vector<std::string> a{binary};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  const std::string log = (dir / "run.log").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults, empty;
  sigemptyset(&defaults);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) sigaddset(&defaults, s);
  sigemptyset(&empty);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &empty);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, a[0].c_str(), &fa, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw CommandError("cannot start " + binary + ": " + std::strerror(rc));
  return pid;
}

void clear_progress_line() {
  if (::isatty(STDERR_FILENO)) std::fputs("\r\033[K", stderr);
}

// Runs `to_run` with at most `jobs` children at a time. Returns false if interrupted.
bool run_jobs(const std::string& binary, const campaign::CampaignConfig& cfg, const std::vector<campaign::Job>& to_run,
              const fs::path& out, int jobs, double timeout_s, std::size_t* n_finished) {
  const std::atomic<int>* signals = install_counting_interrupt_handler();
  io::ProgressBar bar("campaign", static_cast<double>(to_run.size()));
  std::vector<Child> running;
  std::size_t next = 0, finished = 0;
  bool stopping = false, killing = false;
  while ((next < to_run.size() && !stopping) || !running.empty()) {
    const int n_signals = signals->load();
    if (n_signals >= 1 && !stopping) {
      stopping = true;
      clear_progress_line();
      std::fprintf(stderr, "campaign: interrupted: stopping %zu running run(s); finished runs are kept (run the same "
                           "command again to resume; a second Ctrl-C kills them at once)\n", running.size());
      for (Child& c : running) {
        c.stopped = true;
        if (!c.term_sent) {
          ::kill(-c.pid, SIGTERM);
          c.term_sent = Clock::now();
        }
      }
    }
    if (n_signals >= 2 && !killing) {
      killing = true;
      for (Child& c : running) ::kill(-c.pid, SIGKILL);
    }
    while (!stopping && running.size() < static_cast<std::size_t>(jobs) && next < to_run.size()) {
      const campaign::Job& j = to_run[next++];
      Child c;
      c.job = j;
      c.dir = out / j.rel_dir;
      try {
        campaign::clear_run_folder(c.dir);
        c.pid = spawn_run(binary, campaign::run_arguments(cfg, j, c.dir), c.dir);
      } catch (...) {  // leave no child running behind the error
        for (Child& r : running) ::kill(-r.pid, SIGKILL);
        for (Child& r : running) ::waitpid(r.pid, nullptr, 0);
        throw;
      }
      c.start = Clock::now();
      running.push_back(std::move(c));
    }
    const auto now = Clock::now();
    for (auto it = running.begin(); it != running.end();) {
      Child& c = *it;
      int status = 0;
      const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
      if (r == 0) {
        const double age_s = std::chrono::duration<double>(now - c.start).count();
        if (!c.term_sent && age_s > timeout_s) {
          c.timed_out = true;
          ::kill(-c.pid, SIGTERM);
          c.term_sent = now;
        } else if (c.term_sent && std::chrono::duration<double>(now - *c.term_sent).count() > kTerminateGraceS) {
          ::kill(-c.pid, SIGKILL);
        }
        ++it;
        continue;
      }
      int code = r < 0 ? 1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (c.timed_out) code = 124;
      else if (c.stopped) code = 130;
      campaign::write_exit_code(c.dir, code);
      ++finished;
      const campaign::RunRecord rec = campaign::classify_run(c.job, campaign::read_run_facts(c.dir, 3));
      const double wall_s = std::chrono::duration<double>(now - c.start).count();
      clear_progress_line();
      if (rec.status == campaign::RunStatus::kDone) {
        std::printf("[%zu/%zu] %s: %s after %.1f s simulated (%.1f s wall)\n", finished, to_run.size(),
                    c.job.rel_dir.c_str(), rec.summary.value("fsm_final_state", std::string("?")).c_str(),
                    rec.summary["sim_time_s"].get<double>(), wall_s);
      } else {
        std::printf("[%zu/%zu] %s: %s (%s) after %.1f s wall\n", finished, to_run.size(), c.job.rel_dir.c_str(),
                    campaign::to_string(rec.status), rec.problem.c_str(), wall_s);
      }
      bar.update(static_cast<double>(finished));
      it = running.erase(it);
    }
    if (!running.empty() || (next < to_run.size() && !stopping)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  bar.finish();
  *n_finished = finished;
  return !stopping;
}

void write_outputs(const campaign::CampaignConfig& cfg, const fs::path& out, bool plots) {
  const std::vector<campaign::Job> jobs = campaign::make_jobs(cfg);
  const campaign::CampaignAggregate agg = campaign::aggregate(cfg, campaign::scan_runs(out, jobs));
  io::write_file_atomic(out / "campaign.json", campaign::to_json(agg).dump(2) + "\n");
  const std::string md = campaign::to_markdown(agg);
  io::write_file_atomic(out / "campaign.md", md);
  if (plots) {
    fs::create_directories(out / "plots");
    for (const campaign::CampaignFigure& f : campaign::campaign_figures(agg)) {
      std::string error;
      const fs::path png = out / "plots" / (f.name + ".png");
      const bool ok = f.panels.size() == 1
                          ? io::render_plot(f.panels.front(), png, &error)
                          : io::render_stacked_plots(f.panels, png, 1000, 380 * static_cast<int>(f.panels.size()), &error);
      if (!ok) std::fprintf(stderr, "campaign: plot %s not drawn: %s\n", png.c_str(), error.c_str());
    }
  }
  // The outcome table on the terminal; the rest is in campaign.md.
  const auto errors_at = md.find("\n## Errors");
  std::printf("%s", md.substr(0, errors_at).c_str());
  int problems = 0;
  for (const auto& s : agg.sets) problems += static_cast<int>(s.problems.size());
  std::printf("\noutputs: %s/{campaign.json,campaign.md%s}%s\n", out.c_str(), plots ? ",plots/" : "",
              problems ? (" - " + std::to_string(problems) + " run(s) not done, listed in campaign.md").c_str() : "");
}

}  // namespace

void register_campaign(CLI::App& app) {
  struct Opts {
    std::string scenario;
    int seeds = 0;
    std::uint64_t seed_start = 1;
    std::string faults;
    int jobs = 0;
    std::optional<double> duration;
    std::string map;
    std::string controller;
    std::string out;
    std::string emit_jobs;
    bool resume = true;
    bool fresh = false;
    bool aggregate_only = false;
    bool no_plots = false;
    bool mcap = false;
    double run_timeout_s = 3600.0;
    std::optional<double> draw_current;
    std::string perturbations;
    std::optional<std::uint64_t> world_seed;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "campaign", "Run many missions (sets x seeds, one `netpen run` process each), resumably, and aggregate them.");
  sub->add_option("--scenario", o->scenario, "scenario name (config/scenarios/NAME.yaml) or file");
  sub->add_option("--seeds", o->seeds, "seeds per set")->check(CLI::Range(1, 1000000));
  sub->add_option("--seed-start", o->seed_start, "first seed (default 1)");
  sub->add_option("--faults", o->faults,
                  "';'-separated fault SPECs (NAME@START[+DURATION][,KEY=VALUE]...), each its own set beside the "
                  "no-fault baseline, passed to `netpen run --fault`");
  sub->add_option("--jobs", o->jobs, "concurrent runs (default: the number of cores)")->check(CLI::Range(1, 4096));
  sub->add_option("--duration", o->duration, "simulated time limit per run in s (default: the scenario's)")
      ->check(kFinite)->check(CLI::PositiveNumber);
  sub->add_option("--map", o->map,
                  "tag map for every run (default: the scenario's, else each run flies its own survey first)");
  sub->add_option("--controller", o->controller, "nfc | pid | ... | FILE (default: the scenario's)");
  sub->add_option("--out", o->out, "campaign folder")->required();
  sub->add_option("--emit-jobs", o->emit_jobs,
                  "write the job list instead of running it: gnu-parallel (DIR/jobs.txt) or slurm (also "
                  "DIR/campaign.sbatch)")
      ->check(CLI::IsMember({"gnu-parallel", "slurm"}));
  sub->add_option("--run-timeout-s", o->run_timeout_s,
                  "wall-time limit of one run; then SIGTERM, SIGKILL 10 s later, recorded as timeout (default 3600)")
      ->check(kFinite)->check(CLI::PositiveNumber);
  auto* resume = sub->add_flag("--resume", o->resume, "skip runs with a finished summary.json (the default)");
  sub->add_flag("--fresh", o->fresh, "remove this campaign's runs and outputs first (prints what it removes)")
      ->excludes(resume);
  sub->add_flag("--aggregate-only", o->aggregate_only,
                "run nothing: aggregate the runs in DIR (after GNU parallel or Slurm ran jobs.txt)");
  sub->add_flag("--no-plots", o->no_plots, "skip the PNG plots");
  sub->add_option("--draw-current", o->draw_current,
                  "per seed, replace the world's mean current by one drawn uniformly: speed in [0, MAX_M_S], direction "
                  "in [0, 360) deg (the same for a seed in every set; passed as `netpen run --current-mean`)")
      ->check(kFinite)->check(CLI::Range(0.0, 5.0));
  sub->add_flag("--mcap", o->mcap, "keep each run's run.mcap (default: runs get --no-mcap)");
  sub->add_option("--perturbations", o->perturbations,
                  std::string(kPerturbationsHelp) + " (passed to every run as `netpen run --perturbations`)");
  sub->add_option("--world-seed", o->world_seed,
                  "with --map: every run's true world is this seed's draw (the perturbations of the world whose survey "
                  "built the map: one cage mapped once, flown under each seed's noise and current; passed as "
                  "`netpen run --world-seed`)")
      ->needs("--map");
  sub->callback([o] {
    const fs::path out = fs::absolute(o->out).lexically_normal();
    if (o->fresh && o->aggregate_only) throw CommandError("--fresh and --aggregate-only exclude each other", 2);
    if (o->fresh) {
      for (const fs::path& p : campaign::fresh_targets(out)) {
        std::printf("fresh: removing %s\n", p.c_str());
        fs::remove_all(p);
      }
    }
    const std::optional<campaign::CampaignConfig> recorded = campaign::read_config(out);
    campaign::CampaignConfig cfg;
    if (o->aggregate_only && o->scenario.empty()) {
      if (!recorded) throw CommandError(out.string() + "/campaign.yaml: not found; is this a campaign folder?", 2);
      cfg = *recorded;
      if (o->seeds > 0) cfg.seeds = o->seeds;
    } else {
      if (o->scenario.empty()) throw CommandError("--scenario is required (except with --aggregate-only)", 2);
      if (o->seeds < 1) throw CommandError("--seeds is required (except with --aggregate-only)", 2);
      mission::Scenario sc = mission::load_scenario(o->scenario);  // bad config fails here, not in N runs
      apply_perturbation_option(sc, o->perturbations);                // and a bad --perturbations too
      cfg.scenario = absolute_if_file(o->scenario).string();
      cfg.seeds = o->seeds;
      cfg.seed_start = o->seed_start;
      try {
        cfg.faults = campaign::parse_fault_list(o->faults);
      } catch (const std::invalid_argument& e) {
        throw CommandError(e.what(), 2);
      }
      cfg.duration_s = o->duration;
      if (!o->map.empty()) {
        if (!fs::is_regular_file(o->map)) throw CommandError(o->map + ": tag map not found", 2);
        cfg.map = fs::absolute(o->map).lexically_normal().string();
      }
      cfg.mcap = o->mcap;
      cfg.draw_current_max_m_s = o->draw_current;
      cfg.perturbations = o->perturbations;
      cfg.world_seed = o->world_seed;
      cfg.controller = o->controller.empty() ? std::string() : absolute_if_file(o->controller).string();
      if (recorded) {
        const auto diff = campaign::config_differences(*recorded, cfg);
        if (!diff.empty()) {
          std::string msg = out.string() + "/campaign.yaml: this folder holds a different campaign; its runs cannot be "
                                           "resumed with this one:";
          for (const auto& d : diff) msg += "\n  " + d;
          throw CommandError(msg + "\n(use another --out, or --fresh to remove its runs)", 2);
        }
      } else if (fs::exists(out / "runs")) {
        throw CommandError(out.string() + "/runs exists but " + out.string() +
                               "/campaign.yaml does not: not resuming into a folder of unknown config (use --fresh)", 2);
      }
    }
    const std::vector<campaign::Job> jobs = campaign::make_jobs(cfg);
    if (o->aggregate_only) {
      write_outputs(cfg, out, !o->no_plots);
      return;
    }
    campaign::write_config(out, cfg, NETPEN_VERSION, NETPEN_GIT_DESCRIBE);
    const campaign::ResumePlan plan = campaign::plan_resume(out, jobs);
    const std::string binary = self_binary();
    if (!o->emit_jobs.empty()) {
      std::string lines;
      for (const auto& j : plan.to_run) lines += campaign::job_shell_line(binary, cfg, j, out, o->run_timeout_s) + "\n";
      io::write_file_atomic(out / "jobs.txt", lines);
      std::printf("jobs: %zu run(s) in %s/jobs.txt (%zu of %zu already finished, not listed)\n", plan.to_run.size(),
                  out.c_str(), plan.done.size(), jobs.size());
      if (o->emit_jobs == "slurm") {
        if (plan.to_run.empty()) {
          std::printf("nothing to submit\n");
        } else {
          fs::create_directories(out / "slurm");
          io::write_file_atomic(out / "campaign.sbatch", campaign::sbatch_script(out, plan.to_run.size(), o->run_timeout_s));
          std::printf("submit:    sbatch %s\n", campaign::shell_quote((out / "campaign.sbatch").string()).c_str());
        }
      } else {
        std::printf("run:       parallel --jobs %u < %s\n", std::max(1u, std::thread::hardware_concurrency()),
                    campaign::shell_quote((out / "jobs.txt").string()).c_str());
      }
      std::printf("aggregate: %s campaign --aggregate-only --out %s\n", campaign::shell_quote(binary).c_str(),
                  campaign::shell_quote(out.string()).c_str());
      return;
    }
    const int n_jobs = o->jobs > 0 ? o->jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    std::printf("campaign: %zu set(s) x %d seed(s) = %zu runs in %s; %zu finished (skipped), %zu to run, %d at a time\n",
                campaign::make_sets(cfg).size(), cfg.seeds, jobs.size(), out.c_str(), plan.done.size(),
                plan.to_run.size(), n_jobs);
    const auto t0 = Clock::now();
    std::size_t n_finished = 0;
    const bool complete = run_jobs(binary, cfg, plan.to_run, out, n_jobs, o->run_timeout_s, &n_finished);
    std::printf("campaign: %zu of %zu run(s) ended in %.1f s wall\n", n_finished, plan.to_run.size(),
                std::chrono::duration<double>(Clock::now() - t0).count());
    write_outputs(cfg, out, !o->no_plots);
    if (!complete) throw CommandError("interrupted: finished runs kept in " + out.string() + "/runs; run again to resume", 130);
  });
}

}  // namespace netpen::app
