// Refused commands as a class: every bad input below, of every command, exits 2 with exactly
// one line that begins `softpinch: error:`, and creates no folder and no file (run in an
// empty folder, with the default out/ and an --out inside it). The cases are the classes of
// docs/studies.md "Checks" and README "Outputs, limits, interrupts": options accepted and
// ignored, a study checked whole, overrides a varied setting would replace, runaway costs.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cli_support.hpp"
#include "study_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch::test;

// The study files the cases read, in the test's files folder (outside the run's folder).
std::string study(const std::string& name, const std::string& text) { return write_study(name, text).string(); }

const std::string kGrid = "[set]\nt_end = 0.1\n[[axis]]\nname = \"k1\"\ntied = [\"k2\"]\nvalues = [1e5, 2e5]\n";

struct Case {
  std::string args;  // after the executable; OUT stands for an --out folder inside the run's folder
  std::string says;  // a part of the one line
};

// A named pipe nobody writes to, shared by the test processes (made by the first; another's
// EEXIST is fine): opening it for reading would block.
std::string fifo() {
  static const std::string path = [] {
    const fs::path p = fs::temp_directory_path() / "softpinch_refused_cases.fifo";
    if (!fs::is_fifo(p)) {
      fs::remove(p);
      ::mkfifo(p.c_str(), 0600);
    }
    return p.string();
  }();
  return path;
}

