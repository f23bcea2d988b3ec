// The MPI runner of study_mpi.hpp; compiled only in builds with MPI (SOFTPINCH_WITH_MPI).
//
// Messages (MPI_COMM_WORLD; only the thread that called run_study_mpi calls MPI):
//   worker -> 0  kHello  text "HASH THREADS HOST"                      once, first
//   worker -> 0  kWork   int64 want, then rows (samples_csv_row text)  want > 0 asks for a block
//   0 -> worker  kBlock  int64 pairs [begin, end) of the shard's local indices; none: no more
//   worker -> 0  kDone   int64 state (0 done, 1 interrupted, 2 failed), then the reason
// Each kWork with want > 0 gets exactly one kBlock; a worker has at most one outstanding, and
// sends kDone only once it has its answer, so nothing is left in flight at MPI_Finalize.
#include "softpinch/studies/study_mpi.hpp"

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
#include <thread>

// MPI's C interface only (not the deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <time.h>
#include <unistd.h>

#include "softpinch/io/interrupt.hpp"
#include "softpinch/studies/parallel_for.hpp"
#include "softpinch/studies/study_sample.hpp"
#include "softpinch/stopwatch.hpp"

namespace softpinch::studies {

namespace {

using Clock = std::chrono::steady_clock;

// CPU seconds of the calling thread (rank 0's MPI thread: what its bookkeeping costs, not
// counting the time its core spent on the evaluating threads).
double thread_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Set when rank 0 ends without hearing from every rank (one was killed): MPI_Finalize would
// wait for it, so the process ends without it (mpirun is ending the job anyway).
bool g_skip_finalize = false;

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
  Team(const StudyDesign& d, const StudyShard& shard, int threads, SampleQueue& queue)
      : d_(d), shard_(shard), queue_(queue), workspaces_(static_cast<size_t>(std::max(threads, 1))) {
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

std::string host_name() {
  char buf[256] = {};
  return ::gethostname(buf, sizeof buf - 1) == 0 ? buf : "?";
}

void send_bytes(const std::string& bytes, int dest, int tag) {
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD);
}

std::string with_int(std::int64_t v, std::string_view text) {
  std::string m(sizeof v, '\0');
  std::memcpy(m.data(), &v, sizeof v);
  m += text;
  return m;
}

std::int64_t leading_int(const std::string& m) {
  std::int64_t v = 0;
  if (m.size() >= sizeof v) std::memcpy(&v, m.data(), sizeof v);
  return v;
}

// ---- rank 0 ----------------------------------------------------------------------------

// Hands out the shard's pending local indices in increasing order, in blocks that shrink as
// the work runs out (a block is at most about a 1/(2P) share of what is left, P the threads of
// all ranks), so that the ranks finish together.
class Dispatcher {
 public:
  Dispatcher(const StudyJournal& j, std::int64_t total_threads)
      : journal_(j), total_(j.total()), left_(j.total() - j.resumed()), threads_(std::max<std::int64_t>(total_threads, 1)) {}
  std::vector<std::int64_t> take(std::int64_t want, std::int64_t threads) {
    std::vector<std::int64_t> runs;
    const auto share = static_cast<std::int64_t>(
        std::ceil(static_cast<double>(left_) / (2.0 * static_cast<double>(threads_))) * static_cast<double>(threads));
    std::int64_t n = std::min(want, std::max<std::int64_t>(share, 1));
    while (n > 0 && cursor_ < total_) {
      if (journal_.finished(journal_.shard().sample(cursor_))) {
        ++cursor_;
        continue;
      }
      if (runs.empty() || runs.back() != cursor_) {
        runs.push_back(cursor_);
        runs.push_back(cursor_ + 1);
      } else {
        ++runs.back();
      }
      ++cursor_;
      --n;
      --left_;
    }
    if (!runs.empty()) ++blocks_;
    return runs;
  }
  void set_total_threads(std::int64_t t) { threads_ = std::max<std::int64_t>(t, 1); }
  std::int64_t blocks() const { return blocks_; }

