// Rank 0 of the MPI runner: its own threads, the journal, and the blocks it hands out.
#include "softpinch/studies/study_mpi_internal.hpp"

namespace softpinch::studies::mpi_detail {

namespace {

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
    team_ = std::make_unique<Team>(d, opt, local_threads_, queue_);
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

}  // namespace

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


}  // namespace softpinch::studies::mpi_detail
