#include "softpinch/io/output_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace softpinch::io {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kBufferBytes = 1 << 16;

[[noreturn]] void fail(const std::string& what, const fs::path& file, int error) {
  // O_NOFOLLOW met a link: nothing outside the folder is written through it.
  if (error == ELOOP) throw OutputError(symlink_refusal(file.string()), error, file);
  throw OutputError("cannot " + what + " " + file.string() + ": " + error_text(error), error, file);
}

// write(2) until every byte is out; EINTR is retried, a short write continues.
void write_all(int fd, const char* data, std::size_t size, const fs::path& file) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write", file, errno);
    }
    if (n == 0) fail("write", file, ENOSPC);
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void sync_fd(int fd, const fs::path& file) {
  while (::fsync(fd) != 0) {
    if (errno == EINTR) continue;
    // A file system that does not sync (EINVAL, EROFS) has nothing more to lose by it.
    if (errno == EINVAL || errno == EROFS) return;
    fail("write", file, errno);
  }
}

// close(2), checked. On Linux the descriptor is gone even when close reports EINTR, and
// an EINTR after a successful fsync loses nothing; it is not retried.
void close_fd(int fd, const fs::path& file) {
  if (::close(fd) != 0 && errno != EINTR) fail("close", file, errno);
}

bool is_folder(const fs::path& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

void refuse_directory(const fs::path& p) {
  if (is_folder(p)) throw OutputError("cannot write " + p.string() + ": it is a folder");
}

// A file softpinch writes is a regular file: a FIFO would block or feed another process, a
// device or a socket is no file of the folder. FD is closed before the throw.
void refuse_special(int fd, const fs::path& file) {
  struct stat st;
  if (::fstat(fd, &st) != 0 || S_ISREG(st.st_mode)) return;
  ::close(fd);
  throw OutputError(file.string() + " is not a regular file (a FIFO, a device or a socket): refused; softpinch writes "
                    "only regular files of its own folder (remove it)");
}

void rename_checked(const fs::path& from, const fs::path& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) {
    const int e = errno;
    throw OutputError("cannot rename " + from.string() + " to " + to.string() + ": " + std::strerror(e), e, to);
  }
}

}  // namespace

std::string error_text(int error) {
  if (error == EFBIG)
    return std::string(std::strerror(error)) + " (past the largest file allowed: the file-size limit, ulimit -f, or "
                                               "the file system's own)";
  return std::strerror(error);
}

std::string symlink_refusal(const std::string& shown_path) {
  return shown_path + " is a symbolic link: refused; softpinch writes only files of its own folder, never through a "
                      "link (remove the link)";
}

// ---- AtomicFile ----------------------------------------------------------------------

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  partial_ = path_;
  partial_ += ".partial";
  refuse_directory(path_);
  // Never through a link (O_NOFOLLOW: refused, whatever it links to), and not blocked by a
  // FIFO (O_NONBLOCK; refused below, as is anything else that is not a regular file).
  for (;;) {
    fd_ = ::open(partial_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0666);
    if (fd_ >= 0) break;
    if (errno == EINTR) continue;
    if (errno == ENXIO) {  // a FIFO without a reader
      const int fd = ::open(partial_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOFOLLOW);
      if (fd >= 0) {
        refuse_special(fd, partial_);
        ::close(fd);
      }
    }
    fail("create", partial_, errno);
  }
  refuse_special(fd_, partial_);
  ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_NONBLOCK);
  buffer_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
  if (!committed_) abandon();
}

void AtomicFile::flush_buffer() {
  if (buffer_.empty()) return;
  write_all(fd_, buffer_.data(), buffer_.size(), partial_);
  buffer_.clear();
}

void AtomicFile::write(std::string_view text) {
  if (fd_ < 0) throw OutputError("cannot write " + path_.string() + ": the file is already closed");
  buffer_.append(text);
  if (buffer_.size() >= kBufferBytes) flush_buffer();
}

void AtomicFile::close() {
  if (fd_ < 0) return;
  flush_buffer();
  sync_fd(fd_, partial_);
  const int fd = fd_;
  fd_ = -1;
  close_fd(fd, partial_);
}

void AtomicFile::commit() {
  if (committed_) return;
  close();
  refuse_directory(path_);
  rename_checked(partial_, path_);
  committed_ = true;
}

void AtomicFile::abandon() {
  if (committed_) return;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  buffer_.clear();
  ::unlink(partial_.c_str());
}

