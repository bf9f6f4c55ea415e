#include "stop_signals.hpp"

#include <csignal>

namespace debrislab::app {
namespace {

std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler may only touch lock-free atomics");

extern "C" void record_signal(int signal) {
  received.store(signal);
  std::signal(signal, SIG_DFL);  // a second one is not caught
}

}  // namespace

void catch_stop_signals() {
  struct sigaction action = {};
  action.sa_handler = record_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // writes and waits under way are not cut short
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

const std::atomic<int>* stop_signal() {
  return &received;
}

}  // namespace debrislab::app
