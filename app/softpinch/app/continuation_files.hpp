// The files of a continuation (`softpinch continuation`), staged in the command's OutputSet:
//   branch.csv              one row per branch point: the setting, the arclength, X_d and its
//                           observables, the checks (balance residual, the family's four zero
//                           eigenvalues), the spectral abscissa, the verdict, the spin mode;
//   branch_eigenvalues.csv  the non-zero spectrum of every point (one row per eigenvalue);
//   special_points.csv      folds and Hopf points, as the branch rows plus the type;
//   branch.json             the request, the start, how the branch ended, the special points;
//   bifurcation.png (.gp)   an observable of X_d against the setting (solid where stable,
//                           dashed where unstable, special points marked) over the real parts
//                           of the eigenvalues along the branch.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "softpinch/app/continuation_branch.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/gnuplot.hpp"

namespace softpinch::app {

// The observables a bifurcation picture can show (columns of branch.csv).
const std::vector<std::string>& branch_observables();

struct ContinuationFiles {
  io::AtomicFile* branch_csv = nullptr;
  io::AtomicFile* eigenvalues_csv = nullptr;
  io::AtomicFile* special_csv = nullptr;
  std::vector<std::string> json_non_finite;  // pointers of non-finite numbers in branch.json
  long csv_non_finite = 0;                   // non-finite numbers written as nan/inf in the CSVs
};

// The text of branch.csv and of special_points.csv (every number with 17 significant
// digits, so it reads back exactly); NON_FINITE, when given, counts those written as nan/inf.
std::string branch_csv(const ContinuationRequest& request, const ContinuationResult& result,
                       long* non_finite = nullptr);
std::string special_points_csv(const ContinuationRequest& request, const ContinuationResult& result,
                               long* non_finite = nullptr);

// Stages DIR/branch.csv, branch_eigenvalues.csv, special_points.csv and branch.json.
ContinuationFiles write_continuation_files(io::OutputSet& set, const std::filesystem::path& dir,
                                           const ContinuationRequest& request, const ContinuationResult& result);

// DIR/bifurcation.gp and bifurcation.png in SET; OBSERVABLE is one of branch_observables().
io::PlotResult plot_bifurcation(io::OutputSet& set, ContinuationFiles& files, const std::filesystem::path& dir,
                            const ContinuationRequest& request, const ContinuationResult& result,
                            const std::string& observable);

}  // namespace softpinch::app
