// What the command-line tests of outputs and interrupts share: earlier outputs planted and
// found unchanged after a failed or interrupted run, a shell's quoting, and the stored X_d
// that `stability --at` polishes in milliseconds.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_support.hpp"

namespace softpinch::test {

// S in single quotes for the shell.
inline std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The lines of S (its newlines).
inline long lines(const std::string& s) { return std::count(s.begin(), s.end(), '\n'); }

// Earlier outputs, one distinct line each, to be found byte for byte after a failed run.
inline std::map<std::string, std::string> plant_old_outputs(const std::filesystem::path& dir,
                                                            const std::vector<std::string>& names) {
  std::filesystem::create_directories(dir);
  std::map<std::string, std::string> old;
  for (const auto& n : names) {
    old[n] = "earlier " + n + "\n";
    std::ofstream(dir / n, std::ios::binary) << old[n];
  }
  return old;
}

inline void expect_unchanged(const std::filesystem::path& dir, const std::map<std::string, std::string>& old) {
  for (const auto& [name, text] : old) {
    // Not read through a link: an output that became one is a failure in itself (and a link
    // to a device may read as endless zeros).
    if (!std::filesystem::is_regular_file(std::filesystem::symlink_status(dir / name))) {
      ADD_FAILURE() << name << " is no longer the regular file it was";
      continue;
    }
    EXPECT_EQ(read_file(dir / name), text) << name << " changed";
  }
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".partial") << "left behind: " << e.path();
}

// paper's X_d, stored: `stability --at` only polishes it (milliseconds, not a search).
inline const std::string kAtEquilibrium = "--at " + std::string(SOFTPINCH_TEST_SCENARIOS) + "/paper_equilibrium.json";

inline const std::vector<std::string> kSimulateOutputs = {"trajectory.csv", "summary.json", "transients.gp",
                                                   "transients.png"};

}  // namespace softpinch::test