 private:
  const StudyJournal& journal_;
  std::int64_t total_, cursor_ = 0, left_, threads_, blocks_ = 0;
};

struct Peer {
  bool hello = false, done = false;
  int threads = 0;
  std::string host;
  std::int64_t samples = 0;
};

// Opens rank 0's journal and tells the other ranks whether it could (they end at once when
// not; rank 0 then throws why).
std::unique_ptr<StudyJournal> open_journal(const StudyDesign& d, const StudyRunOptions& opt) {
  std::unique_ptr<StudyJournal> journal;
  std::exception_ptr early;
  try {
    journal = std::make_unique<StudyJournal>(d, opt);
  } catch (...) {
    early = std::current_exception();
  }
  int ok = early ? 0 : 1;
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (early) std::rethrow_exception(early);
  return journal;
}

// Rank 0's loop: its own threads, the other ranks' messages and the journal, until every rank
// is done (or, after an interrupt, its grace time is over).
class Master {
 public:
  // THREADS: the threads of a rank that has not yet said how many it runs (--threads); rank
  // 0's own are opt.master_threads where that is given (>= 0).
  Master(const StudyDesign& d, const StudyRunOptions& opt, int ranks, int threads, StudyJournal& journal)
      : journal_(journal),
        ranks_(ranks),
        threads_(threads),
        local_threads_(opt.master_threads < 0 ? threads : opt.master_threads),
        hash_(design_hash(d)),
        peers_(static_cast<size_t>(ranks)),
        dispatcher_(journal, static_cast<std::int64_t>(local_threads_) + (ranks - 1) * threads) {
    peers_[0] = {true, true, local_threads_, host_name(), 0};
    team_ = std::make_unique<Team>(d, opt.shard, local_threads_, queue_);
    if (local_threads_ <= 0) queue_.close();
    cpu0_ = thread_cpu_seconds();
  }
  Master(const Master&) = delete;
  Master& operator=(const Master&) = delete;

  void run() {
    Backoff backoff;
    for (;;) {
      const bool local = serve_local();
      const bool remote = receive();
      forget_sent();
      note_interrupt();
      sync_journal();
      if (all_done()) break;
      if (interrupted_at_ != Clock::time_point{} && seconds_since(interrupted_at_) > kInterruptGraceSeconds) {
        g_skip_finalize = true;  // a rank that does not answer (killed), or a sample still running: end without them
        break;
      }
      if (local || remote) backoff.active();
      else backoff.idle();
    }
  }

  // After run(): waits for rank 0's threads and the sends in flight, or gives them up when
  // the run ends without every rank; then throws rank 0's own failure.
  void end(StudyRunSummary& sum) {
    if (g_skip_finalize) {
      // The samples still running on rank 0 are given up (their threads run on until the
      // process ends, which the caller does at once: StudyRunSummary::abandoned).
      sum.abandoned = true;
      (void)team_.release();
      (void)queue_owner_.release();
    } else {
      team_->join();
      for (auto& p : sends_) MPI_Wait(&p.request, MPI_STATUS_IGNORE);
    }
    if (master_failure_) std::rethrow_exception(master_failure_);
  }

  // study.json's "mpi": how the work was shared and what rank 0's MPI thread cost.
  nlohmann::json parallel(const StudyRunSummary& sum) const {
    const double master_cpu = thread_cpu_seconds() - cpu0_;
    auto per_sample = [&](double s) { return sum.evaluated > 0 ? s / static_cast<double>(sum.evaluated) : 0.0; };
    nlohmann::json threads = nlohmann::json::array(), samples = nlohmann::json::array();
    for (const Peer& p : peers_) {
      threads.push_back(p.threads);
      samples.push_back(p.samples);
    }
    nlohmann::json j = {{"ranks", ranks_},
                        {"threads_by_rank", threads},
                        {"samples_by_rank", samples},
                        {"blocks", dispatcher_.blocks()},
                        {"messages_received", messages_},
                        {"bytes_received", bytes_received_},
                        {"bytes_sent", bytes_sent_},
                        {"master_cpu_seconds", master_cpu},
                        {"master_work_cpu_seconds", work_cpu_},
                        {"master_seconds_per_sample", per_sample(work_cpu_)},
                        {"master_cpu_seconds_per_sample", per_sample(master_cpu)},
                        {"wall_seconds", sum.wall_seconds}};
    return j;
  }

