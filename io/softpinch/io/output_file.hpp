// Checked, all-or-nothing output files.
//
// Every byte softpinch writes goes through these classes, so that every write, flush,
// close and rename is checked and an output is either complete or absent:
// - AtomicFile streams to PATH.partial and renames it to PATH on commit(); until then the
//   earlier PATH (if any) is untouched, and a destroyed, uncommitted file removes its
//   .partial.
// - OutputSet stages several files and renames them together at the end, only once every
//   one of them is complete, so a command's outputs change together or not at all (the
//   renames come last, one after another; nothing can fail between them but the renames).
// - AppendFile is the journal of a long run (a study's samples.csv): rows are appended and
//   flushed to disk in batches; on reopening, a last line cut short by a kill is dropped.
// Failures throw OutputError, whose what() is one line naming the file.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace softpinch::io {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  // A system call's failure (errno ERROR_NUMBER) on PATH: Python raises it as the OSError of
  // that errno (FileNotFoundError, PermissionError, ...) with its filename.
  OutputError(const std::string& message, int error_number, std::filesystem::path path)
      : std::runtime_error(message), error_number_(error_number), path_(std::move(path)) {}
  int error_number() const { return error_number_; }  // 0: not a system call's failure
  const std::filesystem::path& path() const { return path_; }

 private:
  int error_number_ = 0;
  std::filesystem::path path_;
};

// The folder a command writes into is claimed with io::OutputFolder (output_folder.hpp).

class AtomicFile {
 public:
  // Opens PATH.partial for writing (truncating an old one). Throws OutputError.
  explicit AtomicFile(std::filesystem::path path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // an uncommitted file's .partial is removed

  // Buffered; every flush to the descriptor is checked. Throws OutputError.
  void write(std::string_view text);
  AtomicFile& operator<<(std::string_view text) {
    write(text);
    return *this;
  }
  // Flushes, fsyncs and closes PATH.partial (checked). Idempotent.
  void close();
  // close(), then renames PATH.partial to PATH (checked).
  void commit();
  // Removes PATH.partial; the earlier PATH stays as it was.
  void abandon();

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& partial_path() const { return partial_; }

 private:
  void flush_buffer();
  std::filesystem::path path_, partial_;
  int fd_ = -1;
  std::string buffer_;
  bool committed_ = false;
};

class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();  // abandons every file not committed

  // Stages PATH; the reference stays valid until the set is destroyed.
  AtomicFile& add(std::filesystem::path path);
  // Closes every staged file (checked), then renames them all. Throws OutputError.
  void commit();
  // Removes every staged .partial.
  void abandon();

  // Abandons one staged file and takes it out of the set (a picture that was not drawn).
  void discard(AtomicFile& file);
  // PATH, an earlier run's output that this run does not make again, is removed by
  // commit() (before the renames), so the folder never mixes two runs' outputs.
  void retire(std::filesystem::path path);

 private:
  std::vector<std::unique_ptr<AtomicFile>> files_;
  std::vector<std::filesystem::path> retired_;
};

// PATH written in one piece (AtomicFile, committed at once).
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

// The one-line refusal of a file name that is a symbolic link. The folder's lock, the
// journals (AppendFile) and the .partial files are opened with O_NOFOLLOW, so a link planted
// at their names is refused whatever it links to (a device too) and never lets softpinch
// write outside the folder, and a FIFO, a device or a socket there is refused as not a
// regular file; an output replaces a link at its own name (the rename), never writing
// through it.
std::string symlink_refusal(const std::string& shown_path);

// strerror(ERROR) for a message about a file; EFBIG says which limit the file ran into.
std::string error_text(int error);

class AppendFile {
 public:
  // Opens PATH for appending, creating it with HEADER (a line, no newline) when it does
  // not exist. An existing file must start with exactly HEADER (else OutputError), and a
  // last line without its newline (a write cut short) is truncated away.
  AppendFile(std::filesystem::path path, std::string_view header);
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  ~AppendFile();  // closes without throwing (what was synced stays)

  // Appends whole lines (each ends in '\n'); buffered until sync().
  void append(std::string_view lines);
  // Writes the buffer and fsyncs (checked). Throws OutputError.
  void sync();
  void close();  // sync(), then close (checked)

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace softpinch::io
