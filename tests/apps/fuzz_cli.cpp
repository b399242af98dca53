// A seeded fuzz of netpen's config loaders and command line, end to end (issue 19, "bad input end
// to end"). Each case copies config/ to a scratch folder, mutates one file of the tank-line
// scenario's tree (or one argument of a valid command line) and runs the real binary with a time
// limit. Every case must:
//   - exit normally (never a signal) within the limit (never a hang);
//   - exit 0 or with a documented code: 1 error, 2 configuration error, 3 geofence breach, or
//     CLI11's parse/validation codes (100..119);
//   - on exit 2, name the file it rejects as `FILE.yaml:LINE:` (or `FILE: file not found`...);
//   - on a mutation that can never be valid (a duplicate key, a second document, a map or list
//     where a scalar was, a non-finite CLI number), not exit 0;
//   - leave no `.NAME.tmp.PID` file behind.
// Bounded in count and time (NETPEN_FUZZ_CASES, default 240; NETPEN_FUZZ_SECONDS, default 50); the
// seed is NETPEN_FUZZ_SEED (default 19). A summary line gives the counts.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../common/cli_run.hpp"


namespace netpen {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v ? std::strtol(v, nullptr, 10) : fallback;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

struct Outcome {
  bool signalled = false;
  bool timed_out = false;
  int signal = 0;
  int code = -1;
  std::string output;  // stdout + stderr
};

Outcome run_bounded(const std::vector<std::string>& args, const fs::path& log, std::chrono::seconds limit) {
  Outcome o;
  const pid_t pid = testing_cli::spawn_netpen(args, log.string());
  if (pid < 0) {
    o.output = "spawn failed";
    return o;
  }
  const auto deadline = Clock::now() + limit;
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (Clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      o.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  o.output = slurp(log);
  if (!o.timed_out && WIFSIGNALED(status)) {
    o.signalled = true;
    o.signal = WTERMSIG(status);
  }
  if (WIFEXITED(status)) o.code = WEXITSTATUS(status);
  return o;
}

bool documented_code(int c) { return c == 0 || c == 1 || c == 2 || c == 3 || (c >= 100 && c < 120); }

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path().string());
  }
  return out;
}

// The files of tank-line's tree (relative to config/), mutated one at a time.
const std::vector<std::string> kFiles{
    "scenarios/tank-line.yaml",   "onboard/tank.yaml",           "worlds/tank.yaml",
    "vehicles/bluerov2.yaml",     "worlds/vehicles/bluerov2.yaml", "cameras/sim-640x480.yaml",
    "worlds/cameras/sim-640x480.yaml", "installations/bluerov2.yaml", "worlds/installations/bluerov2.yaml",
    "controllers/nfc-paper.yaml", "estimators/ekf.yaml",         "mapping/localizer.yaml",
    "mapping/map-builder.yaml"};

const std::vector<std::string> kScalars{"nan",   ".inf", "-.inf", "-1",   "0",    "1e308", "-1e308", "1e-320",
                                        "4",     "abc",  "~",     "''",   "true", "0x10", "2147483648",
                                        "99999999999999999999", "\"\\xff\\xfe\""};

struct Mutation {
  std::string text;
  std::string what;
  bool must_fail = false;  // no loader may accept it
};

// A "key: scalar" line: its indentation, key and value (comments dropped), or false.
bool scalar_entry(const std::string& line, std::string* indent, std::string* key, std::string* value) {
  static const std::regex re(R"(^(\s*(?:- )?)([A-Za-z_][A-Za-z0-9_]*):\s+([^#\[\{\s][^#]*?)\s*(#.*)?$)");
  std::smatch m;
  if (!std::regex_match(line, m, re)) return false;
  *indent = m[1];
  *key = m[2];
  *value = m[3];
  return true;
}

