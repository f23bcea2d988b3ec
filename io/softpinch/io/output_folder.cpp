#include "softpinch/io/output_folder.hpp"

#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "softpinch/io/input_text.hpp"
#include "softpinch/io/output_file.hpp"

namespace softpinch::io {

namespace fs = std::filesystem;

namespace {

// A path in a message: an over-long one shortened (kept on one line).
std::string path_text(const fs::path& p) { return shown(p.string(), 120); }

[[noreturn]] void fail(const std::string& what, const fs::path& p, int error) {
  if (error == ELOOP) throw OutputError(symlink_refusal(path_text(p)), error, p);  // O_NOFOLLOW met a link
  throw OutputError("cannot " + what + " " + path_text(p) + ": " + error_text(error), error, p);
}

bool is_folder(const fs::path& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// The first component of DIR (from the root) that exists and is not a folder, if any.
std::optional<fs::path> file_in_the_way(const fs::path& dir) {
  fs::path p;
  for (const fs::path& part : dir) {
    p /= part;
    struct stat st;
    if (::stat(p.c_str(), &st) != 0) return std::nullopt;  // the rest does not exist yet
    if (!S_ISDIR(st.st_mode)) return p;
  }
  return std::nullopt;
}

// A folder name with a control character (a newline, a tab): the pictures' gnuplot scripts
// and every one-line message name the folder, and a newline would break both.
std::optional<std::string> name_refusal(const fs::path& dir) {
  for (const char c : dir.string())
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return "the folder name " + path_text(dir) + " holds a control character: refused; allowed is a name without "
             "control characters (a newline or a tab would break the gnuplot scripts that name its files)";
  return std::nullopt;
}

// The lock's name taken by something else than softpinch's lock file: a folder, a FIFO, a
// device or a socket (a link is refused by O_NOFOLLOW).
std::string lock_in_the_way(const fs::path& lock) {
  return path_text(lock) + " is " + (is_folder(lock) ? "a folder" : "not a regular file") +
         ", not softpinch's lock file: refused (remove it)";
}

std::string not_a_folder(const fs::path& dir, const fs::path& file) {
  return "cannot write into " + path_text(dir) + ": " +
         (file == dir ? std::string("it exists and is not a folder") : path_text(file) + " is a file, not a folder");
}

// The process holding the lock file at FD, as its text says ("" when unreadable).
std::string holder(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.find_first_not_of("0123456789") == std::string::npos ? s : std::string();
}

std::string in_use(const fs::path& dir, int fd) {
  const std::string pid = holder(fd);
  return path_text(dir) + " is in use by another softpinch run" + (pid.empty() ? "" : " (process " + pid + ")") +
         ": wait for it to end, or write elsewhere (--out)";
}

// This process's claims, by folder: the lock's descriptor and how many hold it.
struct Claim {
  int fd = -1;
  int holders = 0;
  fs::path lock;
  pid_t pid = 0;  // a forked child inherits the table but not the claim
};
std::mutex claims_mutex;
std::map<std::string, Claim>& claims() {
  static std::map<std::string, Claim> table;
  return table;
}

// Takes the lock on DIR/.softpinch.lock, or throws naming its holder. The file is checked to
// be the one at the path after locking: a holder that ended removed it, and a lock on the
// removed file would guard nothing.
int take_lock(const fs::path& dir, const fs::path& lock) {
  for (;;) {
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0666);
    if (fd < 0) {
      if (errno == EINTR) continue;
      if (errno == ELOOP) fail("create", lock, errno);
      if (errno == EISDIR) throw OutputError(lock_in_the_way(lock), errno, lock);
      fail("write into", dir, errno);
    }
    struct stat kind;
    if (::fstat(fd, &kind) == 0 && !S_ISREG(kind.st_mode)) {
      ::close(fd);
      throw OutputError(lock_in_the_way(lock), EINVAL, lock);
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      if (e == EINTR) {
        ::close(fd);
        continue;
      }
      const std::string message = e == EWOULDBLOCK ? in_use(dir, fd) : std::string();
      ::close(fd);
      if (!message.empty()) throw OutputError(message);
      fail("lock", lock, e);
    }
    struct stat held, now;
    if (::fstat(fd, &held) == 0 && ::stat(lock.c_str(), &now) == 0 && held.st_dev == now.st_dev &&
        held.st_ino == now.st_ino) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        const int e = errno;
        ::close(fd);
        fail("write", lock, e);
      }
      return fd;
    }
    ::close(fd);  // removed or replaced while we waited: take the new one
  }
}

}  // namespace

