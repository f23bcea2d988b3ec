// Running a study over MPI ranks: `mpirun -n R softpinch study FILE [--threads T]`
// (docs/studies.md, "Across machines").
//
// Rank 0 is the master: it owns DIR (StudyJournal: design.json, samples.csv, resuming),
// hands out blocks of pending sample indices to the ranks that ask for them, appends the
// rows they send back (samples_csv_row's text, completion order) in synced batches, and at
// the end sorts samples.csv and writes study.json and basin.csv (finish_study), as run_study
// does. It also evaluates samples itself with T threads while one more thread (the MPI one)
// mostly sleeps between polls. Every other rank evaluates its blocks with T threads and
// asks for the next block before its queue runs dry, so no rank idles while work is left.
// Sample i's row depends on nothing but (design, i), so samples.csv and the statistics are
// those of one process, bit for bit.
//
// A rank that fails (its design differs, an exception) ends the run: rank 0 syncs every row
// it received, the others stop after their current samples, and the run reports `failed`
// with the rank and the reason. SIGINT/SIGTERM (mpirun sends SIGTERM to every rank when one
// is killed) stop it the same way with `interrupted`. Running again continues.
//
// The header has no MPI in it; run_study_mpi exists only in builds with MPI
// (SOFTPINCH_WITH_MPI, CMake option SOFTPINCH_WITH_MPI).
#pragma once

#include <cstdlib>

#include "softpinch/studies/study_run.hpp"

namespace softpinch::studies {

// Whether an MPI launcher (mpirun/mpiexec of Open MPI, MPICH or Intel MPI, srun) started
// this process, and how many ranks it says there are (0: it does not say).
struct MpiLaunch {
  bool launched = false;
  int ranks = 0;  // 0: not said
  int rank = 0;
};
inline MpiLaunch mpi_launch_from_environment() {
  MpiLaunch l;
  for (const char* size : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(size)) {
      l.launched = true;
      l.ranks = std::atoi(v);
      break;
    }
  for (const char* rank : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"})
    if (const char* v = std::getenv(rank)) {
      l.launched = true;
      l.rank = std::atoi(v);
      break;
    }
  return l;
}

// Runs the study on every rank of MPI_COMM_WORLD; each rank calls it with the same design
// and options (threads may differ). It initialises MPI (threads funnelled through the calling
// thread) and finalises it. With one rank it is run_study. Rank 0 returns the run's summary
// (with `parallel`: ranks, threads, blocks, messages and the master's time per sample); the
// others return worker = true. Throws, on rank 0, what run_study throws before any sample.
StudyRunSummary run_study_mpi(const StudyDesign& d, const StudyRunOptions& opt);

}  // namespace softpinch::studies
