#pragma once
// A terminal progress bar with ETA. It draws only when the stream is a terminal, so logs and CI
// output stay clean. It reads the wall clock, which is fine here: io is an edge, not a component.
#include <chrono>
#include <cstdio>
#include <string>

namespace netpen::io {

class ProgressBar {
 public:
  ProgressBar(std::string label, double total, std::FILE* stream = stderr);
  ~ProgressBar();
  void update(double done);  // redraws at most ~10 times per second
  void finish();

 private:
  std::string label_;
  double total_;
  std::FILE* stream_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace netpen::io
