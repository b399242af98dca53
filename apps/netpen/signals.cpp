#include "signals.hpp"

#include <csignal>
#include <cstdlib>

namespace netpen::app {
namespace {
// The process-wide flags a signal handler may touch.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signals{0};  // the counting handler's (a process installs one handler or the other)

extern "C" void on_sigint(int) {
  if (g_stop.exchange(true)) std::_Exit(130);
}
extern "C" void on_signal_count(int) { g_signals.fetch_add(1); }
}  // namespace

const std::atomic<bool>* install_interrupt_handler() {
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  std::signal(SIGHUP, on_sigint);  // a closed terminal or ssh session: stop as for Ctrl-C
  return &g_stop;
}

const std::atomic<int>* install_counting_interrupt_handler() {
  std::signal(SIGINT, on_signal_count);
  std::signal(SIGTERM, on_signal_count);
  std::signal(SIGHUP, on_signal_count);
  return &g_signals;
}

}  // namespace netpen::app
