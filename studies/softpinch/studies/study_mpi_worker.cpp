// Every rank but 0 in the MPI runner: asks rank 0 for blocks, evaluates them on its threads
// and sends the rows back.
#include "softpinch/studies/study_mpi_internal.hpp"

namespace softpinch::studies::mpi_detail {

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
    Team team(d, opt, threads, queue);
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


}  // namespace softpinch::studies::mpi_detail
