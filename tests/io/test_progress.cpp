// Progress lines (io/progress.hpp): periodic lines off a terminal, nothing when quiet.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "softpinch/io/progress.hpp"

namespace {

using namespace softpinch::io;

// Everything written to F, which is then closed.
std::string text_of(std::FILE* f) {
  std::rewind(f);
  std::string text;
  for (int c; (c = std::fgetc(f)) != EOF;) text += static_cast<char>(c);
  std::fclose(f);
  return text;
}

TEST(Progress, PeriodicLinesOffATerminalAndNothingWhenQuiet) {
  setenv("SOFTPINCH_PROGRESS_SECONDS", "0", 1);  // a line at every update
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(Progress::style_for(false, f), Progress::Style::periodic_lines);
  EXPECT_EQ(Progress::style_for(true, f), Progress::Style::quiet);
  {
    Progress p("simulate paper t =", 6, "s", Progress::style_for(false, f), f);
    for (double t : {0.0, 3.0, 6.0}) p.update(t);
  }
  {
    Progress p("simulate paper t =", 6, "s", Progress::style_for(true, f), f);
    p.update(3.0);
  }
  const std::string text = text_of(f);
  unsetenv("SOFTPINCH_PROGRESS_SECONDS");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3) << text;
  EXPECT_NE(text.find("softpinch: simulate paper t = 3 / 6 s (50%)"), std::string::npos) << text;
  EXPECT_EQ(text.find('\r'), std::string::npos) << text;
  EXPECT_EQ(Progress::line_interval_seconds(), 10);  // the default: short runs print nothing
}

// A detail in brackets, and a forced line (a run's last) inside the interval.
TEST(Progress, DetailAndAForcedLastLine) {
  setenv("SOFTPINCH_PROGRESS_SECONDS", "1000", 1);
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress p("study spin_map", 0, "samples", Progress::Style::periodic_lines, f);
    p.set_total(12);
    p.update(3, "held 3");           // within the interval: nothing
    p.update(12, "held 11, off_face 1", true);
  }
  const std::string text = text_of(f);
  unsetenv("SOFTPINCH_PROGRESS_SECONDS");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_EQ(text.find("3 / 12"), std::string::npos) << text;
  EXPECT_NE(text.find("softpinch: study spin_map 12 / 12 samples (100%), 0 s elapsed  [held 11, off_face 1]"),
            std::string::npos)
      << text;
}

}  // namespace
