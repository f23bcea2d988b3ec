// `softpinch study` as a user meets it: the dry run, bad files, an unwritable folder, a study
// killed (SIGKILL) or interrupted (SIGINT) mid-run and run again, and replaying one sample.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cli_support.hpp"
#include "study_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::test;

// Starts softpinch with ARGS in the background (output to LOG); returns its pid.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
  std::string cmd = SOFTPINCH_EXE;
  for (const auto& a : args) cmd += " '" + a + "'";
  return test::start_command(cmd, log);
}

// About 2 s of work on one thread: 160 undamped, spinning 4 s runs.
fs::path long_study() {
  return write_spin_kick_study("long", {"a study long enough to be stopped", 4.0, "0.0", 16, "monte-carlo", 3});
}

TEST(StudyCli, DryRunPrintsTheDesignAndWritesNothing) {
  const fs::path dir = fresh_path("dry");
  const CommandResult r = run("study spin_map --dry-run --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("samples       132 = 132 grid points"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("axis          c_phi: 12 values, log, from 0 to 0.01"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(StudyCli, BadInputExitsTwoWithOneLineAndWritesNothing) {
  const fs::path dir = fresh_path("bad");
  const fs::path f = dir.parent_path() / "bad.toml";
  std::ofstream(f) << "[[axis]]\nname = \"c_phi\"\nfrom = 0.0\nto = 1e-2\nn = 5\nscale = \"log\"\n";
  // Each refusal is one line naming the key or flag, the value and what is allowed.
  const std::pair<std::string, std::string> cases[] = {
      {"study " + f.string() + " --out " + dir.string(),
       "softpinch: error: bad.toml: [[axis]] c_phi from = 0, to = 0.01: a log scale needs from > 0 and to > 0"},
      {"study nosuch --out " + dir.string(), "softpinch: error: study 'nosuch' not found; allowed are "},
      {"study spin_map --threads 0 --out " + dir.string(),
       "softpinch: error: --threads 0: allowed is a whole number from 1 to 4096\n"},
      {"study spin_map --set k1=-1 --out " + dir.string(),
       "softpinch: error: --set k1 = -1: allowed is a finite number > 0\n"}};
  for (const auto& [args, message] : cases) {
    const CommandResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out;
    EXPECT_EQ(r.out.rfind(message, 0), 0u) << args << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_FALSE(fs::exists(dir)) << args;
  }
  // An output path that cannot be a folder is refused before any work.
  const fs::path file = dir.parent_path() / "a_file";
  std::ofstream(file) << "x";
  const CommandResult r = run("study spin_map --out " + (file / "sub").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(file.string()), std::string::npos) << r.out;
}

TEST(StudyCli, KilledStudyResumesToTheUninterruptedResult) {
  const fs::path f = long_study();
  const fs::path whole = fresh_path("whole"), killed = fresh_path("killed");
  ASSERT_EQ(run("study " + f.string() + " --threads 2 --quiet --no-plot --out " + whole.string()).exit_code, 0);
  const std::string expected = read_file(whole / "samples.csv");

  const pid_t pid = start({"study", f.string(), "--threads", "1", "--quiet", "--no-plot", "--out", killed.string()},
                          killed.parent_path() / "killed.log");
  ASSERT_GT(pid, 0);
  const int status = signal_once_rows_written(pid, killed / "samples.csv", SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the study ended before it could be killed; make it longer";
  const long rows_at_kill = data_rows(killed / "samples.csv");
  EXPECT_GT(rows_at_kill, 0);
  EXPECT_LT(rows_at_kill, 160);
  EXPECT_FALSE(fs::exists(killed / "study.json"));

  const CommandResult again = run("study " + f.string() + " --threads 2 --no-plot --out " + killed.string());
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find(std::to_string(rows_at_kill) + " found finished"), std::string::npos) << again.out;
  EXPECT_EQ(read_file(killed / "samples.csv"), expected);
}

TEST(StudyCli, InterruptedStudyExits130AndSaysHowToContinue) {
  const fs::path f = long_study();
  const fs::path dir = fresh_path("sigint");
  const fs::path log = dir.parent_path() / "sigint.log";
  const pid_t pid = start({"study", f.string(), "--threads", "1", "--no-plot", "--out", dir.string()}, log);
  const int status = signal_once_rows_written(pid, dir / "samples.csv", SIGINT);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_file(log);
  EXPECT_NE(read_file(log).find("run the same command again to continue"), std::string::npos) << read_file(log);
  const long kept = data_rows(dir / "samples.csv");
  EXPECT_GT(kept, 0);
  const CommandResult again = run("study " + f.string() + " --threads 2 --no-plot --out " + dir.string());
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find(std::to_string(kept) + " found finished"), std::string::npos) << again.out;
  // The progress line counts the whole study, the samples found finished included.
  const size_t line = again.out.find(" 160 / 160 samples");
  ASSERT_NE(line, std::string::npos) << again.out;
  const std::string counts = again.out.substr(again.out.find('[', line) + 1,
                                              again.out.find(']', line) - again.out.find('[', line) - 1);
  long sum = 0;
  std::istringstream words(counts);
  for (std::string w; words >> w;)
    if (std::isdigit(static_cast<unsigned char>(w[0]))) sum += std::stol(w);
  EXPECT_EQ(sum, 160) << counts;
  EXPECT_EQ(data_rows(dir / "samples.csv"), 160);
}

