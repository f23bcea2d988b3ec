#include "softpinch/io/interrupt.hpp"

#include <atomic>
#include <csignal>
#include <cstring>

#include <unistd.h>

namespace softpinch::io {

namespace {

// Lock-free atomics are async-signal-safe, and the study's threads poll the same flag.
std::atomic<int> g_signal{0};
std::atomic<bool> g_end_at_once{false};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free);

extern "C" void on_interrupt(int sig) {
  int expected = 0;
  g_signal.compare_exchange_strong(expected, sig);
  if (g_end_at_once.load()) {
    static constexpr char line[] = "\n";
    (void)!::write(STDERR_FILENO, kInterruptedMessage, std::strlen(kInterruptedMessage));
    (void)!::write(STDERR_FILENO, line, 1);
    ::_exit(130);
  }
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  // No SA_RESTART: a blocking wait returns EINTR and notices the flag at once.
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool interrupted() { return g_signal.load(std::memory_order_relaxed) != 0; }

int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }

EndAtOnceOnInterrupt::EndAtOnceOnInterrupt() : previous_(g_end_at_once.exchange(true)) {
  if (interrupted()) {
    g_end_at_once.store(previous_);
    throw Interrupted();
  }
}

EndAtOnceOnInterrupt::~EndAtOnceOnInterrupt() { g_end_at_once.store(previous_); }

}  // namespace softpinch::io
