// SIGINT, SIGTERM and SIGHUP for the command line: handlers that ask every long computation to stop
// (stop_request.hpp), so a command ends within a second, keeps what is finished, and exits
// 130 (exit_codes.hpp). Libraries poll the request; only a program installs the handlers.
#pragma once

#include "softpinch/stop_request.hpp"

namespace softpinch::io {

// Installs handlers for SIGINT, SIGTERM and SIGHUP that only request a stop (async-signal-safe).
void install_interrupt_handlers();

// True once SIGINT, SIGTERM or SIGHUP arrived (or another stop was requested); the signal's number.
inline bool interrupted() { return stop_requested(); }
inline int interrupt_signal() { return stop_reason(); }

using softpinch::Interrupted;

inline void throw_if_interrupted() { throw_if_stop_requested(); }

// The line printed when SIGINT, SIGTERM or SIGHUP ends a command (exit 130 for each).
inline constexpr const char* kInterruptedMessage = "softpinch: interrupted; earlier outputs kept";

}  // namespace softpinch::io
