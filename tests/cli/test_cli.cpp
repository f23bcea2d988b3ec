// The softpinch command line as a user meets it: outputs, stop statuses, bad input that
// exits 2 with one clear line and writes nothing, the exit-code scheme, all-or-nothing
// outputs on a full disk, interrupts at every stage, refused unbounded runs, and messages
// that name what the user wrote.
#include <algorithm>
#include <array>
#include <chrono>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cli_support.hpp"
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::test;

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

long lines(const std::string& s) { return std::count(s.begin(), s.end(), '\n'); }

// Earlier outputs, one distinct line each, to be found byte for byte after a failed run.
std::map<std::string, std::string> plant_old_outputs(const fs::path& dir, const std::vector<std::string>& names) {
  fs::create_directories(dir);
  std::map<std::string, std::string> old;
  for (const auto& n : names) {
    old[n] = "earlier " + n + "\n";
    std::ofstream(dir / n, std::ios::binary) << old[n];
  }
  return old;
}

void expect_unchanged(const fs::path& dir, const std::map<std::string, std::string>& old) {
  for (const auto& [name, text] : old) {
    // Not read through a link: a renamed link to /dev/full reads as endless zeros.
    if (!fs::is_regular_file(fs::symlink_status(dir / name))) {
      ADD_FAILURE() << name << " is no longer the regular file it was";
      continue;
    }
    EXPECT_EQ(read_file(dir / name), text) << name << " changed";
  }
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".partial") << "left behind: " << e.path();
}

// paper's X_d, stored: `stability --at` only polishes it (milliseconds, not a search).
const std::string kAtEquilibrium = "--at " + std::string(SOFTPINCH_TEST_SCENARIOS) + "/paper_equilibrium.json";

const std::vector<std::string> kSimulateOutputs = {"trajectory.csv", "summary.json", "transients.gp",
                                                   "transients.png"};

// softpinch started directly (fork and exec), for the tests that signal it.
struct Child {
  pid_t pid = -1;
  int out = -1;  // its stdout and stderr
  std::string text;

