// The softpinch command line as a user meets it: every command's help, the exit-code scheme,
// progress lines, and messages that name what the user wrote. (Outputs and bad input:
// test_outputs_cli.cpp; interrupts: test_interrupt_cli.cpp.)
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

#include "cli_outputs.hpp"
#include "cli_support.hpp"
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::test;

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
