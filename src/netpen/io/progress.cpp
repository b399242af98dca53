#include "netpen/io/progress.hpp"

#include <algorithm>

#include <unistd.h>

namespace netpen::io {

ProgressBar::ProgressBar(std::string label, double total, std::FILE* stream)
    : label_(std::move(label)),
      total_(total > 0 ? total : 1.0),
      stream_(stream),
      enabled_(stream != nullptr && ::isatty(::fileno(stream))),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(double done) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(100) && done < total_) return;
  last_draw_ = now;
  const double frac = std::clamp(done / total_, 0.0, 1.0);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = frac > 1e-6 ? elapsed * (1.0 - frac) / frac : 0.0;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(kWidth - filled), '.');
  std::fprintf(stream_, "\r%s [%s] %5.1f%%  elapsed %5.1fs  eta %5.1fs ", label_.c_str(), bar.c_str(), 100.0 * frac,
               elapsed, eta);
  std::fflush(stream_);
}

void ProgressBar::finish() {
  if (!enabled_ || finished_) return;
  update(total_);
  finished_ = true;
  std::fputc('\n', stream_);
  std::fflush(stream_);
}

}  // namespace netpen::io
