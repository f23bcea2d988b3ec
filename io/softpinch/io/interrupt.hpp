// SIGINT and SIGTERM: a flag that long computations poll, so a command ends promptly,
// keeps what is finished, and exits 130 (exit_codes.hpp).
#pragma once

#include <stdexcept>

namespace softpinch::io {

// Installs handlers for SIGINT and SIGTERM that only set the flag (async-signal-safe).
void install_interrupt_handlers();

// True once SIGINT or SIGTERM arrived; the signal's number, or 0.
bool interrupted();
int interrupt_signal();

// Thrown where a computation notices the flag; carries no partial result.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

inline void throw_if_interrupted() {
  if (interrupted()) throw Interrupted();
}

// The line printed when SIGINT or SIGTERM ends a command (exit 130 for both).
inline constexpr const char* kInterruptedMessage = "softpinch: interrupted; earlier outputs kept";

// For a stage that does not poll the flag (a library computation such as an equilibrium
// search) and has nothing staged and no child to stop: while one of these is alive, SIGINT
// and SIGTERM end the process at once with exit 130 (from the handler, async-signal-safe).
// Throws Interrupted if the flag is already set. Not for stages that hold .partial files.
class EndAtOnceOnInterrupt {
 public:
  EndAtOnceOnInterrupt();
  EndAtOnceOnInterrupt(const EndAtOnceOnInterrupt&) = delete;
  EndAtOnceOnInterrupt& operator=(const EndAtOnceOnInterrupt&) = delete;
  ~EndAtOnceOnInterrupt();

 private:
  bool previous_;
};

}  // namespace softpinch::io