  // The outcome of a run that did not complete: failed (a rank's message), else interrupted.
  void set_unfinished_outcome(StudyRunSummary& sum) const {
    if (!failure_.empty()) {
      sum.outcome = StudyOutcome::failed;
      sum.message = failure_;
    } else {
      sum.outcome = StudyOutcome::interrupted;
      (void)interrupted_run_;
    }
  }

 private:
  struct Pending {
    std::vector<std::int64_t> runs;
    MPI_Request request;
  };

  void stop(bool cancel_local) {
    stopping_ = true;
    if (cancel_local) queue_.cancel();
    else queue_.close();
  }

  void journal_rows(std::string_view rows, int rank) {
    if (rows.empty() || master_failure_) return;
    try {
      peers_[static_cast<size_t>(rank)].samples += journal_.add_rows(rows);
      if (stopping_) journal_.sync();  // a run that is ending keeps every row it was given
    } catch (...) {
      master_failure_ = std::current_exception();
      stop(true);
    }
  }

  // A block for RANK, which wants WANT samples (none once stopping).
  void answer(int rank, std::int64_t want) {
    Pending& p = sends_.emplace_back();
    if (!stopping_) p.runs = dispatcher_.take(want, peers_[static_cast<size_t>(rank)].threads);
    MPI_Isend(p.runs.data(), static_cast<int>(p.runs.size()), MPI_INT64_T, rank, kBlock, MPI_COMM_WORLD, &p.request);
    bytes_sent_ += static_cast<std::int64_t>(p.runs.size() * sizeof(std::int64_t));
  }

  // Rank 0's own threads: keep their queue filled, take their rows. Whether there were rows.
  bool serve_local() {
    bool active = false;
    if (!stopping_ && !queue_.closed() && queue_.size() <= kLowWaterPerThread * local_threads_) {
      const std::vector<std::int64_t> runs = dispatcher_.take(kWantPerThread * local_threads_, local_threads_);
      if (runs.empty()) queue_.close();
      else queue_.push(runs);
    }
    if (team_->has_rows()) {
      const double c0 = thread_cpu_seconds();
      std::int64_t count = 0;
      const std::string rows = team_->take(count);
      journal_rows(rows, 0);
      work_cpu_ += thread_cpu_seconds() - c0;
      active = true;
    }
    if (!team_->error().empty() && failure_.empty()) {
      failure_ = "rank 0 (" + peers_[0].host + "): " + team_->error();
      stop(true);
    }
    return active;
  }

