// A request to stop every long computation of the process: set from a signal handler (the
// command line's SIGINT/SIGTERM) or another thread (the Python module's Ctrl-C), polled by
// the integrator's step loop, the solvers' iterations and the studies' sample loop, which
// then throw Interrupted. One flag for the process: a stop ends all that is running.
#pragma once

#include <stdexcept>

namespace softpinch {

// Async-signal-safe. REASON (a signal's number, or any non-zero code) is kept from the first
// request until clear_stop_request().
void request_stop(int reason) noexcept;
bool stop_requested() noexcept;
int stop_reason() noexcept;  // 0 when no stop is requested
void clear_stop_request() noexcept;

// Thrown where a computation notices the request; carries no partial result.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

inline void throw_if_stop_requested() {
  if (stop_requested()) throw Interrupted();
}

}  // namespace softpinch
