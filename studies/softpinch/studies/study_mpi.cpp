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

#include "softpinch/studies/study_mpi_internal.hpp"

namespace softpinch::studies {

using mpi_detail::g_skip_finalize;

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
  return rank == 0 ? mpi_detail::run_master(d, opt, ranks) : mpi_detail::run_worker(d, opt);
}

}  // namespace softpinch::studies
