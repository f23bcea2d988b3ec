// The folder a command writes into, claimed for the command's whole run: one writer per
// folder, and a refused or empty run leaves no folder behind.
//
// OutputFolder(DIR) creates DIR (and its missing parents), checks that a file can be
// created there, and takes an exclusive flock(2) on DIR/.softpinch.lock. A second softpinch
// process that claims DIR while the first holds it is refused at once with one line naming
// DIR and the process that holds it. The kernel releases a flock when its process ends,
// however it ends, so a killed run leaves nothing stuck (its lock file is reused). Within
// one process a folder claimed again shares the claim (a study's run, then its maps).
// The destructor removes the lock file, then the folders it created if nothing was
// written into them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace softpinch::io {

// The lock file's name inside a claimed folder.
inline constexpr const char* kFolderLockName = ".softpinch.lock";

class OutputFolder {
 public:
  // Throws OutputError: DIR is a file, cannot be created or written, or is in use.
  explicit OutputFolder(std::filesystem::path dir);
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  ~OutputFolder();

  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::string key_;                            // the claim's entry in this process's table
  std::vector<std::filesystem::path> created_;  // the folders this claim created, deepest first
};

// Why DIR may not be written now, without creating or locking anything (for --dry-run):
// the same message OutputFolder would throw for a folder in use, a file in the way or a
// folder that cannot be written; nullopt when a run could claim DIR.
std::optional<std::string> output_folder_refusal(const std::filesystem::path& dir);

}  // namespace softpinch::io
