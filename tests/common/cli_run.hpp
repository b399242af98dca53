// Runs the real `netpen` binary for end-to-end CLI tests: NETPEN_BINARY from the environment, else
// the build's (the NETPEN_BINARY definition that netpen_add_test sets).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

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

}  // namespace netpen::testing_cli
