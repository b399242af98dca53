#pragma once
// What every fuzz target shares: the error contract of netpen's readers, checked on each input.
// A reader may reject its input only with the exception it documents, whose message names the source;
// anything else (a yaml-cpp exception that escaped, std::out_of_range, std::bad_alloc, a crash) is a
// finding, and the target aborts so that libFuzzer saves the input.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace netpen::fuzz {

[[noreturn]] inline void finding(std::string_view what, std::string_view detail) {
  std::fprintf(stderr, "netpen fuzz finding: %.*s: %.*s\n", static_cast<int>(what.size()), what.data(),
               static_cast<int>(detail.size()), detail.data());
  std::abort();
}

// NETPEN_FUZZ_VERBOSE=1 prints every rejection (to see why a seed is refused: replay it).
inline void note_rejection(std::string_view message) {
  static const bool verbose = std::getenv("NETPEN_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %.*s\n", static_cast<int>(message.size()), message.data());
}

// A rejection message must start with the name of what was read ("file:line: key: what").
inline void check_names_source(std::string_view message, std::string_view source) {
  note_rejection(message);
  if (message.substr(0, source.size()) != source) finding("message does not name the source", message);
}

}  // namespace netpen::fuzz
