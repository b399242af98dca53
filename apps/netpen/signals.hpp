#pragma once
// Ctrl-C handling for long runs: the first SIGINT, SIGTERM or SIGHUP asks the run to stop at the
// next step (so the log is flushed and a partial summary written); a second one exits immediately
// (io::write_file_atomic holds these signals while it writes, so no temporary file is left).
#include <atomic>

namespace netpen::app {

const std::atomic<bool>* install_interrupt_handler();

}  // namespace netpen::app
