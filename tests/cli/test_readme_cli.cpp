// README's usage lines against the command: every command README lists, and every flag of
// its line, is what `softpinch COMMAND --help` lists, and the other way round.
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_support.hpp"

namespace {

using namespace softpinch::test;
using Flags = std::set<std::string>;

// The usage block of README's "What it does": its commands (one or two lowercase words after
// `softpinch`) and the flags each line names, continuation lines included.
std::map<std::string, Flags> readme_usage() {
  std::ifstream in(std::string(SOFTPINCH_SOURCE_DIR) + "/README.md");
  EXPECT_TRUE(in) << "README.md not found";
  std::map<std::string, Flags> usage;
  std::string line, command;
  bool section = false, block = false;
  const std::regex flag("--[a-z][a-z0-9-]*");
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) section = line == "## What it does";
    if (!section) continue;
    if (line.rfind("```", 0) == 0) {
      if (block) break;  // the first block only
      block = true;
      continue;
    }
    if (!block) continue;
    if (line.rfind("softpinch ", 0) == 0) {
      std::istringstream words(line.substr(10));
      command.clear();
      for (std::string w; words >> w && !w.empty() && std::islower(static_cast<unsigned char>(w[0]));)
        command += (command.empty() ? "" : " ") + w;
      usage[command];
    }
    for (std::sregex_iterator it(line.begin(), line.end(), flag), end; it != end; ++it) usage[command].insert(it->str());
  }
  return usage;
}

// The flags `softpinch COMMAND --help` lists (its option lines), less --help.
Flags help_flags(const std::string& command) {
  const CommandResult r = run(command + " --help");
  EXPECT_EQ(r.exit_code, 0) << command << ": " << r.out;
  Flags flags;
  std::istringstream lines(r.out);
  const std::regex option(R"(^\s+(?:-[a-zA-Z],)?(--[a-z][a-z0-9-]*))");
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, option) && m[1] != "--help") flags.insert(m[1]);
  }
  return flags;
}

TEST(Readme, UsageLinesListEveryFlagOfEveryCommand) {
  const std::map<std::string, Flags> usage = readme_usage();
  // Every command of `softpinch --help`, and study's merge.
  const CommandResult top = run("--help");
  std::set<std::string> commands = {"study merge"};
  std::istringstream lines(top.out);
  bool listing = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.find("SUBCOMMANDS") != std::string::npos || line.find("Subcommands") != std::string::npos) listing = true;
    else if (listing && std::regex_search(line, std::regex(R"(^\s+[a-z-]+)"))) {
      std::istringstream w(line);
      std::string name;
      w >> name;
      commands.insert(name);
    } else if (listing && !line.empty() && line[0] != ' ') {
      listing = false;
    }
  }
  ASSERT_GE(commands.size(), 9u) << top.out;
  for (const auto& c : commands) {
    ASSERT_TRUE(usage.count(c)) << "README's usage has no line for `softpinch " << c << "`";
    const Flags help = help_flags(c);
    for (const auto& f : help) EXPECT_TRUE(usage.at(c).count(f)) << "README's `softpinch " << c << "` lacks " << f;
    for (const auto& f : usage.at(c)) EXPECT_TRUE(help.count(f)) << "README's `softpinch " << c << "` names " << f << ", which --help does not list";
  }
  for (const auto& [c, flags] : usage) EXPECT_TRUE(commands.count(c)) << "README lists `softpinch " << c << "`, no such command";
}

}  // namespace
