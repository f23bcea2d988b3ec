// The softpinch command as the command-line tests run it (tests/cli, where SOFTPINCH_EXE is
// the built executable): a command line, its JSON outputs, each test's own folder.
#pragma once

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include <signal.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "test_files.hpp"

namespace softpinch::test {

inline const std::string kExe = SOFTPINCH_EXE;

// ENV ("NAME=VALUE ...", for env(1)) then softpinch ARGS, through the shell.
inline CommandResult run(const std::string& args, const std::string& env = "") {
  return run_command((env.empty() ? "" : "env " + env + " ") + kExe + " " + args);
}

inline nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// The whole data rows of a CSV file (its lines that end in a newline, less the header; 0 for
// none or no file). A last line cut short by a killed writer is not a row: a resumed study
// truncates it away.
inline long data_rows(const std::filesystem::path& csv) {
  std::ifstream in(csv, std::ios::binary);
  const long newlines = static_cast<long>(
      std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n'));
  return std::max(newlines - 1, 0L);
}

// Sends SIGNAL to the running command PID once CSV holds a data row (or after 10 s), and
// returns its wait status.
inline int signal_once_rows_written(pid_t pid, const std::filesystem::path& csv, int signal) {
  for (int k = 0; k < 1000 && data_rows(csv) < 1; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, signal);
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

}  // namespace softpinch::test