OutputFolder::OutputFolder(fs::path dir) : dir_(std::move(dir)) {
  if (dir_.empty()) throw OutputError("an output folder is required; allowed is a folder name, not ''");
  if (const auto why = name_refusal(dir_)) throw OutputError(*why);
  if (const auto file = file_in_the_way(dir_)) throw OutputError(not_a_folder(dir_, *file));
  // Create the missing folders one by one, remembering which, to remove them if unused.
  fs::path p;
  std::vector<fs::path> made;
  for (const fs::path& part : dir_) {
    p /= part;
    if (is_folder(p)) continue;
    if (::mkdir(p.c_str(), 0777) != 0 && errno != EEXIST) {
      const int e = errno;
      for (auto it = made.rbegin(); it != made.rend(); ++it) ::rmdir(it->c_str());
      if (e == ENAMETOOLONG) throw OutputError("cannot create the folder " + path_text(dir_) + ": the name is too long", e, dir_);
      fail("create the folder", dir_, e);
    }
    made.push_back(p);
  }
  created_.assign(made.rbegin(), made.rend());
  std::error_code ec;
  const fs::path canonical = fs::canonical(dir_, ec);
  key_ = (ec ? fs::absolute(dir_) : canonical).string();
  const std::lock_guard<std::mutex> guard(claims_mutex);
  Claim& c = claims()[key_];
  if (c.holders > 0 && c.pid != ::getpid()) {
    ::close(c.fd);
    c = Claim{};
  }
  if (c.holders == 0) {
    c.pid = ::getpid();
    c.lock = dir_ / kFolderLockName;
    try {
      c.fd = take_lock(dir_, c.lock);
    } catch (...) {
      claims().erase(key_);
      for (const fs::path& f : created_) ::rmdir(f.c_str());
      throw;
    }
  }
  ++c.holders;
}

OutputFolder::~OutputFolder() {
  const std::lock_guard<std::mutex> guard(claims_mutex);
  const auto it = claims().find(key_);
  if (it == claims().end()) return;
  if (--it->second.holders > 0) return;
  // Removed while still held, so that no other run can lock the file being removed.
  ::unlink(it->second.lock.c_str());
  ::close(it->second.fd);
  claims().erase(it);
  for (const fs::path& f : created_) ::rmdir(f.c_str());  // fails, as meant, unless empty
}

std::optional<std::string> output_folder_refusal(const fs::path& dir) {
  if (dir.empty()) return "an output folder is required; allowed is a folder name, not ''";
  if (const auto why = name_refusal(dir)) return why;
  if (const auto file = file_in_the_way(dir)) return not_a_folder(dir, *file);
  // The nearest folder that exists must let a file (or the missing folders) be created.
  fs::path existing = dir;
  while (!existing.empty() && !is_folder(existing)) existing = existing.parent_path();
  if (existing.empty()) existing = ".";
  if (::access(existing.c_str(), W_OK | X_OK) != 0)
    return "cannot write into " + path_text(existing) + ": " + std::strerror(errno);
  if (existing != dir) return std::nullopt;
  const fs::path lock = dir / kFolderLockName;
  const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0 && errno == ELOOP) return symlink_refusal(path_text(lock));
  if (fd < 0) return std::nullopt;
  if (struct stat kind; ::fstat(fd, &kind) == 0 && !S_ISREG(kind.st_mode)) {
    ::close(fd);
    return lock_in_the_way(lock);
  }
  std::optional<std::string> refusal;
  {
    const std::lock_guard<std::mutex> guard(claims_mutex);
    std::error_code ec;
    const auto it = claims().find(fs::canonical(dir, ec).string());
    const bool ours = it != claims().end() && it->second.pid == ::getpid();
    if (!ours && ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK) refusal = in_use(dir, fd);
  }
  ::close(fd);
  return refusal;
}

}  // namespace softpinch::io
