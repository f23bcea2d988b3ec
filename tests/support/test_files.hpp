// Files and folders of a test: a folder of each test's own (so that tests run side by side,
// `ctest -j`, never share one), and whether gnuplot is installed.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#ifndef SOFTPINCH_TEST_PROGRAM
#define SOFTPINCH_TEST_PROGRAM "softpinch_test"
#endif

namespace softpinch::test {

// <tmp>/softpinch_tests/<test program>/<suite>.<test>: unique to the running test (ctest runs
// each test in a process of its own; parameterised names add their own /N).
inline std::filesystem::path test_root() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "no_test";
  return std::filesystem::temp_directory_path() / "softpinch_tests" / SOFTPINCH_TEST_PROGRAM / test;
}

// test_root()/NAME, removed with all it held; its parent exists, NAME itself does not
// (for a command that must create its output folder).
inline std::filesystem::path fresh_path(const std::string& name) {
  const std::filesystem::path d = test_root() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d.parent_path());
  return d;
}

// test_root()/NAME, empty.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = fresh_path(name);
  std::filesystem::create_directories(d);
  return d;
}

inline bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

}  // namespace softpinch::test