std::vector<Case> cases() {
  const std::string empty = study("empty", "# only a comment\n");
  const std::string metric = study("metric", kGrid + "[maps]\nmetric = \"spin_zeta\"\n");
  const std::string scatter = study("scatter", kGrid + "[maps]\nscatter = [\"k1\", \"k1\"]\n");
  const std::string units = study("units", "[[axis]]\nname = \"k1\"\ntied = [\"c_phi\"]\nvalues = [1e5, 2e5]\n");
  const std::string set_varied = study("set_varied", "[set]\nk2 = 3e5\n" + kGrid.substr(kGrid.find("[[axis]]")));
  const std::string settle = study("settle", kGrid + "[evaluate]\nsettle_time = 5.0\n");
  const std::string long_settle = study("long_settle", kGrid + "[evaluate]\nstability = true\nsettle_time = 1e12\n");
  const std::string quoted_number = study("quoted_number", "[set]\nk1 = \"3e5\"\n" + kGrid.substr(kGrid.find("[[axis]]")));
  const std::string quoted_bool = study("quoted_bool", "[set]\ngravity_compensation = \"true\"\n" + kGrid.substr(kGrid.find("[[axis]]")));
  const std::string only_dummy = study("only_dummy", "[sensitivity]\nmethod = \"sobol\"\nsamples = 4\nseed = 1\n"
                                                     "outputs = [\"held\"]\n[[sensitivity.input]]\nname = \"noise\"\n"
                                                     "dummy = true\n");
  const std::string at = std::string(SOFTPINCH_TEST_SCENARIOS) + "/paper_equilibrium.json";
  return {
      // A study checked whole before its first sample.
      {"study " + empty + " --out OUT", "a study needs an axis"},
      {"study " + metric + " --out OUT", "[maps] metric = \"spin_zeta\""},
      {"study " + scatter + " --out OUT", "[maps] scatter"},
      {"study " + units + " --out OUT", "tie of settings of one unit"},
      {"study " + set_varied + " --out OUT", "[set] k2="},
      {"study spin_map --set c_phi=1e-3 --out OUT", "--set c_phi=1e-3: c_phi is varied by [[axis]] c_phi"},
      {"study " + settle + " --out OUT", "[evaluate] settle_time: used only with stability = true"},
      // Runaway costs, refused up front with the settings that make them.
      {"study spin_map --set h_max=1e-8 --out OUT", "t_end = 10 s with h_max = 1e-08 s: at least 1e+09"},
      {"study " + long_settle + " --out OUT", "settle_time = 1e+12 s"},
      {"study spin_map --max-samples 100 --out OUT", "132 samples"},
      {"simulate paper --set c_phi=1e5 --set method=dopri5 --t-end 10 --out OUT", "the run is stiff"},
      // Options accepted and ignored, and empty ones.
      {"study spin_map --view --out OUT", "--view"},
      {"study spin_map --shard '' --out OUT", "--shard ''"},
      {"study spin_map --out ''", "--out ''"},
      {"study spin_map --sample 3 --fresh --out OUT", "--sample 3 with --fresh"},
      {"study spin_map --plot-only --fresh --out OUT", "--plot-only with --fresh"},
      {"study spin_map --threads 1.5 --out OUT", "--threads 1.5: allowed is a whole number from 1 to 4096"},
      {"study spin_map --plot-only --out OUT", "holds no design.json"},
      {"study spin_map --sample 132 --out OUT", "--sample 132: allowed is 0 to 131"},
      {"simulate paper --out ''", "--out ''"},
      {"simulate '' --out OUT", "scenario ''"},
      {"equilibrium paper --out ''", "--out ''"},
      {"stability paper --hopf '' --out OUT", "--hopf ''"},
      {"stability paper --sweep c_phi=1e-3:1e-2:1 --out OUT", "N = 1 is the one value START"},
      {"continuation paper --set k1=1e5 --param k=3e5:2e4 --out OUT", "--set k1=1e5 beside --param k=3e5:2e4"},
      {"continuation paper --param k=3e5:2e4 --max-steps 0 --out OUT", "--max-steps"},
      {"continuation paper --param k=3e5:2e4 --ds-max 1e-12 --out OUT", "--ds-max = 1e-12: allowed is at least the smallest step 1e-07"},
      {"view ''", "DIR ''"},
      {"continuation paper --param g=0:9.81 --out OUT", "START = 0: a branch does not start where its setting vanishes"},
      // Messages that name what was given.
      {"simulate paper --set f_d=1e-300 --out OUT", "f_d = 1e-300"},
      {"simulate " + (fs::path(empty).parent_path()).string() + " --out OUT", "is a folder"},
      {"study " + (fs::path(empty).parent_path()).string() + " --out OUT", "is a folder"},
      {"simulate paper --out OUT/" + std::string(300, 'a') + "/x", "characters)"},
      // A FIFO as the stored equilibrium: refused at once, not a blocked open.
      {"stability paper --at " + fifo() + " --out OUT", "not a regular file"},
      {"continuation paper --at " + fifo() + " --param k=3e5:2e5 --out OUT", "not a regular file"},
      // A study file that is a FIFO (or <(...)) is no file to read again: refused as such.
      {"study " + fifo() + " --out OUT", "is not a regular file (a FIFO such as <(...)"},
      {"simulate " + fifo() + " --out OUT", "is not a regular file (a FIFO such as <(...)"},
      // Silent acceptances, refused: strings in [set], a sensitivity design of the dummy alone,
      // a stored point the polish would move (as continuation refuses it).
      {"study " + quoted_number + " --out OUT", "[set] k1 = \"3e5\": allowed is a finite number > 0"},
      {"study " + quoted_bool + " --out OUT", "[set] gravity_compensation = \"true\": allowed is true or false"},
      {"study " + only_dummy + " --out OUT", "noise dummy = true is the only input"},
      {"stability paper --set f_d=1.5 --at " + at + " --out OUT", "its point is not an equilibrium of the scenario"},
      // A continuation that cannot reach STOP within --max-steps, refused before it starts.
      {"continuation paper --param k=3e5:2e5 --ds-max 1e-7 --max-steps 1000000 --out OUT",
       "at least 3333334 steps"},
      {"study spin_map --max-samples 1e999 --out OUT", "--max-samples 1e999: allowed is a finite whole number >= 1"},
      // A control character in --out would break the pictures' scripts.
      {"simulate paper --out \"OUT/a$(printf '\\nb')\"", "holds a control character"},
  };
}

class Refused : public ::testing::TestWithParam<size_t> {};

TEST_P(Refused, OneErrorLineAndNothingCreated) {
  const Case c = cases()[GetParam()];
  const fs::path cwd = fresh_dir("run");
  std::string args = c.args;
  for (size_t at; (at = args.find("OUT")) != std::string::npos;) args.replace(at, 3, (cwd / "out_dir").string());
  const CommandResult r = run_command("cd '" + cwd.string() + "' && " + kExe + " " + args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
  EXPECT_EQ(r.out.rfind("softpinch: error: ", 0), 0u) << args << "\n" << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << "\n" << r.out;
  EXPECT_NE(r.out.find(c.says), std::string::npos) << args << "\nwants: " << c.says << "\n" << r.out;
  EXPECT_TRUE(fs::is_empty(cwd)) << args << ": left " << fs::directory_iterator(cwd)->path();
}

INSTANTIATE_TEST_SUITE_P(Cases, Refused, ::testing::Range<size_t>(0, 44));

TEST(Refused, TheCaseListIsRunWhole) { EXPECT_EQ(cases().size(), 44u); }

}  // namespace
