// Proportions with error bars: the basin-stability fraction S = k/N of a study, its
// standard error √(S(1−S)/N) and the Wilson score interval.
#pragma once

namespace softpinch::studies {

struct Proportion {
  long successes = 0;
  long trials = 0;
  double fraction = 0;        // k/N (0 when N = 0)
  double standard_error = 0;  // √(S(1−S)/N)
  double wilson_low = 0;      // Wilson score interval at confidence z (95 %: z = 1.959964)
  double wilson_high = 1;
};

inline constexpr double kZ95 = 1.959963984540054;

// Wilson: (S + z²/2N ± z √(S(1−S)/N + z²/4N²)) / (1 + z²/N). N = 0 gives [0, 1].
Proportion proportion(long successes, long trials, double z = kZ95);

}  // namespace softpinch::studies
