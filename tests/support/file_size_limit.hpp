// A disk that fills up, without root, a tmpfs or a link: the file-size limit (RLIMIT_FSIZE)
// lowered for the test and every command it starts meanwhile (they inherit it), with SIGXFSZ
// ignored, so that a write that would take a file past the limit fails with EFBIG, as one
// on a full disk fails with ENOSPC. The limit and the signal's disposition are restored when
// the guard goes out of scope.
#pragma once

#include <csignal>
#include <stdexcept>

#include <sys/resource.h>

namespace softpinch::test {

class FileSizeLimit {
 public:
  // No file written meanwhile grows past BYTES.
  explicit FileSizeLimit(rlim_t bytes) {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    if (::getrlimit(RLIMIT_FSIZE, &saved_limit_) != 0 || ::sigaction(SIGXFSZ, &ignore, &saved_action_) != 0)
      throw std::runtime_error("cannot read the file-size limit or ignore SIGXFSZ");
    rlimit lowered = saved_limit_;
    lowered.rlim_cur = bytes < saved_limit_.rlim_max ? bytes : saved_limit_.rlim_max;
    if (::setrlimit(RLIMIT_FSIZE, &lowered) != 0) {
      ::sigaction(SIGXFSZ, &saved_action_, nullptr);
      throw std::runtime_error("cannot lower the file-size limit");
    }
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &saved_limit_);
    ::sigaction(SIGXFSZ, &saved_action_, nullptr);
  }

 private:
  rlimit saved_limit_{};
  struct sigaction saved_action_ {};
};

}  // namespace softpinch::test
