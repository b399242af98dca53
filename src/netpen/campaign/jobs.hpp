#pragma once
// The job list of a campaign: sets (the no-fault baseline plus one set per fault SPEC) x seeds, one
// `netpen run` process per job in DIR/runs/SET/seed-K/. Also the job list as shell lines (GNU
// parallel, a Slurm array) and the campaign's own configuration (DIR/campaign.yaml), which a resumed
// campaign must match. Plain functions: no I/O here (store.hpp reads and writes the folder).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "netpen/io/yaml_node.hpp"

namespace netpen::campaign {

struct CampaignConfig {
  std::string scenario;             // a scenario name, or an absolute file path (`netpen run --scenario`)
  int seeds = 0;                    // seeds per set: seed_start .. seed_start + seeds - 1
  std::uint64_t seed_start = 1;
  std::vector<std::string> faults;  // fault SPECs (NAME@START[+DURATION][,KEY=VALUE]...), one set each
  std::optional<double> duration_s;  // `netpen run --duration`; none = the scenario's
  std::string map;                  // absolute tag-map path, or empty (the scenario's map, else each run surveys)
  std::string controller;           // `netpen run --controller`; empty = the scenario's
  bool mcap = false;                // keep each run's run.mcap (else `--no-mcap`: ~35 MB a tank-line run)
  // Per seed, the world's mean current is drawn: speed uniform in [0, max], direction uniform in
  // [0, 360) (drawn_current); none = the world's own current.
  std::optional<double> draw_current_max_m_s;
  // Passed to every run as `--perturbations` (the honest twin's effects); empty = not passed.
  std::string perturbations;
  // With `map`: every run's true world is this seed's draw (`netpen run --world-seed`), the world whose
  // survey built the map: one cage, mapped once, flown under each seed's noise and current. None = each
  // run draws its own world (with perturbations, a world the map was not built in).
  std::optional<std::uint64_t> world_seed;
};

// The current drawn for a seed: {speed m/s, direction deg toward}, a deterministic function of the
// seed alone (splitmix64), so every set of a campaign and every resume flies the same currents.
struct DrawnCurrent {
  double speed_m_s = 0.0;
  double direction_deg = 0.0;
};
DrawnCurrent drawn_current(std::uint64_t seed, double max_speed_m_s);

struct RunSet {
  std::string name;                       // "baseline", or "fault-K_SPEC" (K from 1; SPEC made file-name safe)
  std::optional<std::string> fault_spec;  // none for the baseline
};

struct Job {
  std::string set;
  std::optional<std::string> fault_spec;
  std::uint64_t seed = 0;
  std::filesystem::path rel_dir;  // runs/SET/seed-K, relative to the campaign folder
};

// Splits a `;`-separated list of fault SPECs, trimming blanks around each. Throws std::invalid_argument
// for an empty item, a SPEC with blanks or a quote inside, or a SPEC given twice.
std::vector<std::string> parse_fault_list(const std::string& text);

// The set name of the index-th fault (index from 1): "fault-INDEX_" + SPEC with every character other
// than [A-Za-z0-9._+=-] replaced by '_'. The index keeps names unique; the tail keeps them readable.
std::string fault_set_name(std::size_t index, const std::string& spec);

// Baseline first, then the faults in the order given.
std::vector<RunSet> make_sets(const CampaignConfig& config);

// Set-major: every seed of the baseline, then every seed of the first fault, ...
std::vector<Job> make_jobs(const CampaignConfig& config);

// The arguments after the binary: run --scenario S --seed K --out RUN_DIR --no-plots [--map M]
// [--duration D] [--controller C] [--no-mcap] [--fault SPEC] [--current-mean S@D] [--perturbations SEL]
// [--world-seed W].
std::vector<std::string> run_arguments(const CampaignConfig& config, const Job& job,
                                       const std::filesystem::path& run_dir);

// POSIX shell single quoting; a word of only [A-Za-z0-9_./:=@+,-] is left bare.
std::string shell_quote(const std::string& word);

// One self-contained shell line per job for GNU parallel or a Slurm array: it clears the run folder,
// runs `netpen run` under coreutils `timeout` (exit code 124 on a timeout), sends its output to
// run.log, records the exit code in the folder's `exit_code` file and exits with it.
std::string job_shell_line(const std::string& binary, const CampaignConfig& config, const Job& job,
                           const std::filesystem::path& out_dir, double run_timeout_s);

// A Slurm batch script: an array of n_jobs tasks, task i running line i of out_dir/jobs.txt.
std::string sbatch_script(const std::filesystem::path& out_dir, std::size_t n_jobs, double run_timeout_s);

// DIR/campaign.yaml: the config plus provenance (netpen's version, the git description the build was
// configured at). parse_config reads it back strictly (file:line: key: message on bad input).
std::string config_to_yaml(const CampaignConfig& config, const std::string& netpen_version,
                           const std::string& git_describe);
CampaignConfig parse_config(const io::YamlNode& node);

// What makes a folder's runs incomparable with the requested campaign: one line per differing key
// ("duration_s: 12 in the folder, 20 requested"). The seeds may differ (runs are kept per seed, so a
// campaign can be extended to more seeds), and so may `mcap` (it changes no result); everything else
// must match.
std::vector<std::string> config_differences(const CampaignConfig& recorded, const CampaignConfig& requested);

}  // namespace netpen::campaign
