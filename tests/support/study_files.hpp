// Study files of a test: a study design written into the test's own folder, a small study
// shared by the study engine's tests and the maps', and the spin-kick studies the command's
// study tests run (stopped, resumed, split into shards, across MPI ranks).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_files.hpp"

namespace softpinch::test {

// TEXT as test_root()/files/NAME.toml.
inline std::filesystem::path write_study(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = test_root() / "files";
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / (name + ".toml");
  std::ofstream(p) << text;
  return p;
}

// A study of the paper scenario over c_phi ∈ {0, 1e-3}, T_END s runs, and then REST (more
// axes, [random], [evaluate], ...).
inline std::string damping_study(const std::string& t_end, const std::string& rest = "") {
  return "scenario = \"paper\"\n[set]\nt_end = " + t_end + "\n[[axis]]\nname = \"c_phi\"\nvalues = [0.0, 1e-3]\n" +
         rest;
}

// A small map: c_phi ∈ {0, 1e-3} × spin_rate0 ∈ {0, 5}, 1.5 s runs, plus 3 random samples per
// cell of the contacts' mean position.
inline const std::string kSmallStudy = "# a small test study\n" + damping_study("1.5", R"([[axis]]
name = "spin_rate0"
values = [0.0, 5.0]
[random]
method = "latin-hypercube"
samples = 3
seed = 7
[[random.input]]
name = "mean_Z0"
distribution = "uniform"
low = -6e-3
high = -4e-3
)");

// A grid of KICKS initial spin rates spin_rate0 from 0 to 15 rad/s, times SAMPLES random
// contact positions mean_Z0 ∈ [−6, −4] mm each (METHOD, SEED), T_END s runs at C_PHI.
struct SpinKickStudy {
  std::string comment;
  double t_end;
  std::string c_phi;  // as the TOML text says it
  int kicks;
  std::string method;
  int seed;
  int samples = 10;
};

inline std::filesystem::path write_spin_kick_study(const std::string& name, const SpinKickStudy& st) {
  std::ostringstream text;
  text << "# " << st.comment << "\nscenario = \"paper\"\n[set]\nt_end = " << st.t_end << "\nc_phi = " << st.c_phi
       << "\n[[axis]]\nname = \"spin_rate0\"\nfrom = 0.0\nto = 15.0\nn = " << st.kicks << "\n[random]\nmethod = \""
       << st.method << "\"\nsamples = " << st.samples << "\nseed = " << st.seed
       << "\n[[random.input]]\nname = \"mean_Z0\"\nlow = -6e-3\nhigh = -4e-3\n";
  return write_study(name, text.str());
}

// A small Sobol' sensitivity study: f_d, the tied tip stiffness, c_phi, the initial rotation
// rot0_z (beyond about 0.03 rad no pose can be built) and a dummy, N = BASE_ROWS (7 N runs)
// of T_END s kicked into a spin.
inline std::filesystem::path write_sensitivity_study(const std::string& name, double t_end, int base_rows = 8) {
  std::ostringstream text;
  text << "# which settings decide a short kicked run\nscenario = \"paper\"\n[set]\nt_end = " << t_end
       << "\nspin_rate0 = 5.0\n[sensitivity]\nmethod = \"sobol\"\nsamples = " << base_rows << "\nseed = 3\n"
          "outputs = [\"held\", \"spin_rms_final\", \"M_hat_error\"]\nbootstrap = 200\n"
          "[[sensitivity.input]]\nname = \"f_d\"\nlow = 0.8\nhigh = 1.2\n"
          "[[sensitivity.input]]\nname = \"k1\"\ntied = [\"k2\"]\ndistribution = \"log-uniform\"\nlow = 2e5\nhigh = 4e5\n"
          "[[sensitivity.input]]\nname = \"c_phi\"\ndistribution = \"log-uniform\"\nlow = 1e-4\nhigh = 1e-1\n"
          "[[sensitivity.input]]\nname = \"rot0_z\"\nlow = -0.02\nhigh = 0.06\n"
          "[[sensitivity.input]]\nname = \"noise\"\ndummy = true\n";
  return write_study(name, text.str());
}

}  // namespace softpinch::test