TEST(StudyCli, ReplayedSampleEqualsItsRow) {
  const fs::path f = long_study();
  const fs::path dir = fresh_path("replay");
  ASSERT_EQ(run("study " + f.string() + " --quiet --no-plot --out " + dir.string()).exit_code, 0);
  std::istringstream rows(read_file(dir / "samples.csv"));
  std::string line;
  for (int k = 0; k <= 37; ++k) std::getline(rows, line);  // header, then samples 0..36
  const CommandResult r = run("study " + f.string() + " --sample 36 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("row           " + line + "\n"), std::string::npos) << line << "\n" << r.out;
}

// The shipped damping_decades study runs whole, its stiff top decades included (method =
// "auto": RODAS4 there), and where the spin is overdamped its final rate is the creep
// τ / c_φ of a torque that c_φ does not change: c_φ × spin_rms_final is one number over
// c_φ = 10, 100 and 1000 (measured 1.96202e-3 N m to within 1e-5 relative at each stiffness).
TEST(StudyCli, DampingDecadesRunsItsStiffDecades) {
  const fs::path dir = fresh_path("damping_decades");
  const CommandResult r = run("study damping_decades --threads 2 --quiet --no-plot --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  struct {
    std::vector<std::string> names;
    std::vector<std::vector<std::string>> rows;
  } t;
  {
    std::istringstream in(read_file(dir / "samples.csv"));
    for (std::string line; std::getline(in, line);) {
      std::vector<std::string> fields;
      std::istringstream row(line);
      for (std::string f; std::getline(row, f, ',');) fields.push_back(f);  // no quoted fields in these rows
      (t.names.empty() ? t.names : t.rows.emplace_back()) = fields;
    }
  }
  ASSERT_EQ(t.rows.size(), 48u);
  auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(t.names.begin(), t.names.end(), name) - t.names.begin());
  };
  const size_t c_phi = column("c_phi"), k1 = column("k1"), status = column("status"), rms = column("spin_rms_final");
  std::map<std::string, std::vector<double>> creep;  // by stiffness
  for (const auto& row : t.rows) {
    const double c = std::stod(row[c_phi]);
    if (c < 1e-3) continue;
    EXPECT_EQ(row[status], "held") << "c_phi " << row[c_phi] << ", k1 " << row[k1];
    if (c >= 10) creep[row[k1]].push_back(c * std::stod(row[rms]));
  }
  ASSERT_EQ(creep.size(), 4u);
  for (const auto& [k, values] : creep) {
    ASSERT_EQ(values.size(), 3u);
    for (double v : values) EXPECT_NEAR(v / values.front(), 1.0, 1e-4) << "k1 " << k;
  }
}

// A study whose every sample fails for a reason known before its run (a stiff explicit run,
// refused as bad_input sample by sample): one line saying so, with the first sample's error,
// the rows kept, no map tried (it once ended "gnuplot failed ... x range is invalid", exit 0).
TEST(StudyCli, AStudyWhoseEverySampleFailedSaysSo) {
  const fs::path f = write_study("all_failed", "[set]\nt_end = 1.0\nmethod = \"dopri5\"\nc_phi = 1e5\n[[axis]]\n"
                                              "name = \"k1\"\nvalues = [1e5, 2e5]\n");
  const fs::path dir = fresh_path("all_failed");
  const std::string says = "softpinch: error: every one of the 2 samples failed (bad_input 2), so there is nothing to "
                           "map: the first's error: t_end = 1 with method = \"dopri5\": about ";
  for (const char* option : {"", "--plot-only", "--no-plot"}) {
    const CommandResult r = run("study " + f.string() + " --quiet " + option + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << option << ": " << r.out;
    EXPECT_EQ(r.out.rfind(says, 0), 0u) << option << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << option << ": " << r.out;
    EXPECT_EQ(data_rows(dir / "samples.csv"), 2) << option;
    EXPECT_FALSE(fs::exists(dir / "map.gp")) << option;
  }
  // Its shards merged: the same line.
  const fs::path a = fresh_path("all_failed_1"), b = fresh_path("all_failed_2"), merged = fresh_path("all_failed_m");
  ASSERT_EQ(run("study " + f.string() + " --shard 1/2 --quiet --out " + a.string()).exit_code, 0);
  ASSERT_EQ(run("study " + f.string() + " --shard 2/2 --quiet --out " + b.string()).exit_code, 0);
  const CommandResult m = run("study merge " + a.string() + " " + b.string() + " --out " + merged.string());
  EXPECT_EQ(m.exit_code, 2) << m.out;
  EXPECT_EQ(m.out.rfind(says, 0), 0u) << m.out;
  EXPECT_FALSE(fs::exists(merged / "map.gp"));
}

}  // namespace
