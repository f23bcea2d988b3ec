// Running commands from a test as a user would: a command line through the shell with its
// output captured, a command started in the background (to be killed or interrupted), and
// a file read whole. Shared by the command-line tests.
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

namespace softpinch::test {

struct CommandResult {
  int exit_code;
  std::string out;  // stdout and stderr together
};

// CMD_LINE through /bin/sh; its exit code, or −1 when it did not exit normally.
inline CommandResult run_command(const std::string& cmd_line) {
  FILE* pipe = popen((cmd_line + " 2>&1").c_str(), "r");
  CommandResult r{-1, ""};
  if (!pipe) return r;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// `sh -c "exec CMD_LINE"` in the background, stdout and stderr to LOG; its pid (−1 on failure).
inline pid_t start_command(const std::string& cmd_line, const std::filesystem::path& log) {
  std::vector<std::string> argv_s = {"/bin/sh", "-c", "exec " + cmd_line};
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  if (posix_spawn(&pid, "/bin/sh", &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

}  // namespace softpinch::test