Mutation mutate(const std::string& text, std::mt19937_64& rng) {
  std::vector<std::string> lines = lines_of(text);
  std::vector<std::size_t> entries;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::string in, k, v;
    if (scalar_entry(lines[i], &in, &k, &v)) entries.push_back(i);
  }
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  const int kind = static_cast<int>(pick(8));
  Mutation m;
  if (entries.empty() || kind == 7) {  // truncate at a random byte
    const std::size_t n = pick(text.size());
    m.text = text.substr(0, n);
    m.what = "truncated at byte " + std::to_string(n);
    return m;
  }
  const std::size_t i = entries[pick(entries.size())];
  std::string indent, key, value;
  scalar_entry(lines[i], &indent, &key, &value);
  const std::string key_indent = indent.size() >= 2 && indent.substr(indent.size() - 2) == "- "
                                     ? std::string(indent.size(), ' ')
                                     : indent;
  switch (kind) {
    case 0:
    case 1: {  // a hostile scalar
      const std::string s = kScalars[pick(kScalars.size())];
      lines[i] = indent + key + ": " + s;
      m.what = "line " + std::to_string(i + 1) + ": " + key + ": " + s;
      break;
    }
    case 2:  // a map where a scalar was
      lines[i] = indent + key + ": {fuzz: 1}";
      m.what = "line " + std::to_string(i + 1) + ": " + key + " as a map";
      m.must_fail = true;
      break;
    case 3:  // a list where a scalar was
      lines[i] = indent + key + ": [" + value + ", " + value + "]";
      m.what = "line " + std::to_string(i + 1) + ": " + key + " as a list";
      m.must_fail = true;
      break;
    case 4:  // the key again, in the same map
      lines.insert(lines.begin() + static_cast<long>(i) + 1, key_indent + key + ": " + value);
      m.what = "line " + std::to_string(i + 1) + ": " + key + " duplicated";
      m.must_fail = true;
      break;
    case 5:  // the line deleted
      m.what = "line " + std::to_string(i + 1) + " (" + key + ") deleted";
      lines.erase(lines.begin() + static_cast<long>(i));
      break;
    default:  // a second document
      lines.push_back("---");
      lines.push_back(key + ": " + value);
      m.what = "a second document";
      m.must_fail = true;
      break;
  }
  m.text = join(lines);
  return m;
}

struct Tally {
  int cases = 0, exit0 = 0, clean_errors = 0, with_file_line = 0, must_fail = 0;
  std::map<int, int> codes;
  std::vector<std::string> findings;
};

// `option` empty: a config case (an exit 2 must name the file); else a command-line case (the
// message must name the option or the value).
void check(const Outcome& o, const std::string& what, bool must_fail, const std::string& option,
           const fs::path& out, Tally* t) {
  ++t->cases;
  ++t->codes[o.timed_out ? -2 : o.signalled ? -1 : o.code];
  auto finding = [&](const std::string& why) {
    t->findings.push_back(what + ": " + why + "\n" + o.output.substr(0, 600));
  };
  if (o.timed_out) return finding("hang (killed after the limit)");
  if (o.signalled) return finding("killed by signal " + std::to_string(o.signal));
  if (!documented_code(o.code)) return finding("undocumented exit code " + std::to_string(o.code));
  if (must_fail) ++t->must_fail;
  if (o.code == 0) {
    ++t->exit0;
    if (must_fail) finding("accepted silently (exit 0)");
  } else {
    ++t->clean_errors;
    static const std::regex file_line(R"([^\s:]+\.yaml:[0-9]+: )");
    static const std::regex names_file(R"([^\s:]+\.(yaml|csv|png|json): )");
    const bool has_line = std::regex_search(o.output, file_line);
    t->with_file_line += has_line;
    if (option.empty() && o.code == 2 && !has_line && !std::regex_search(o.output, names_file)) {
      finding("exit 2 without a file name");
    }
    if (!option.empty() && o.output.find(option) == std::string::npos &&
        o.output.find(what.substr(what.find('\'') + 1, what.rfind('\'') - what.find('\'') - 1)) == std::string::npos) {
      finding("a command-line error naming neither the option nor the value");
    }
    if (o.output.find("bad conversion") != std::string::npos) finding("yaml-cpp's bare 'bad conversion'");
    if (o.output.empty()) finding("non-zero exit without a message");
  }
  const auto tmp = temporaries(out);
  if (!tmp.empty()) finding("stray temporary " + tmp.front());
}

