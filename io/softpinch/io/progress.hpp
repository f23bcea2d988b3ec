// Progress of a long run on stderr: a live line on a terminal, plain lines every few
// seconds otherwise (a log, a pipe, CI), nothing with --quiet. Shared by every command
// that runs long (simulate, equilibrium's simulations, stability sweeps, studies).
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace softpinch::io {

class Progress {
 public:
  enum class Style { quiet, live_line, periodic_lines };

  // live_line when STREAM is a terminal, periodic_lines otherwise; quiet when asked.
  static Style style_for(bool quiet, std::FILE* stream = stderr);

  // The spacing of periodic lines: $SOFTPINCH_PROGRESS_SECONDS (0 prints at every update),
  // else 10 s. Short runs therefore print nothing when not on a terminal.
  static double line_interval_seconds();

  // WHAT names the work ("simulate paper"), TOTAL its size in UNIT ("s" of simulated time,
  // "values" of a sweep).
  Progress(std::string what, double total, std::string unit, Style style, std::FILE* stream = stderr);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress();  // finish()

  // DONE of TOTAL reached; prints when a line is due (or FORCE: the last line of a run), with
  // DETAIL appended in brackets when given ("held 12, contact_lost 1"). Cheap when none is due.
  void update(double done, const std::string& detail = {}, bool force = false);
  // The size of the work, when it is known only once the run has started.
  void set_total(double total) { total_ = total; }
  // Clears the live line (a terminal); periodic lines stay as they are.
  void finish();

 private:
  void print(double done, double elapsed, const std::string& detail);
  std::string what_, unit_;
  double total_;
  Style style_;
  std::FILE* stream_;
  double interval_;
  std::chrono::steady_clock::time_point start_;
  double last_print_ = -1;  // seconds since start_ of the last line printed
  bool live_shown_ = false;
};

}  // namespace softpinch::io