  Child(const std::vector<std::string>& args, const std::vector<std::string>& env) {
    int p[2];
    if (pipe(p) != 0) return;
    pid = fork();
    if (pid == 0) {
      dup2(p[1], STDOUT_FILENO);
      dup2(p[1], STDERR_FILENO);
      close(p[0]);
      close(p[1]);
      for (const auto& e : env) putenv(strdup(e.c_str()));
      std::vector<char*> argv = {const_cast<char*>(SOFTPINCH_EXE)};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(SOFTPINCH_EXE, argv.data());
      _exit(127);
    }
    close(p[1]);
    out = p[0];
  }
  // Reads its output until TEXT appears (true) or the output ends (false).
  bool read_until(const std::string& needle) {
    char buf[4096];
    while (text.find(needle) == std::string::npos) {
      const ssize_t n = read(out, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      text.append(buf, static_cast<std::size_t>(n));
    }
    return true;
  }
  // Its exit code (128 + N when a signal N ended it), after reading the rest of its output.
  int finish() {
    read_until(std::string(1, '\0'));  // never in the text: reads to the end
    close(out);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
};

// Gone, or a zombie nobody has reaped yet (it runs nothing).
bool process_gone(pid_t pid) {
  for (int i = 0; i < 500; ++i) {  // a killed process takes a moment to die
    if (kill(pid, 0) != 0 && errno == ESRCH) return true;
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(stat, line);
    const auto paren = line.rfind(')');
    if (paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'Z') return true;
    usleep(10000);
  }
  return false;
}

// Each command's help: exit 0, its own usage line, its own one-line description and an
// option only it has (its help text, app/cli/cmd_*.cpp).
struct HelpCase {
  const char* command;      // after `softpinch`
  const char* usage;        // the usage line's tail, after "Usage: <exe> "
  const char* description;  // from the command's own description
  const char* option;       // one of the command's own options
};

class CliHelp : public ::testing::TestWithParam<HelpCase> {};

TEST_P(CliHelp, NamesTheCommandItsPurposeAndItsOptions) {
  const HelpCase& c = GetParam();
  const CommandResult r = run(std::string(c.command) + " --help");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(std::string(SOFTPINCH_EXE) + " " + c.usage), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(c.description), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(c.option), std::string::npos) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    EveryCommand, CliHelp,
    ::testing::Values(
        HelpCase{"simulate", "simulate [OPTIONS] [scenario]",
                 "simulate the closed loop; writes DIR/trajectory.csv, DIR/summary.json and DIR/transients.png", "--t-end T"},
        HelpCase{"desired-compression", "desired-compression [OPTIONS] [scenario]",
                 "print F, dx_d1 and dx_d2 of Eq. 35", "--set NAME"},
        HelpCase{"parameters", "parameters [OPTIONS] [scenario]",
                 "list every setting (table, name, value, unit, meaning)", "--set NAME"},
        HelpCase{"stability", "stability [OPTIONS] [scenario]",
                 "eigenvalues of the linearised closed loop at an equilibrium", "--sweep SPEC"},
        HelpCase{"equilibrium", "equilibrium [OPTIONS] [scenario]",
                 "writes DIR/equilibrium.json", "--from-simulation T"},
        HelpCase{"study", "study [OPTIONS] [study] [SUBCOMMAND]",
                 "a parameter study over a grid and/or random inputs, in parallel and resumable", "--shard I/N"},
        HelpCase{"view", "view [OPTIONS] DIR", "an interactive 3-D view of the run in DIR", "output folder of `softpinch simulate`"},
        HelpCase{"continuation", "continuation [OPTIONS] [scenario]",
                 "follow X_d along one setting: the branch, its stability, folds and Hopf points", "--param SPEC"},
        HelpCase{"study merge", "study merge [OPTIONS] shards...", "join the finished shards of a study", "--study FILE"}),
    [](const ::testing::TestParamInfo<HelpCase>& info) {
      std::string name = info.param.command;
      for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return name;
    });

// The top-level help lists every command with its description, and the exit codes.
TEST(Cli, HelpListsEveryCommand) {
  const CommandResult r = run("--help");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(std::string(SOFTPINCH_EXE) + " [OPTIONS] SUBCOMMAND"), std::string::npos) << r.out;
  for (const char* cmd : {"simulate", "desired-compression", "parameters", "stability", "equilibrium", "study", "view",
                          "continuation"})
    EXPECT_NE(r.out.find(std::string("\n  ") + cmd + " "), std::string::npos) << cmd << ": " << r.out;
  EXPECT_NE(r.out.find("Exit codes: 0 done;"), std::string::npos) << r.out;
}

TEST(Cli, DesiredCompressionPrintsEq35) {
  const CommandResult r = run("desired-compression paper");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("F     = 2.227510807"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dx_d1 = 0.0027248919"), std::string::npos) << r.out;
}

TEST(Cli, SimulateWritesTrajectorySummaryAndPicture) {
  const fs::path dir = fresh_path("paper");
  const CommandResult r = run("simulate paper --t-end 1 --dt-out 0.01 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("status        held"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(dir / "trajectory.csv"));
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "trajectory.csv.partial"));
  std::ifstream csv(dir / "trajectory.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,q11,q20,q21,", 0), 0u) << header;
  for (const char* col : {",spin_rate,", ",dx1,", ",dY,", ",f1,", ",lambda_Y1,", ",M_hat,", ",E,", ",D,",
                          ",paper_dP_W,", ",constraint_residual,", ",rim2_deg"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 101);  // t = 0, 0.01, ..., 1

  const nlohmann::json j = read_json(dir / "summary.json");
  for (const char* key : {"status", "t_end", "steps", "rhs_evaluations", "wall_seconds", "energy_initial",
                          "energy_final", "dissipated", "energy_identity_error", "max_energy_increase",
                          "max_constraint_residual", "max_rim_angle_deg", "desired_compression", "parameters",
                          "final"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"q", "x", "quaternion", "v", "dx", "dY", "dZ", "M_hat", "spin_rate"})
    EXPECT_TRUE(j["final"].contains(key)) << key;
  EXPECT_EQ(j["status"], "held");
  EXPECT_EQ(j["t_end"].get<double>(), 1.0);
  EXPECT_EQ(j["final"]["v"].size(), 9u);
  EXPECT_EQ(j["parameters"]["k1"].get<double>(), 3e5);
  EXPECT_LT(j["energy_identity_error"].get<double>(), 1e-8);
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(dir / "transients.png"));
  }
}

