// SIGINT and SIGTERM end a run cleanly: the handler only records the signal, the run driver sees it after the
// step under way, writes a checkpoint and the XDMF sidecar and stops (sim::Interrupted); main() says how to
// resume and exits with 128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM). A second signal of the
// same kind while the first is handled kills the process at once (the default action), for a user who does
// not want to wait.
#pragma once

#include <atomic>

namespace debrislab::app {

/// Installs the handlers; call once, before a run starts.
void catch_stop_signals();

/// The signal received (0: none), for sim::RunOptions::stop_signal.
const std::atomic<int>* stop_signal();

}  // namespace debrislab::app
