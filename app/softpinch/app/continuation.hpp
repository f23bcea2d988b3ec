// `softpinch continuation` as a library call: the request checked from the options as
// typed, the branch run (continuation_branch.hpp), its files and picture (continuation_files.hpp)
// and, when asked, the two-parameter curve c_φ*(setting) (hopf_curve_files.hpp), all committed
// together into DIR.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "softpinch/analysis/hopf.hpp"
#include "softpinch/app/continuation_branch.hpp"
#include "softpinch/app/continuation_files.hpp"
#include "softpinch/app/hopf_curve_files.hpp"
#include "softpinch/io/gnuplot.hpp"

namespace softpinch::app {

// The continuation command's options as the user typed them ("" where not given).
struct ContinuationOptionsText {
  std::string param;                   // NAME=START:STOP (required)
  std::string ds, ds_max, max_steps;
  std::string path_tol;                // --path-tol: the branch's path-error tolerance (scaled)
  std::string solver = "ipopt", phase = "rolling", phase_at = "midpoint";
  std::string observable = "dx1";      // a column of branch.csv, for the picture
  std::string hopf_curve;              // "c_phi" or ""
  std::string over;                    // a stiffness_damping_map study folder, or ""
  std::string at;                      // a stored starting equilibrium (--at FILE), or ""
};

// c_φ*(p) = 0 is refined along the branch until its bracket is at most this times |p|.
inline constexpr double kHopfZeroTolerance = 1e-8;

// What the branch's outputs show, checked with the request.
struct ContinuationOutputOptions {
  std::string observable = "dx1";
  bool hopf_curve = false;
  std::optional<std::filesystem::path> over;  // the study the Hopf curve is drawn over
  bool plot = true;
  bool quiet = false;                  // no progress line on stderr
};

// The request and output options from the texts, every one checked (the study of --over
// read and its axes checked too), on the checked scenario S. Throws ScenarioError naming
// the option, the text and what is allowed, and StudyError for --over.
ContinuationRequest continuation_request(const io::Scenario& s, const ContinuationOptionsText& text,
                                         ContinuationOutputOptions& outputs);

struct ContinuationReport {
  std::filesystem::path dir;
  ContinuationResult result;           // nothing is written unless result.status is done
  ContinuationFiles files;
  std::optional<io::PlotResult> plot;  // bifurcation.png, when asked for
  std::vector<analysis::HopfCurvePoint> curve;  // c_φ* at every branch point (hopf_curve)
  std::vector<analysis::HopfCurveZero> zeros;   // where c_φ*(p) reaches 0
  std::optional<HopfCurveFiles> curve_files;
  bool ended_early() const;            // the branch stopped before its end (corrector, step, error)
};

// Runs the branch with progress on stderr (unless quiet) and writes its outputs into DIR
// (nothing unless the result's status is done). Throws OutputError, StudyError and
// io::Interrupted (a stop request, stop_request.hpp).
ContinuationReport continuation_into(const ContinuationRequest& request, const ContinuationOutputOptions& outputs,
                                     const std::filesystem::path& dir);

// The outputs of a branch already run (run_continuation, status done) into DIR, as
// continuation_into writes them. Throws as continuation_into.
ContinuationReport write_continuation(const ContinuationRequest& request, const ContinuationOutputOptions& outputs,
                                      ContinuationResult result, const std::filesystem::path& dir);

}  // namespace softpinch::app