// ---- OutputSet -----------------------------------------------------------------------

OutputSet::~OutputSet() { abandon(); }

AtomicFile& OutputSet::add(fs::path path) {
  for (const auto& f : files_)
    if (f->path() == path) throw OutputError("cannot write " + path.string() + " twice in one command");
  files_.push_back(std::make_unique<AtomicFile>(std::move(path)));
  return *files_.back();
}

void OutputSet::discard(AtomicFile& file) {
  const auto it = std::find_if(files_.begin(), files_.end(), [&](const auto& f) { return f.get() == &file; });
  if (it == files_.end()) return;
  (*it)->abandon();
  files_.erase(it);
}

void OutputSet::retire(fs::path path) { retired_.push_back(std::move(path)); }

void OutputSet::commit() {
  for (auto& f : files_) f->close();
  // Everything that can be checked before the first rename is checked here.
  for (auto& f : files_) refuse_directory(f->path());
  for (const auto& p : retired_) {
    if (::unlink(p.c_str()) != 0 && errno != ENOENT) fail("remove", p, errno);
  }
  for (auto& f : files_) f->commit();
  files_.clear();
  retired_.clear();
}

void OutputSet::abandon() {
  for (auto& f : files_) f->abandon();
  files_.clear();
  retired_.clear();
}

void write_file_atomically(const fs::path& path, std::string_view text) {
  AtomicFile f(path);
  f.write(text);
  f.commit();
}

// ---- AppendFile ----------------------------------------------------------------------

AppendFile::AppendFile(fs::path path, std::string_view header) : path_(std::move(path)) {
  refuse_directory(path_);
  for (;;) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_APPEND | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0666);
    if (fd_ >= 0) break;
    if (errno == EINTR) continue;
    fail("open", path_, errno);
  }
  refuse_special(fd_, path_);
  ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_NONBLOCK);
  try {
    struct stat st;
    if (::fstat(fd_, &st) != 0) fail("read", path_, errno);
    off_t size = st.st_size;
    // A last line without its newline was cut short by a kill: drop it.
    if (size > 0) {
      off_t end = size;
      char chunk[4096];
      bool found = false;
      while (end > 0 && !found) {
        const off_t begin = std::max<off_t>(0, end - static_cast<off_t>(sizeof chunk));
        const ssize_t n = ::pread(fd_, chunk, static_cast<std::size_t>(end - begin), begin);
        if (n < 0) {
          if (errno == EINTR) continue;
          fail("read", path_, errno);
        }
        if (n != end - begin) fail("read", path_, EIO);
        for (ssize_t i = n - 1; i >= 0; --i) {
          if (chunk[i] == '\n') {
            end = begin + i + 1;
            found = true;
            break;
          }
        }
        if (!found) end = begin;
      }
      if (end != size) {
        if (::ftruncate(fd_, end) != 0) fail("truncate", path_, errno);
        size = end;
      }
    }
    const std::string first = std::string(header) + "\n";
    if (size == 0) {
      write_all(fd_, first.data(), first.size(), path_);
      sync_fd(fd_, path_);
    } else {
      std::string head(std::min<std::size_t>(first.size(), static_cast<std::size_t>(size)), '\0');
      ssize_t n;
      do n = ::pread(fd_, head.data(), head.size(), 0);
      while (n < 0 && errno == EINTR);
      if (n < 0) fail("read", path_, errno);
      head.resize(static_cast<std::size_t>(n));
      if (head != first) {
        const std::string seen = head.substr(0, std::min<std::size_t>(head.find('\n'), 60));
        throw OutputError(path_.string() + " starts with '" + seen + (seen.size() == 60 ? "..." : "") +
                          "', not this file's header; move it away or start over");
      }
    }
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::append(std::string_view lines) {
  if (fd_ < 0) throw OutputError("cannot write " + path_.string() + ": the file is already closed");
  buffer_.append(lines);
}

void AppendFile::sync() {
  if (fd_ < 0) throw OutputError("cannot write " + path_.string() + ": the file is already closed");
  std::string out;
  out.swap(buffer_);
  write_all(fd_, out.data(), out.size(), path_);
  sync_fd(fd_, path_);
}

void AppendFile::close() {
  if (fd_ < 0) return;
  sync();
  const int fd = fd_;
  fd_ = -1;
  close_fd(fd, path_);
}

}  // namespace softpinch::io
