#pragma once
// Ctrl-C handling for long runs: the first SIGINT, SIGTERM or SIGHUP asks the run to stop at the
// next step (so the log is flushed and a partial summary written); a second one exits immediately
// (io::write_file_atomic holds these signals while it writes, so no temporary file is left).
#include <atomic>

namespace netpen::app {

const std::atomic<bool>* install_interrupt_handler();

// For a supervisor of child processes (`netpen campaign`): counts SIGINT, SIGTERM and SIGHUP and
// never exits by itself, so the caller can stop its children first (a first signal: terminate them;
// a second: kill them) and keep the finished results.
const std::atomic<int>* install_counting_interrupt_handler();

}  // namespace netpen::app
