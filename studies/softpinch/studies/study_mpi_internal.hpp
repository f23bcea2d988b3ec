// What the MPI runner's ranks share (study_mpi.cpp describes the messages): the tags and
// states, a rank's queue of samples and the team of threads that evaluates them, and the
// byte helpers. Private to softpinch::studies_mpi: not installed.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

// MPI's C interface only (not the deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <time.h>
#include <unistd.h>

#include "softpinch/io/interrupt.hpp"
#include "softpinch/studies/parallel_for.hpp"
#include "softpinch/studies/study_mpi.hpp"
#include "softpinch/studies/study_sample.hpp"
#include "softpinch/stopwatch.hpp"

namespace softpinch::studies::mpi_detail {

using Clock = std::chrono::steady_clock;

// CPU seconds of the calling thread (rank 0's MPI thread: what its bookkeeping costs, not
// counting the time its core spent on the evaluating threads).
inline double thread_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Set when rank 0 ends without hearing from every rank (one was killed): MPI_Finalize would
// wait for it, so the process ends without it (mpirun is ending the job anyway).
inline bool g_skip_finalize = false;

// After SIGINT/SIGTERM, how long rank 0 waits for the other ranks' last rows: Open MPI
// sends SIGKILL one second after SIGTERM when it ends a job.
constexpr double kInterruptGraceSeconds = 0.5;

enum Tag : int { kHello = 11, kWork = 12, kBlock = 13, kDone = 14 };
enum State : std::int64_t { kStateDone = 0, kStateInterrupted = 1, kStateFailed = 2 };

// A rank asks for more when its queue holds this many samples per thread or fewer, and asks
// for at most kWantPerThread per thread at a time.
constexpr std::int64_t kLowWaterPerThread = 2;
constexpr std::int64_t kWantPerThread = 8;

// The shard's local indices waiting for a rank's threads.
class SampleQueue {
 public:
  void push(const std::vector<std::int64_t>& runs) {
    {
      const std::lock_guard<std::mutex> g(m_);
      for (size_t r = 0; r + 1 < runs.size(); r += 2)
        for (std::int64_t k = runs[r]; k < runs[r + 1]; ++k) q_.push_back(k);
    }
    cv_.notify_all();
  }
  // The next index; none once closed and empty (or cancelled).
  std::optional<std::int64_t> pop() {
    std::unique_lock<std::mutex> g(m_);
    cv_.wait(g, [&] { return !q_.empty() || closed_; });
    if (q_.empty()) return std::nullopt;
    const std::int64_t k = q_.front();
    q_.pop_front();
    return k;
  }
  void close() {
    {
      const std::lock_guard<std::mutex> g(m_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  void cancel() {  // close, dropping what was not started
    {
      const std::lock_guard<std::mutex> g(m_);
      closed_ = true;
      q_.clear();
    }
    cv_.notify_all();
  }
  std::int64_t size() const {
    const std::lock_guard<std::mutex> g(m_);
    return static_cast<std::int64_t>(q_.size());
  }
  bool closed() const {
    const std::lock_guard<std::mutex> g(m_);
    return closed_;
  }

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::int64_t> q_;
  bool closed_ = false;
};

// A rank's evaluating threads: parallel_for_dynamic over T loops that take indices from the
// queue until it closes, each with its own workspace, on a thread of their own so that the
// MPI thread stays free.
class Team {
 public:
  Team(const StudyDesign& d, const StudyRunOptions& opt, int threads, SampleQueue& queue)
      : d_(d), shard_(opt.shard), queue_(queue), workspaces_(static_cast<size_t>(std::max(threads, 1))) {
    for (SampleWorkspace& w : workspaces_) w.max_steps = opt.limits.max_steps;
    if (threads <= 0) {
      finished_ = true;
      return;
    }
    thread_ = std::thread([this, threads] {
      parallel_for_dynamic(threads, threads, [this](std::int64_t, int t) { loop(t); });
      finished_ = true;
    });
  }
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  ~Team() {
    queue_.cancel();
    join();
  }
  void join() {
    if (thread_.joinable()) thread_.join();
  }
  bool finished() const { return finished_; }
  // The rows finished since the last call.
  std::string take(std::int64_t& count) {
    const std::lock_guard<std::mutex> g(m_);
    std::string out;
    out.swap(rows_);
    count = count_;
    count_ = 0;
    return out;
  }
  bool has_rows() const {
    const std::lock_guard<std::mutex> g(m_);
    return count_ > 0;
  }
  std::string error() const {
    const std::lock_guard<std::mutex> g(m_);
    return error_;
  }

 private:
  void loop(int t) {
    while (const std::optional<std::int64_t> k = queue_.pop()) {
      if (io::interrupted()) break;
      const SampleResult r = evaluate_sample(d_, shard_.sample(*k), workspaces_[static_cast<size_t>(t)]);
      if (r.interrupted) break;
      try {
        std::string row = samples_csv_row(d_, r);
        const std::lock_guard<std::mutex> g(m_);
        rows_ += row;
        ++count_;
      } catch (const std::exception& e) {
        {
          const std::lock_guard<std::mutex> g(m_);
          if (error_.empty()) error_ = e.what();
        }
        queue_.cancel();
        break;
      }
    }
  }

  const StudyDesign& d_;
  const StudyShard shard_;
  SampleQueue& queue_;
  std::vector<SampleWorkspace> workspaces_;
  std::thread thread_;
  std::atomic<bool> finished_{false};
  mutable std::mutex m_;
  std::string rows_, error_;
  std::int64_t count_ = 0;
};

// Sleeps a little longer each time nothing happened (50 us up to 2 ms), so that a waiting
// MPI thread costs next to nothing on a core that evaluates samples.
class Backoff {
 public:
  void active() { us_ = 50; }
  void idle() {
    std::this_thread::sleep_for(std::chrono::microseconds(us_));
    us_ = std::min(us_ * 2, 2000);
  }

 private:
  int us_ = 50;
};

inline std::string host_name() {
  char buf[256] = {};
  return ::gethostname(buf, sizeof buf - 1) == 0 ? buf : "?";
}

inline void send_bytes(const std::string& bytes, int dest, int tag) {
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD);
}

inline std::string with_int(std::int64_t v, std::string_view text) {
  std::string m(sizeof v, '\0');
  std::memcpy(m.data(), &v, sizeof v);
  m += text;
  return m;
}

inline std::int64_t leading_int(const std::string& m) {
  std::int64_t v = 0;
  if (m.size() >= sizeof v) std::memcpy(&v, m.data(), sizeof v);
  return v;
}


// Rank 0 (study_mpi_master.cpp) and every other rank (study_mpi_worker.cpp).
StudyRunSummary run_master(const StudyDesign& d, const StudyRunOptions& opt, int ranks);
StudyRunSummary run_worker(const StudyDesign& d, const StudyRunOptions& opt);

}  // namespace softpinch::studies::mpi_detail
