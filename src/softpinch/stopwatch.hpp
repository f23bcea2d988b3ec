// Wall time, measured the one way every layer measures it (the runs' and solves' *_seconds).
#pragma once

#include <chrono>

namespace softpinch {

// Seconds of wall time since T0 (steady clock).
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace softpinch
