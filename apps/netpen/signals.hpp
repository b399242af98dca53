#pragma once
// Ctrl-C handling for long runs: the first SIGINT asks the run to stop at the next step (so the
// log is flushed and a partial summary written); a second one exits immediately.
#include <atomic>

namespace netpen::app {

const std::atomic<bool>* install_interrupt_handler();

}  // namespace netpen::app
