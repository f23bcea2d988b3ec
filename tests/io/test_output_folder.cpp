// The claimed output folder (io/output_folder.hpp): one writer per folder across processes,
// shared within one, released by a killed holder, and no folder left by a run that wrote
// nothing.
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "test_files.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch::test;
using namespace softpinch::io;

// Runs BODY in a child process; returns its exit code.
template <class Body>
int in_child(Body body) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(body());
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100;
}

// 0 when claiming DIR is refused as in use, naming DIR; 1 when the claim succeeds; 2 otherwise.
int claim_in_child(const fs::path& dir) {
  return in_child([&] {
    try {
      const OutputFolder f(dir);
      return 1;
    } catch (const OutputError& e) {
      const std::string m = e.what();
      return m.find(dir.string()) != std::string::npos && m.find("in use") != std::string::npos ? 0 : 2;
    }
  });
}

TEST(OutputFolder, CreatesTheFolderAndRemovesItWhenNothingWasWritten) {
  const fs::path root = fresh_dir("made");
  {
    const OutputFolder f(root / "x" / "y");
    EXPECT_TRUE(fs::is_directory(root / "x" / "y"));
    EXPECT_TRUE(fs::exists(root / "x" / "y" / kFolderLockName));
  }
  EXPECT_FALSE(fs::exists(root / "x"));  // both created folders gone
  EXPECT_TRUE(fs::is_directory(root));   // the one that was there stays
  {
    const OutputFolder f(root / "kept");
    write_file_atomically(root / "kept" / "a.txt", "a");
  }
  EXPECT_TRUE(fs::exists(root / "kept" / "a.txt"));
  EXPECT_FALSE(fs::exists(root / "kept" / kFolderLockName));
}

TEST(OutputFolder, RefusesAFileInTheWay) {
  const fs::path root = fresh_dir("file");
  std::ofstream(root / "f") << "x";
  EXPECT_THROW(OutputFolder(root / "f"), OutputError);
  EXPECT_THROW(OutputFolder(root / "f" / "below"), OutputError);
  EXPECT_TRUE(output_folder_refusal(root / "f").has_value());
  EXPECT_TRUE(output_folder_refusal(root / "f" / "below").has_value());
}

TEST(OutputFolder, OneWriterAcrossProcessesSharedWithinOne) {
  const fs::path dir = fresh_path("busy");
  {
    const OutputFolder held(dir);
    EXPECT_EQ(claim_in_child(dir), 0);
    const OutputFolder again(dir);  // the same process: shared
    EXPECT_FALSE(output_folder_refusal(dir).has_value());
  }
  EXPECT_EQ(claim_in_child(dir), 1);  // released
}

TEST(OutputFolder, AKilledHolderLeavesNothingStuck) {
  const fs::path dir = fresh_dir("killed");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const OutputFolder f(dir);
    (void)!::write(ready[1], "x", 1);
    for (;;) ::pause();
  }
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_EQ(claim_in_child(dir), 0);
  const auto refusal = output_folder_refusal(dir);
  ASSERT_TRUE(refusal.has_value());
  EXPECT_NE(refusal->find("process " + std::to_string(pid)), std::string::npos) << *refusal;
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  EXPECT_TRUE(fs::exists(dir / kFolderLockName));  // left by the kill, and reused
  EXPECT_FALSE(output_folder_refusal(dir).has_value());
  EXPECT_EQ(claim_in_child(dir), 1);
}

// A folder name with a control character, and a lock's name taken by a folder or a FIFO:
// refused in one line saying so, by the claim and by the dry run's check alike.
TEST(OutputFolder, AControlCharacterOrALockInTheWayIsRefused) {
  const fs::path base = fresh_dir("refusals");
  const fs::path newline = base / "a\nb";
  EXPECT_THROW(OutputFolder{newline}, OutputError);
  ASSERT_TRUE(output_folder_refusal(newline).has_value());
  EXPECT_NE(output_folder_refusal(newline)->find("a\\nb holds a control character: refused"), std::string::npos)
      << *output_folder_refusal(newline);
  EXPECT_FALSE(fs::exists(newline));
  for (const bool folder : {true, false}) {
    const fs::path dir = fresh_dir(folder ? "lock_folder" : "lock_fifo");
    if (folder) fs::create_directories(dir / kFolderLockName);
    else ASSERT_EQ(::mkfifo((dir / kFolderLockName).c_str(), 0600), 0);
    // The path as messages show it (a long one shortened), then what is in the way.
    const std::string says = std::string(" is ") + (folder ? "a folder" : "not a regular file") +
                             ", not softpinch's lock file: refused (remove it)";
    std::string claimed;
    try {
      const OutputFolder f(dir);
      ADD_FAILURE() << "claimed";
    } catch (const OutputError& e) {
      claimed = e.what();
    }
    EXPECT_TRUE(claimed.ends_with(says)) << claimed;
    EXPECT_EQ(claimed.rfind(dir.string().substr(0, 60), 0), 0u) << claimed;
    EXPECT_EQ(output_folder_refusal(dir).value_or(""), claimed);
  }
}

TEST(OutputFolder, TheDryRunCheckCreatesNothing) {
  const fs::path dir = fresh_path("dry");
  EXPECT_FALSE(output_folder_refusal(dir / "a" / "b").has_value());
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