TEST(Fuzz, ConfigFilesAndCommandLine) {
  const long max_cases = env_long("NETPEN_FUZZ_CASES", 240);
  const auto budget = std::chrono::seconds(env_long("NETPEN_FUZZ_SECONDS", 50));
  std::mt19937_64 rng(static_cast<std::uint64_t>(env_long("NETPEN_FUZZ_SEED", 19)));
  const fs::path root = fs::temp_directory_path() / ("netpen_fuzz_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path pristine = root / "pristine";
  fs::copy(NETPEN_CONFIG_DIR, pristine, fs::copy_options::recursive);
  const auto t0 = Clock::now();
  Tally config, cli;

  // Config mutations: 3 of 4 cases. The command that loads the whole tree and runs briefly.
  for (long n = 0; n < max_cases && Clock::now() - t0 < budget; ++n) {
    const fs::path cfg = root / "config";
    const fs::path out = root / "out";
    fs::remove_all(cfg);
    fs::remove_all(out);
    if (n % 4 != 3) {
      fs::copy(pristine, cfg, fs::copy_options::recursive);
      const std::string file = kFiles[static_cast<std::size_t>(n) % kFiles.size()];
      const Mutation m = mutate(slurp(pristine / file), rng);
      std::ofstream(cfg / file, std::ios::binary) << m.text;
      // `plan` loads the whole scenario tree but the controller (read when a run starts); `run`
      // loads everything and flies 0.3 s; `plant` reads the vehicle file alone.
      const std::string scenario = (cfg / "scenarios/tank-line.yaml").string();
      std::vector<std::string> args{"run", "--scenario", scenario, "--true-map", "--no-plots", "--duration", "0.3",
                                    "--out", out.string()};
      if (file == "vehicles/bluerov2.yaml" && n % 2 == 0) {
        args = {"plant", "--vehicle", (cfg / file).string(), "--constant", "0.3,0,0,0,0,0", "--duration", "0.5",
                "--out", out.string()};
      } else if (file != "controllers/nfc-paper.yaml" && n % 2 == 0) {
        args = {"plan", "--scenario", scenario, "--out", out.string()};
      }
      const Outcome o = run_bounded(args, root / "log.txt", std::chrono::seconds(30));
      check(o, file + ": " + m.what, m.must_fail, "", out, &config);
      continue;
    }
    // Command-line mutations of valid invocations.
    static const std::vector<std::vector<std::string>> kValid{
        {"plant", "--constant", "0.2,0,0,0,0,0", "--duration", "0.5", "--rate-hz", "1000", "--log-rate-hz", "10",
         "--initial-depth", "1", "--current", "0,0,0"},
        {"plan", "--scenario", "tank-line", "--rate-hz", "5", "--launch", "1.3,0.85,0.1,0"},
        {"run", "--scenario", "tank-line", "--true-map", "--no-plots", "--duration", "0.3", "--seed", "3"},
        {"render", "--scenario", "tank-line", "--pose", "1.3 0.85 0.3 -90", "--yaw-rate", "5"},
    };
    static const std::vector<std::string> kArgs{"nan", "inf",  "-inf", "-1", "0",  "1e308", "", "abc",
                                                "1,2", "1e-9", "--",   "-5", "1 2", "NaN", "0x1p3"};
    std::vector<std::string> args = kValid[std::uniform_int_distribution<std::size_t>(0, kValid.size() - 1)(rng)];
    std::vector<std::size_t> values;
    for (std::size_t i = 1; i < args.size(); ++i) {
      if (args[i].rfind("--", 0) != 0 && i > 0 && args[i - 1].rfind("--", 0) == 0) values.push_back(i);
    }
    const std::size_t at = values[std::uniform_int_distribution<std::size_t>(0, values.size() - 1)(rng)];
    const std::string bad = kArgs[std::uniform_int_distribution<std::size_t>(0, kArgs.size() - 1)(rng)];
    std::string what = args[0] + " " + args[at - 1] + " '" + bad + "'";
    args[at] = bad;
    const bool non_finite = bad == "nan" || bad == "inf" || bad == "-inf" || bad == "NaN" || bad == "1e308";
    // A non-finite number is never valid; 1e308 only for options whose range is bounded (all but
    // a few free coordinates).
    const bool must_fail = non_finite && bad != "1e308";
    args.push_back("--out");
    args.push_back(args[0] == "render" ? (out / "r.png").string() : out.string());
    const Outcome o = run_bounded(args, root / "log.txt", std::chrono::seconds(30));
    check(o, what, must_fail, args[at - 1], out, &cli);
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  for (const auto* t : {&config, &cli}) {
    std::string codes;
    for (const auto& [c, k] : t->codes) {
      codes += " " + (c == -2 ? std::string("hang") : c == -1 ? std::string("signal") : std::to_string(c)) + ":" +
               std::to_string(k);
    }
    std::printf("fuzz %s: %d cases (%d must fail), %d exit 0, %d clean errors (%d with file:line), exit codes%s, "
                "%zu findings\n",
                t == &config ? "config" : "cli", t->cases, t->must_fail, t->exit0, t->clean_errors,
                t->with_file_line, codes.c_str(), t->findings.size());
    for (const auto& f : t->findings) ADD_FAILURE() << f;
  }
  std::printf("fuzz: %.1f s wall, seed %ld\n", wall_s, env_long("NETPEN_FUZZ_SEED", 19));
  EXPECT_GT(config.cases + cli.cases, 0);
  fs::remove_all(root);
}

}  // namespace
}  // namespace netpen