  // The other ranks' messages, all that have arrived. Whether there were any.
  bool receive() {
    bool active = false;
    for (int flag = 0;;) {
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
      if (!flag) break;
      const double c0 = thread_cpu_seconds();
      int bytes = 0;
      MPI_Get_count(&st, MPI_BYTE, &bytes);
      buf_.resize(static_cast<size_t>(bytes));
      MPI_Recv(buf_.data(), bytes, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      ++messages_;
      bytes_received_ += bytes;
      active = true;
      const std::string m(buf_.begin(), buf_.end());
      if (st.MPI_TAG == kHello) on_hello(st.MPI_SOURCE, m);
      else if (st.MPI_TAG == kWork) on_work(st.MPI_SOURCE, m);
      else if (st.MPI_TAG == kDone) on_done(st.MPI_SOURCE, m);
      work_cpu_ += thread_cpu_seconds() - c0;
    }
    return active;
  }

  void on_hello(int from, const std::string& m) {
    Peer& peer = peers_[static_cast<size_t>(from)];
    char other[64] = {}, host[256] = {};
    int threads = 0;
    std::sscanf(m.c_str(), "%63s %d %255s", other, &threads, host);
    peer.hello = true;
    peer.threads = std::max(threads, 1);
    peer.host = host;
    std::int64_t all = 0;
    for (const Peer& p : peers_) all += p.hello ? p.threads : threads_;
    dispatcher_.set_total_threads(all);
    if (hash_ != other && failure_.empty()) {
      failure_ = "rank " + std::to_string(from) + " (" + peer.host + ") runs design " + other + ", rank 0 design " +
                 hash_ + ": every rank must read the same study file with the same --set";
      stop(true);
    }
  }

  void on_work(int from, const std::string& m) {
    const std::int64_t want = leading_int(m);
    journal_rows(std::string_view(m).substr(std::min(m.size(), sizeof want)), from);
    if (want > 0) answer(from, want);
  }

  void on_done(int from, const std::string& m) {
    Peer& peer = peers_[static_cast<size_t>(from)];
    peer.done = true;
    const std::int64_t state = leading_int(m);
    const std::string why = m.substr(std::min(m.size(), sizeof state));
    if (state == kStateFailed && failure_.empty()) {
      failure_ = "rank " + std::to_string(from) + " (" + peer.host + "): " + why;
      stop(true);
    } else if (state == kStateInterrupted && !stopping_) {
      interrupted_run_ = true;
      stop(true);
    }
  }

  // Drops the blocks whose sends are done.
  void forget_sent() {
    for (auto it = sends_.begin(); it != sends_.end();) {
      int flag = 0;
      MPI_Test(&it->request, &flag, MPI_STATUS_IGNORE);
      it = flag ? sends_.erase(it) : std::next(it);
    }
  }

  void note_interrupt() {
    if (io::interrupted() && interrupted_at_ == Clock::time_point{}) {
      interrupted_run_ = true;
      interrupted_at_ = Clock::now();
      stop(true);
    }
  }

  void sync_journal() {
    if (master_failure_) return;
    try {
      if (stopping_) journal_.sync();
      else journal_.sync_if_due();
      journal_.report_progress();
    } catch (...) {
      master_failure_ = std::current_exception();
      stop(true);
    }
  }

  bool all_done() const {
    bool all_done = team_->finished() && !team_->has_rows();
    for (const Peer& p : peers_) all_done = all_done && p.done;
    return all_done;
  }

  StudyJournal& journal_;
  const int ranks_, threads_, local_threads_;
  const std::string hash_;
  std::vector<Peer> peers_;
  Dispatcher dispatcher_;
  // On the heap: when rank 0 ends without its threads (abandoned, in end()), they keep both.
  std::unique_ptr<SampleQueue> queue_owner_ = std::make_unique<SampleQueue>();
  SampleQueue& queue_ = *queue_owner_;
  std::unique_ptr<Team> team_;
  std::list<Pending> sends_;
  std::string failure_;                // why the run failed (a rank's message)
  std::exception_ptr master_failure_;  // rank 0's own (its journal could not be written)
  bool stopping_ = false, interrupted_run_ = false;
  Clock::time_point interrupted_at_{};
  std::int64_t messages_ = 0, bytes_received_ = 0, bytes_sent_ = 0;
  // The MPI thread's CPU time: in all (since cpu0_), and receiving, journaling and answering rows only.
  double cpu0_ = 0, work_cpu_ = 0;
  std::vector<char> buf_;
};

StudyRunSummary run_master(const StudyDesign& d, const StudyRunOptions& opt, int ranks) {
  const auto t0 = Clock::now();
  StudyRunSummary sum;
  sum.threads = run_threads(opt);
  sum.ranks = ranks;
  sum.shard = opt.shard;
  const std::unique_ptr<StudyJournal> journal = open_journal(d, opt);
  sum.total = journal->total();
  sum.resumed = journal->resumed();

  Master master(d, opt, ranks, sum.threads, *journal);
  master.run();
  master.end(sum);
  journal->close();
  journal->report_progress(true);
  sum.evaluated = journal->evaluated();
  sum.wall_seconds = seconds_since(t0);
  sum.parallel = master.parallel(sum);
  if (!journal->complete()) {
    master.set_unfinished_outcome(sum);
    return sum;
  }
  return finish_study(d, opt, sum, {{"mpi", sum.parallel}});
}

// ---- the other ranks -------------------------------------------------------------------

StudyRunSummary run_worker(const StudyDesign& d, const StudyRunOptions& opt) {
  StudyRunSummary sum;
  sum.worker = true;
  sum.shard = opt.shard;
  int ok = 0;
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!ok) {
    sum.outcome = StudyOutcome::failed;  // rank 0 says why
    return sum;
  }
  const int threads = run_threads(opt);
  sum.threads = threads;
  send_bytes(design_hash(d) + " " + std::to_string(threads) + " " + host_name(), 0, kHello);

