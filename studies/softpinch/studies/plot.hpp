// Pictures drawn with gnuplot (Debian's gnuplot-nox): a script is written beside the data
// and run; without gnuplot the script stays for the user to run.
#pragma once

#include <filesystem>
#include <string>

namespace softpinch::studies {

struct PlotResult {
  bool drawn;                     // the PNG exists
  std::filesystem::path script;   // the gnuplot script written
  std::filesystem::path image;    // the PNG
  std::string message;            // why it was not drawn, if it was not
};

// The transient responses of a run, like the paper's Fig. 5: Y1 − Y2 and Z1 − Z2, Δx_i
// against Δx_di, the spin rate, M̂ against M, and E beside the paper's ΔP + W.
PlotResult plot_transients(const std::filesystem::path& trajectory_csv, const std::filesystem::path& out_dir,
                           double dxd1, double dxd2, double mass, const std::string& title);

// Runs gnuplot on a script; false with a reason when it is missing or fails.
bool run_gnuplot(const std::filesystem::path& script, std::string& message);

}  // namespace softpinch::studies
