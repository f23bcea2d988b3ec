#include "softpinch/io/progress.hpp"

#include <cstdlib>

#include <unistd.h>

#include "softpinch/io/input_text.hpp"

namespace softpinch::io {

namespace {
constexpr double kDefaultLineSeconds = 10;
constexpr double kLiveRefreshSeconds = 0.1;  // a live line is redrawn at most this often
}  // namespace

Progress::Style Progress::style_for(bool quiet, std::FILE* stream) {
  if (quiet) return Style::quiet;
  return isatty(fileno(stream)) ? Style::live_line : Style::periodic_lines;
}

double Progress::line_interval_seconds() {
  if (const char* env = std::getenv("SOFTPINCH_PROGRESS_SECONDS"); env && *env) {
    const std::optional<double> v = parse_number(env);
    if (v && *v >= 0) return *v;
  }
  return kDefaultLineSeconds;
}

Progress::Progress(std::string what, double total, std::string unit, Style style, std::FILE* stream)
    : what_(std::move(what)),
      unit_(std::move(unit)),
      total_(total),
      style_(style),
      stream_(stream),
      interval_(style == Style::live_line ? kLiveRefreshSeconds : line_interval_seconds()),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

void Progress::update(double done, const std::string& detail, bool force) {
  if (style_ == Style::quiet) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  // The first periodic line waits a whole interval, so short runs stay silent.
  const double since = elapsed - (last_print_ < 0 ? 0 : last_print_);
  if (!force && interval_ > 0 && since < interval_) return;
  print(done, elapsed, detail);
  last_print_ = elapsed;
}

void Progress::print(double done, double elapsed, const std::string& detail) {
  const double percent = total_ > 0 ? 100 * done / total_ : 0;
  const std::string tail = detail.empty() ? std::string() : "  [" + detail + "]";
  if (style_ == Style::live_line) {
    std::fprintf(stream_, "\r  %s %.4g / %.4g %s (%.0f%%)%s\033[K", what_.c_str(), done, total_, unit_.c_str(),
                 percent, tail.c_str());
    live_shown_ = true;
  } else {
    std::fprintf(stream_, "softpinch: %s %.6g / %.6g %s (%.0f%%), %.0f s elapsed%s\n", what_.c_str(), done, total_,
                 unit_.c_str(), percent, elapsed, tail.c_str());
  }
  std::fflush(stream_);
}

void Progress::finish() {
  if (live_shown_) {
    std::fprintf(stream_, "\r\033[K");
    std::fflush(stream_);
    live_shown_ = false;
  }
}

}  // namespace softpinch::io