  std::int64_t state = kStateDone;
  std::string why;
  SampleQueue queue;
  std::vector<std::int64_t> block;
  MPI_Request request = MPI_REQUEST_NULL;
  bool outstanding = false, no_more = false;
  try {
    Team team(d, opt.shard, threads, queue);
    auto last_send = Clock::now();
    Backoff backoff;
    for (;;) {
      bool active = false;
      if (outstanding) {
        int flag = 0;
        MPI_Status st;
        MPI_Test(&request, &flag, &st);
        if (flag) {
          outstanding = false;
          active = true;
          int count = 0;
          MPI_Get_count(&st, MPI_INT64_T, &count);
          block.resize(static_cast<size_t>(count));
          if (count == 0) {
            no_more = true;
            queue.close();
          } else if (state == kStateDone) {
            queue.push(block);
          }
        }
      }
      if (state == kStateDone && io::interrupted()) {
        state = kStateInterrupted;
        queue.cancel();
      }
      if (state == kStateDone && !team.error().empty()) {
        state = kStateFailed;
        why = team.error();
        queue.cancel();
      }
      const std::int64_t want =
          !outstanding && !no_more && state == kStateDone && queue.size() <= kLowWaterPerThread * threads
              ? kWantPerThread * threads
              : 0;
      if (want > 0 || (team.has_rows() && seconds_since(last_send) >= opt.batch_seconds)) {
        if (want > 0) {
          block.assign(static_cast<size_t>(2 * want), 0);
          MPI_Irecv(block.data(), static_cast<int>(block.size()), MPI_INT64_T, 0, kBlock, MPI_COMM_WORLD, &request);
          outstanding = true;
        }
        std::int64_t count = 0;
        const std::string rows = team.take(count);
        send_bytes(with_int(want, rows), 0, kWork);
        last_send = Clock::now();
        active = true;
      }
      if (queue.closed() && team.finished() && !outstanding) break;
      if (active) backoff.active();
      else backoff.idle();
    }
    team.join();
    std::int64_t count = 0;
    const std::string rows = team.take(count);
    if (count > 0) send_bytes(with_int(0, rows), 0, kWork);
  } catch (const std::exception& e) {
    state = kStateFailed;
    why = e.what();
    if (outstanding) MPI_Wait(&request, MPI_STATUS_IGNORE);
  }
  send_bytes(with_int(state, why), 0, kDone);
  sum.outcome = state == kStateDone ? StudyOutcome::completed
                : state == kStateInterrupted ? StudyOutcome::interrupted
                                             : StudyOutcome::failed;
  sum.message = why;
  return sum;
}

}  // namespace

StudyRunSummary run_study_mpi(const StudyDesign& d, const StudyRunOptions& opt) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  struct Finalize {
    ~Finalize() {
      if (!g_skip_finalize) MPI_Finalize();
    }
  } finalize;
  int ranks = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  // A library that defines MPI_* stubs of its own (Debian's sequential MUMPS does), loaded
  // before MPI, would answer rank 0 on every rank: refuse rather than write DIR R times.
  const MpiLaunch launch = mpi_launch_from_environment();
  if (launch.ranks > 0 && (launch.ranks != ranks || launch.rank != rank))
    throw StudyError("MPI says rank " + std::to_string(rank) + " of " + std::to_string(ranks) + ", the launcher rank " +
                     std::to_string(launch.rank) + " of " + std::to_string(launch.ranks) +
                     ": the MPI calls reach another library's stubs (link MPI before Ipopt and MUMPS)");
  if (provided < MPI_THREAD_FUNNELED)
    throw StudyError("the MPI library offers no threads (MPI_THREAD_FUNNELED); softpinch needs them across ranks");
  if (ranks == 1) return run_study(d, opt);
  return rank == 0 ? run_master(d, opt, ranks) : run_worker(d, opt);
}

}  // namespace softpinch::studies
