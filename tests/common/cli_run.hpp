// Runs the real `netpen` binary for end-to-end CLI tests: NETPEN_BINARY from the environment, else
// the build's (the NETPEN_BINARY definition that netpen_add_test sets).
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

extern char** environ;

namespace netpen::testing_cli {

struct CliRun {
  int status = -1;
  std::string out;  // stdout and stderr together
};

inline std::string netpen_binary() {
  if (const char* env = std::getenv("NETPEN_BINARY")) return env;
  return NETPEN_BINARY;
}

// `netpen ARGS`, with the exit status (-1 if it did not exit normally) and all its output.
inline CliRun run_netpen(const std::string& args) {
  CliRun r;
  const std::string cmd = "'" + netpen_binary() + "' " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// Starts `netpen ARGS` without a shell, its stdout and stderr into the file `output`; returns its pid
// (-1 if it could not be started). The caller waits for it (waitpid) and bounds that wait.
inline pid_t spawn_netpen(const std::vector<std::string>& args, const std::string& output) {
  std::vector<std::string> a{netpen_binary()};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  if (posix_spawn(&pid, a[0].c_str(), &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

}  // namespace netpen::testing_cli