// Each failure of MODEL.md §4, caused by a scenario made for it, ends the run there.
class StopStatus : public ::testing::TestWithParam<const char*> {};

TEST_P(StopStatus, ScenarioStopsWithItsStatus) {
  const std::string status = GetParam();
  const fs::path dir = fresh_path(status);
  const CommandResult r = run("simulate " + std::string(SOFTPINCH_TEST_SCENARIOS) + "/" + status + ".toml --t-end 3 --no-plot --out " +
                    dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = read_json(dir / "summary.json");
  EXPECT_EQ(j["status"], status);
  EXPECT_LT(j["t_end"].get<double>(), 3.0);
  // The run ends on the boundary, not past it.
  const double r1 = j["parameters"]["r1"], r2 = j["parameters"]["r2"];
  const double dx1 = j["final"]["dx"][0], dx2 = j["final"]["dx"][1];
  if (status == "contact_lost") {
    EXPECT_LT(std::min(dx1, dx2), 1e-9);
  } else if (status == "tip_crushed") {
    EXPECT_LT(std::min(r1 - dx1, r2 - dx2), 1e-9);
  } else if (status == "past_rim") {
    EXPECT_NEAR(j["max_rim_angle_deg"].get<double>(), 90.0, 1e-6);
  }
  EXPECT_TRUE(fs::exists(dir / "trajectory.csv"));
}

INSTANTIATE_TEST_SUITE_P(AllFailures, StopStatus,
                         ::testing::Values("contact_lost", "tip_crushed", "off_face", "past_rim"));

// Bad input: non-zero exit, one line naming the problem, and no output folder at all.
class BadInput : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(BadInput, ExitsNonZeroWithOneLineAndWritesNothing) {
  const auto [args, expected] = GetParam();
  const fs::path dir = fresh_path("bad");
  const CommandResult r = run(std::string("simulate ") + args + " --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_LT(r.out.size(), 250u) << "a long value is shortened: " << r.out;
  EXPECT_FALSE(fs::exists(dir)) << "wrote output for bad input: " << args;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(std::pair{"paper --set k1=0", "k1 = 0: allowed is a finite number > 0"},
                      std::pair{"paper --set k1=stiff", "k1 = 'stiff'"},
                      std::pair{"paper --set kk=1", "unknown name 'kk'"},
                      std::pair{"paper --set dx1_0=0.01", "dx1_0 = 0.01"},
                      std::pair{"paper --set mean_Z0=0.02", "|Z_i| < d/2"},
                      std::pair{"paper --t-end -1", "--t-end -1: allowed is a finite number > 0"},
                      std::pair{"paper --dt-out 0", "--dt-out 0: allowed is a number > 0"},
                      std::pair{"paper --set dt_out=0", "dt_out = 0: allowed is a number > 0"},
                      std::pair{"nowhere", "scenario 'nowhere' not found"},
                      std::pair{"paper --set rot0_z=-0.15", "past the rim"},
                      // A derived value's error names the input that made it.
                      std::pair{"paper --set f_d=1e300", "error: f_d = 1e+300 gives dx_d1"},
                      std::pair{"paper --set k1=1e-300", "error: k1 = 1e-300 gives dx_d1 = 0.05 m"},
                      std::pair{"paper --t-end 0.001", "error: --t-end 0.001: allowed is t_end >= dt_out"},
                      // One number grammar: no hexadecimal, a sign allowed.
                      std::pair{"paper --t-end 0x1p1", "--t-end 0x1p1: allowed is a finite number > 0"},
                      std::pair{"paper --set k1=3e5x", "k1 = '3e5x'"},
                      // Long values are shortened.
                      std::pair{"paper --set k1=aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"
                                "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"
                                "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"
                                "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa",
                                "characters): allowed is a finite number > 0"},
                      // Runs that cannot finish or would write an absurd amount.
                      std::pair{"paper --t-end 1e12", "--t-end 1e12 with dt_out = 0.002: 5e+14 trajectory rows"},
                      std::pair{"paper --set dt_out=1e-300", "raise the limit with --max-rows"},
                      std::pair{"paper --set method=rk4 --set dt=1e-300", "raise the limit with --max-steps"},
                      std::pair{"paper --t-end 0.05 --dt-out 0.01 --max-rows 5", "7 trajectory rows"},
                      std::pair{"paper --max-rows 0", "--max-rows 0: allowed is a whole number >= 1"}));

TEST(Cli, RerunsAreBitIdentical) {
  const fs::path a = fresh_path("rerun_a"), b = fresh_path("rerun_b");
  ASSERT_EQ(run("simulate paper --t-end 0.5 --no-plot --out " + a.string()).exit_code, 0);
  ASSERT_EQ(run("simulate paper --t-end 0.5 --no-plot --out " + b.string()).exit_code, 0);
  EXPECT_EQ(read_file(a / "trajectory.csv"), read_file(b / "trajectory.csv"));
  nlohmann::json ja = read_json(a / "summary.json"), jb = read_json(b / "summary.json");
  ja.erase("wall_seconds");
  jb.erase("wall_seconds");
  EXPECT_EQ(ja, jb);
}

// ---- The exit-code scheme: 0 done, 1 not converged, 2 bad input or I/O, 3 integration
// failed, 130 interrupted. -------------------------------------------------------------

TEST(ExitCodes, HelpDocumentsTheScheme) {
  for (const char* cmd : {"--help", "simulate --help", "equilibrium --help", "stability --help"}) {
    const CommandResult r = run(cmd);
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("Exit codes: 0 done; 1 an analysis did not converge"), std::string::npos) << cmd << r.out;
    EXPECT_NE(r.out.find("130 interrupted"), std::string::npos) << cmd;
  }
}

TEST(ExitCodes, ParserErrorsAreBadInputWithOneLine) {
  for (const char* cmd : {"simulate --bogus", "simulate paper extra", "stability --solver fast", ""}) {
    const CommandResult r = run(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.out;
    EXPECT_EQ(lines(r.out), 1) << cmd << ": " << r.out;
    EXPECT_EQ(r.out.rfind("softpinch: error: ", 0), 0u) << r.out;
  }
}

// The report on stdout is an output too.
TEST(ExitCodes, AFullStandardOutputIsAnIoFailure) {
  EXPECT_EQ(run("desired-compression paper >/dev/full").exit_code, 2);
  EXPECT_EQ(run("desired-compression paper >/dev/null").exit_code, 0);
}

TEST(ExitCodes, AMistypedCommandSuggestsTheRightOne) {
  const CommandResult r = run("simulat paper");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown command 'simulat'; did you mean 'simulate'?"), std::string::npos) << r.out;
  EXPECT_NE(run("equilbrium").out.find("did you mean 'equilibrium'?"), std::string::npos);
}

// integration_failed at t = 0 is a failure, not "done": exit 3, and a summary that says so.
TEST(ExitCodes, IntegrationFailedAtTheStartIs3) {
  for (const char* set : {"--set rtol=1e-300 --set atol=1e-300", "--set M_hat0=1e300"}) {
    const fs::path dir = fresh_path("integration_failed");
    const CommandResult r = run(std::string("simulate paper --t-end 0.1 --no-plot ") + set + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 3) << set << ": " << r.out;
    EXPECT_NE(r.out.find("softpinch: integration failed at t = 0 s"), std::string::npos) << r.out;
    const nlohmann::json j = read_json(dir / "summary.json");
    EXPECT_EQ(j["status"], "integration_failed");
    EXPECT_DOUBLE_EQ(j["t_end"].get<double>(), 0.0);
    EXPECT_NE(j.value("failed_check", std::string("none")), "none");
  }
}

// Non-finite numbers never reach JSON as null, and are listed where they are.
TEST(ExitCodes, NonFiniteNumbersAreFlagged) {
  const fs::path dir = fresh_path("non_finite");
  const CommandResult r = run("simulate paper --t-end 0.1 --no-plot --set M_hat0=1e300 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 3) << r.out;
  const std::string text = read_file(dir / "summary.json");
  EXPECT_EQ(text.find("null"), std::string::npos) << text;
  const nlohmann::json j = nlohmann::json::parse(text);
  ASSERT_TRUE(j.contains("non_finite") && !j["non_finite"].empty()) << text;
  const std::string first = j["non_finite"][0];
  EXPECT_TRUE(j[nlohmann::json::json_pointer(first)].is_string()) << first;
  EXPECT_NE(r.out.find("non-finite numbers in summary.json (" + first), std::string::npos) << r.out;
  // A run without them lists none.
  const fs::path ok = fresh_path("finite");
  ASSERT_EQ(run("simulate paper --t-end 0.1 --no-plot --out " + ok.string()).exit_code, 0);
  EXPECT_TRUE(read_json(ok / "summary.json")["non_finite"].empty());
  EXPECT_EQ(read_json(ok / "summary.json")["trajectory_non_finite"]["rows"], 0);
}

// A rest point not reached: "not converged" first, exit 1; stability writes nothing then.
TEST(ExitCodes, NotConvergedIs1AndSaysSoFirst) {
  const std::string scenario = std::string(SOFTPINCH_TEST_SCENARIOS) + "/tip_crushed.toml";
  const fs::path dir = fresh_path("not_converged");
  const CommandResult r = run("equilibrium " + scenario + " --solver nlopt --out " + dir.string());
  ASSERT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(r.out.rfind("softpinch: not converged: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("status        not converged: "), std::string::npos) << r.out;
  EXPECT_FALSE(read_json(dir / "equilibrium.json")["converged"].get<bool>());

  const CommandResult s = run("stability " + scenario + " --solver nlopt --out " + dir.string());
  EXPECT_EQ(s.exit_code, 1) << s.out;
  EXPECT_EQ(s.out.rfind("softpinch: not converged: ", 0), 0u) << s.out;
  EXPECT_FALSE(fs::exists(dir / "stability.json"));
}

TEST(ExitCodes, UnboundedEquilibriumRunsAreRefused) {
  const fs::path dir = fresh_path("unbounded");
  for (const char* opt : {"--from-simulation 1e9", "--compare-simulation 1e9"}) {
    const CommandResult r = run(std::string("equilibrium paper ") + opt + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find(std::string(opt) + " with h_max = 0.01: at least 1e+11 integration steps"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("--max-steps"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir));
  // The grammar of every other number: hexadecimal is not one.
  EXPECT_EQ(run("equilibrium paper --from-simulation 0x1p1 --out " + dir.string()).exit_code, 2);
}

// ---- Outputs change together or not at all --------------------------------------------

// A full disk under one of simulate's outputs (its .partial a link to /dev/full): exit 2,
// one line naming the file, every earlier output as it was, no .partial left.
class FullDisk : public ::testing::TestWithParam<const char*> {};

TEST_P(FullDisk, SimulateKeepsEveryEarlierOutput) {
  const std::string full = GetParam();
  if (full == "transients.png" && !have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path dir = fresh_path("full_" + full);
  const auto old = plant_old_outputs(dir, kSimulateOutputs);
  fs::create_symlink("/dev/full", dir / (full + ".partial"));
  const CommandResult r = run("simulate paper --t-end 0.2 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find((dir / full).string()), std::string::npos) << r.out;
  expect_unchanged(dir, old);
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir / (full + ".partial"))));
}

INSTANTIATE_TEST_SUITE_P(EachOutput, FullDisk,
                         ::testing::Values("trajectory.csv", "summary.json", "transients.gp", "transients.png"));

// A sweep's rows on a full disk: today's code exited 0 with a cut file.
TEST(FullDisk, StabilitySweepKeepsEveryEarlierOutput) {
  for (const char* full : {"stability_sweep.csv", "stability_sweep_eigenvalues.csv", "stability.json"}) {
    const fs::path dir = fresh_path(std::string("full_") + full);
    const auto old = plant_old_outputs(dir, {"stability.json", "stability_sweep.csv", "stability_sweep_eigenvalues.csv"});
    fs::create_symlink("/dev/full", dir / (std::string(full) + ".partial"));
    const CommandResult r =
        run("stability paper " + kAtEquilibrium + " --no-plot --sweep c_phi=1e-4:1e-2:40:log --out " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << full << ": " << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find((dir / full).string()), std::string::npos) << r.out;
    expect_unchanged(dir, old);
  }
}

// The case: a sweep onto a really full file system (a 64 KiB tmpfs).
TEST(FullDisk, StabilitySweepOntoASmallTmpfs) {
  const fs::path dir = fresh_path("tmpfs");
  fs::create_directories(dir);
  if (mount("tmpfs", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "; needs root); the /dev/full "
                 << "cases cover the same paths";
  struct Unmount {
    fs::path d;
    ~Unmount() { umount2(d.c_str(), MNT_DETACH); }
  } unmount{dir};
  const auto old = plant_old_outputs(dir, {"stability.json", "stability_sweep.csv", "stability_sweep_eigenvalues.csv"});
  const CommandResult r =
      run("stability paper " + kAtEquilibrium + " --no-plot --sweep c_phi=1e-6:1e-2:400:log --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("No space left on device"), std::string::npos) << r.out;
  expect_unchanged(dir, old);
}

TEST(Outputs, AFolderWhereAFileGoesIsRefusedBeforeTheRun) {
  const fs::path dir = fresh_path("folder_in_place");
  const auto old = plant_old_outputs(dir, {"trajectory.csv"});
  fs::create_directories(dir / "summary.json");
  const CommandResult r = run("simulate paper --t-end 0.1 --no-plot --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find((dir / "summary.json").string() + ": it is a folder"), std::string::npos) << r.out;
  expect_unchanged(dir, old);

  const fs::path file = fresh_path("out_is_a_file");
  fs::create_directories(file.parent_path());
  std::ofstream(file) << "x";
  const CommandResult f = run("simulate paper --t-end 0.1 --no-plot --out " + file.string());
  EXPECT_EQ(f.exit_code, 2);
  EXPECT_NE(f.out.find(file.string() + ": it exists and is not a folder"), std::string::npos) << f.out;
}

TEST(Outputs, ABadSweepRangeIsFoundBeforeAnythingIsWritten) {
  const fs::path dir = fresh_path("bad_sweep");
  const auto old = plant_old_outputs(dir, {"stability.json", "stability_sweep.csv"});
  for (const char* spec : {"I_XX=0:1e-5:3", "c_phi=1e-3:-1:3", "c_phi=1:2:1e6", "c_phi=0:1:3:log", "c_phi=1:2:2.5"}) {
    const CommandResult r = run(std::string("stability paper --sweep ") + spec + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << spec << ": " << r.out;
    EXPECT_NE(r.out.find(std::string("--sweep ") + spec), std::string::npos) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
  }
  expect_unchanged(dir, old);
}

// A run that draws no picture takes the earlier one away, so that the folder never shows
// a picture of another run.
TEST(Outputs, ARunWithoutAPictureRetiresTheOldOne) {
  const fs::path dir = fresh_path("retire");
  plant_old_outputs(dir, kSimulateOutputs);
  ASSERT_EQ(run("simulate paper --t-end 0.1 --no-plot --out " + dir.string()).exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "transients.png"));
  EXPECT_FALSE(fs::exists(dir / "transients.gp"));
  // Without gnuplot the script is kept for later, the stale picture is not.
  plant_old_outputs(dir, {"transients.png"});
  const CommandResult r = run("simulate paper --t-end 0.1 --out " + dir.string(), "PATH=/nonexistent");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("picture       not drawn: gnuplot not found"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "transients.png"));
  EXPECT_TRUE(fs::exists(dir / "transients.gp"));
}

// gnuplot scripts quote their paths: a folder named it's works.
TEST(Outputs, AFolderWithAQuoteInItsName) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path dir = fresh_path("it's");
  const CommandResult r = run("simulate paper --t-end 0.1 --out " + shell_quoted(dir.string()));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("not drawn"), std::string::npos) << r.out;
  EXPECT_GT(fs::file_size(dir / "transients.png"), 1000u);
  const CommandResult s =
      run("stability paper " + kAtEquilibrium + " --sweep c_phi=1e-3:2e-3:2 --out " + shell_quoted(dir.string()));
  ASSERT_EQ(s.exit_code, 0) << s.out;
  EXPECT_EQ(s.out.find("not drawn"), std::string::npos) << s.out;
  EXPECT_GT(fs::file_size(dir / "stability_sweep.png"), 1000u);
}

// ---- Interrupts: exit 130, earlier outputs kept, no gnuplot left running ----------------

// gnuplot replaced by a script that records its pid and a child's, then waits: softpinch
// is certainly drawing when the signal comes.
TEST(Interrupt, DuringThePicture) {
  const fs::path dir = fresh_path("interrupt_picture");
  const fs::path bin = fresh_path("fake_gnuplot");
  fs::create_directories(bin);
  const fs::path pids = bin / "pids";
  {
    std::ofstream g(bin / "gnuplot");
    g << "#!/bin/sh\necho $$ > " << shell_quoted(pids.string() + ".tmp") << "\nsleep 120 &\necho $! >> "
      << shell_quoted(pids.string() + ".tmp") << "\nmv " << shell_quoted(pids.string() + ".tmp") << " "
      << shell_quoted(pids.string()) << "\nwait\n";
  }
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const auto old = plant_old_outputs(dir, kSimulateOutputs);
  Child c({"simulate", "paper", "--t-end", "0.1", "--out", dir.string()},
          {"PATH=" + bin.string() + ":" + std::getenv("PATH")});
  ASSERT_GT(c.pid, 0);
  for (int i = 0; i < 6000 && !fs::exists(pids); ++i) usleep(10000);  // gnuplot has started
  ASSERT_TRUE(fs::exists(pids)) << "the fake gnuplot never ran";
  kill(c.pid, SIGINT);
  EXPECT_EQ(c.finish(), 130) << c.text;
  EXPECT_NE(c.text.find("softpinch: interrupted; earlier outputs kept"), std::string::npos) << c.text;
  EXPECT_EQ(c.text.find("not drawn"), std::string::npos) << c.text;
  expect_unchanged(dir, old);
  std::ifstream in(pids);
  pid_t gnuplot = 0, grandchild = 0;
  in >> gnuplot >> grandchild;
  ASSERT_GT(gnuplot, 0);
  ASSERT_GT(grandchild, 0);
  EXPECT_TRUE(process_gone(gnuplot)) << "gnuplot outlived softpinch";
  EXPECT_TRUE(process_gone(grandchild)) << "gnuplot's child outlived softpinch";
}

// SIGNAL sent to `softpinch ARGS --out DIR` once it prints WAIT_FOR (a progress line) and
// DELAY seconds more: exit 130 within a second of the signal, and the earlier OUTPUTS of DIR
// left as they were.
void expect_interrupted(const std::string& name, std::vector<std::string> args, const std::string& wait_for, int signal,
                        const std::vector<std::string>& outputs, double delay = 0) {
  const fs::path dir = fresh_path(name);
  const auto old = plant_old_outputs(dir, outputs);
  args.insert(args.end(), {"--out", dir.string()});
  Child c(args, {"SOFTPINCH_PROGRESS_SECONDS=0"});
  ASSERT_GT(c.pid, 0);
  ASSERT_TRUE(c.read_until(wait_for)) << c.text;
  usleep(static_cast<useconds_t>(delay * 1e6));
  const auto t0 = std::chrono::steady_clock::now();
  kill(c.pid, signal);
  EXPECT_EQ(c.finish(), 130) << c.text;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 1.0) << name << ": " << seconds << " s from the signal to the exit";
  expect_unchanged(dir, old);
}

// Inside one output interval of a stiff run (c_phi = 10 N m s: tiny steps, and one sample
// per 1e4 s), where only the integrator's own poll can see the signal.
TEST(Interrupt, InsideAStiffSimulationBetweenSamples) {
  expect_interrupted("interrupt_stiff", {"simulate", "paper", "--set", "c_phi=10", "--t-end", "1e4", "--dt-out",
                                         "1e4", "--max-steps", "1e12"},
                     "softpinch: simulate paper t = ", SIGTERM, kSimulateOutputs, 0.5);
}

// Inside a study's settling run (a stiff c_phi = 10 N m s for 100 s, minutes of tiny steps):
// exit 130 within a second, and the sample it was in is not recorded.
TEST(Interrupt, InsideAStudysSettlingRun) {
  const fs::path dir = fresh_path("interrupt_settling");
  fs::create_directories(dir);
  const fs::path study = dir / "settling.toml";
  std::ofstream(study) << "scenario = \"paper\"\n[set]\nt_end = 0.5\nc_phi = 0.0\n[[axis]]\nname = \"spin_rate0\"\n"
                          "values = [5.0]\n[evaluate]\nstability = true\nequilibrium = \"simulation\"\n"
                          "settle_c_phi = 10.0\nsettle_time = 100.0\n";
  Child c({"study", study.string(), "--threads", "1", "--no-plot", "--out", (dir / "out").string()}, {});
  ASSERT_GT(c.pid, 0);
  usleep(1500000);
  const auto t0 = std::chrono::steady_clock::now();
  kill(c.pid, SIGINT);
  EXPECT_EQ(c.finish(), 130) << c.text;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 1.0) << seconds << " s from the signal to the exit";
  EXPECT_EQ(data_rows(dir / "out" / "samples.csv"), 0) << "the interrupted sample was recorded";
}

// In the middle of a continuation (a long branch in small steps).
TEST(Interrupt, DuringAContinuation) {
  expect_interrupted("interrupt_continuation", {"continuation", "paper", "--param", "k=3e5:1e4", "--ds", "1e-4",
                                                "--ds-max", "1e-4", "--max-steps", "1000000"},
                     "softpinch: continuation paper along k", SIGINT, {"branch.csv", "branch.json"}, 0.5);
}

// SIGTERM in the middle of a long simulation (seen by its first progress line).
TEST(Interrupt, DuringTheSimulation) {
  expect_interrupted("interrupt_simulation", {"simulate", "paper", "--t-end", "20000", "--dt-out", "1"},
                     "softpinch: simulate paper t = ", SIGTERM, kSimulateOutputs);
}

// And in an equilibrium's simulation, which writes nothing of its own.
TEST(Interrupt, DuringAnEquilibriumSimulation) {
  expect_interrupted("interrupt_equilibrium", {"equilibrium", "paper", "--from-simulation", "20000"},
                     "from-simulation t = ", SIGINT, {"equilibrium.json"});
}

// ---- Progress, and messages that name what the user wrote -------------------------------

TEST(Progress, PeriodicLinesWhenNotOnATerminalAndNoneWithQuiet) {
  const fs::path dir = fresh_path("progress");
  const std::string args = "simulate paper --t-end 0.05 --dt-out 0.01 --no-plot --out " + dir.string();
  const CommandResult r = run(args, "SOFTPINCH_PROGRESS_SECONDS=0");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("softpinch: simulate paper t = 0.03 / 0.05 s (60%)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos);
  const CommandResult q = run(args + " --quiet", "SOFTPINCH_PROGRESS_SECONDS=0");
  ASSERT_EQ(q.exit_code, 0);
  EXPECT_EQ(q.out, "");  // --quiet: nothing at all on success
}

TEST(Messages, SetTakesOneAssignmentAndLeavesTheScenarioName) {
  const fs::path dir = fresh_path("set_then_scenario");
  const CommandResult r = run("simulate --set k1=3e5 centred --t-end 0.01 --no-plot --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(read_json(dir / "summary.json")["scenario"], "centred");
  EXPECT_EQ(run("desired-compression paper --set k1=+3e5").exit_code, 0);  // a sign, as in TOML
}

TEST(Messages, OutMustNameAFolder) {
  const CommandResult r = run("simulate paper --no-plot --out ''");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("softpinch: error: --out '': allowed is DIR, not an empty text"), std::string::npos) << r.out;
}

TEST(Messages, AtAFolderNamesAt) {
  // A short path of this process's own: messages show at most 60 characters of a path.
  const fs::path dir = fs::temp_directory_path() / ("softpinch_at_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const CommandResult r = run("stability paper --at " + dir.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--at " + dir.string() + ": is a folder"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(Messages, ExtendsTakesANameWithOrWithoutToml) {
  const fs::path dir = fresh_path("extends");
  fs::create_directories(dir);
  std::ofstream(dir / "with_toml.toml") << "extends = \"paper.toml\"\n[controller]\nf_d = 2.0\n";
  std::ofstream(dir / "missing.toml") << "extends = \"papr\"\n";
  const CommandResult r = run("desired-compression " + (dir / "with_toml.toml").string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("F     = 2.227510807"), std::string::npos) << "f_d = 2 was not applied: " << r.out;
  const CommandResult m = run("desired-compression " + (dir / "missing.toml").string());
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.out.find("extends = \"papr\": no papr.toml"), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("write a scenario name such as \"paper\""), std::string::npos) << m.out;
}

}  // namespace
