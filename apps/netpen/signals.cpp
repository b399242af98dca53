#include "signals.hpp"

#include <csignal>
#include <cstdlib>

namespace netpen::app {
namespace {
std::atomic<bool> g_stop{false};  // the one process-wide flag a signal handler may touch

extern "C" void on_sigint(int) {
  if (g_stop.exchange(true)) std::_Exit(130);
}
}  // namespace

const std::atomic<bool>* install_interrupt_handler() {
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  std::signal(SIGHUP, on_sigint);  // a closed terminal or ssh session: stop as for Ctrl-C
  return &g_stop;
}

}  // namespace netpen::app
