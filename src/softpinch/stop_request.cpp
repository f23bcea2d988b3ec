#include "softpinch/stop_request.hpp"

#include <atomic>

namespace softpinch {

namespace {
// Lock-free atomics are async-signal-safe, and every thread of a study polls the same flag.
std::atomic<int> g_reason{0};
static_assert(std::atomic<int>::is_always_lock_free);
}  // namespace

void request_stop(int reason) noexcept {
  int expected = 0;
  g_reason.compare_exchange_strong(expected, reason == 0 ? -1 : reason);
}

bool stop_requested() noexcept { return g_reason.load(std::memory_order_relaxed) != 0; }

int stop_reason() noexcept { return g_reason.load(std::memory_order_relaxed); }

void clear_stop_request() noexcept { g_reason.store(0); }

}  // namespace softpinch
