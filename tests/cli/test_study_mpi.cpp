// `mpirun -n 2 softpinch study ...` (study_mpi.hpp): the same samples.csv and statistics as
// one process, bit for bit; a rank killed mid-study and a re-run ending with the full
// result; a rank that fails (its design differs) ending the run with a message naming it.
// Registered only when softpinch is built with MPI and mpirun is there.
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cli_support.hpp"
#include "study_files.hpp"
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::test;

// MPIRUN_FLAGS: for Open MPI, --allow-run-as-root (CI runs as root) and --oversubscribe
// (more ranks than cores is fine here). In a sanitizer build the ranks are checked for
// memory errors but not for leaks: Open MPI's own allocations outlive MPI_Finalize, in
// components it has unloaded by then, so no suppression could name them.
std::string mpirun(int ranks) {
  const char* asan = std::getenv("ASAN_OPTIONS");
  const std::string options = std::string(asan ? asan : "") + (asan && *asan ? ":" : "") + "detect_leaks=0";
  return "env 'ASAN_OPTIONS=" + options + "' " + SOFTPINCH_MPIRUN + " " + SOFTPINCH_MPIRUN_FLAGS + " -n " +
         std::to_string(ranks) + " ";
}

// Starts `sh -c CMD` in the background (output to LOG); returns its pid.
pid_t start(const std::string& cmd, const fs::path& log) { return test::start_command(cmd, log); }

// 160 undamped, spinning runs of T_END seconds (about 20 ms each at 6 s).
fs::path study_file(const std::string& name, double t_end) {
  return write_spin_kick_study(name, {"a study for several ranks", t_end, "0.0", 16, "monte-carlo", 3});
}

std::string study_args(const fs::path& f, const fs::path& dir, int threads) {
  return " study " + f.string() + " --threads " + std::to_string(threads) + " --no-plot --out " + dir.string();
}

// The process of RANK that mpirun PARENT started, or -1.
pid_t find_rank(pid_t parent, int rank) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const size_t close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent) continue;
    const std::string env = read_file(e.path() / "environ");
    std::istringstream vars(env);
    for (std::string v; std::getline(vars, v, '\0');)
      if (v == want) return static_cast<pid_t>(std::stol(name));
  }
  return -1;
}

void expect_same_result(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(read_file(a / "samples.csv"), read_file(b / "samples.csv"));
  EXPECT_EQ(read_file(a / "basin.csv"), read_file(b / "basin.csv"));
  EXPECT_EQ(read_json(a / "study.json")["statistics"], read_json(b / "study.json")["statistics"]);
}

TEST(StudyMpi, TwoRanksEqualOneProcessBitForBit) {
  const fs::path f = study_file("ranks", 3.0);
  const fs::path one = fresh_path("one"), two = fresh_path("two");
  const CommandResult a = run_command(std::string(SOFTPINCH_EXE) + study_args(f, one, 2));
  ASSERT_EQ(a.exit_code, 0) << a.out;
  const CommandResult b = run_command(mpirun(2) + SOFTPINCH_EXE + study_args(f, two, 1));
  ASSERT_EQ(b.exit_code, 0) << b.out;
  EXPECT_NE(b.out.find("2 ranks x 1 threads"), std::string::npos) << b.out;
  // Rank 0 alone printed its summary.
  EXPECT_EQ(b.out.find("softpinch study ranks"), b.out.rfind("softpinch study ranks")) << b.out;
  expect_same_result(one, two);
  const nlohmann::json j = read_json(two / "study.json");
  EXPECT_EQ(j["ranks"], 2);
  ASSERT_TRUE(j.contains("mpi")) << j.dump(2);
  const auto& by_rank = j["mpi"]["samples_by_rank"];
  EXPECT_EQ(by_rank[0].get<long>() + by_rank[1].get<long>(), 160) << j["mpi"].dump();
  EXPECT_GT(by_rank[1].get<long>(), 0) << j["mpi"].dump();
  EXPECT_EQ(read_file(one / "design.json"), read_file(two / "design.json"));

  // Three ranks, rank 0 only handing out work, resuming a folder a single process began.
  const fs::path three = fresh_path("three");
  fs::create_directories(three);
  fs::copy_file(one / "design.json", three / "design.json");
  {
    std::istringstream lines(read_file(one / "samples.csv"));
    std::ofstream out(three / "samples.csv", std::ios::binary);
    std::string line;
    for (int k = 0; k < 40 && std::getline(lines, line); ++k) out << line << "\n";
  }
  const CommandResult c = run_command(mpirun(3) + SOFTPINCH_EXE + study_args(f, three, 1) + " --master-threads 0");
  ASSERT_EQ(c.exit_code, 0) << c.out;
  EXPECT_NE(c.out.find("121 evaluated now, 39 found finished"), std::string::npos) << c.out;
  expect_same_result(one, three);
  EXPECT_EQ(read_json(three / "study.json")["mpi"]["samples_by_rank"][0], 0);
}

TEST(StudyMpi, AKilledRankThenARerunEndWithTheFullResult) {
  const fs::path f = study_file("killed", 20.0);  // long enough that the kill lands mid-study
  const fs::path whole = fresh_path("whole"), killed = fresh_path("killed");
  ASSERT_EQ(run_command(std::string(SOFTPINCH_EXE) + study_args(f, whole, 2)).exit_code, 0);

  const fs::path log = killed.parent_path() / "killed.log";
  const pid_t job = start(mpirun(2) + SOFTPINCH_EXE + study_args(f, killed, 1), log);
  ASSERT_GT(job, 0);
  // Kill rank 1 once rank 0 has synced some rows.
  pid_t victim = -1;
  for (int k = 0; k < 3000 && (data_rows(killed / "samples.csv") < 1 || victim < 0); ++k) {
    if (victim < 0) victim = find_rank(job, 1);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(victim, 0) << read_file(log);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  int status = 0;
  waitpid(job, &status, 0);
  const std::string out = read_file(log);
  ASSERT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the study ended before its rank was killed; make it longer\n"
                                                               << out;
  EXPECT_FALSE(fs::exists(killed / "study.json")) << out;
  const long rows_at_kill = data_rows(killed / "samples.csv");
  EXPECT_GT(rows_at_kill, 0);
  EXPECT_LT(rows_at_kill, 160);

  // Running again (two ranks again) continues from what rank 0 had and ends as one run does.
  const CommandResult again = run_command(mpirun(2) + SOFTPINCH_EXE + study_args(f, killed, 1));
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find(std::to_string(rows_at_kill) + " found finished"), std::string::npos) << again.out;
  expect_same_result(whole, killed);
}

TEST(StudyMpi, ARankOfAnotherDesignEndsTheRunWithItsName) {
  const fs::path f = study_file("mine", 3.0), other = study_file("other", 2.0);
  const fs::path whole = fresh_path("whole"), dir = fresh_path("mixed");
  ASSERT_EQ(run_command(std::string(SOFTPINCH_EXE) + study_args(f, whole, 2)).exit_code, 0);
  // Rank 1 reads another study file than rank 0.
  const std::string per_rank = "sh -c 'if [ \"$OMPI_COMM_WORLD_RANK\" = 1 ]; then exec " + std::string(SOFTPINCH_EXE) +
                               study_args(other, dir, 1) + "; else exec " + SOFTPINCH_EXE + study_args(f, dir, 1) +
                               "; fi'";
  const CommandResult r = run_command(mpirun(2) + per_rank);
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("rank 1 ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("runs design"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run the same command again to continue"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "study.json"));
  // What rank 0 finished is kept; the right command completes the study.
  const CommandResult again = run_command(mpirun(2) + SOFTPINCH_EXE + study_args(f, dir, 1));
  ASSERT_EQ(again.exit_code, 0) << again.out;
  expect_same_result(whole, dir);
}

// Every rank reads the same input and meets the same error: it is said once, by rank 0.
TEST(StudyMpi, AnErrorIsPrintedOnceNotOncePerRank) {
  const fs::path dir = fresh_path("error_once");
  for (const std::string& args : {std::string(" study nosuch --out ") + dir.string(),
                                  std::string(" study spin_map --threads 0 --out ") + dir.string()}) {
    const CommandResult r = run_command(mpirun(2) + SOFTPINCH_EXE + args);
    EXPECT_NE(r.exit_code, 0) << r.out;
    size_t lines = 0;
    for (size_t at = 0; (at = r.out.find("softpinch: error:", at)) != std::string::npos; ++at) ++lines;
    EXPECT_EQ(lines, 1u) << args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(dir));
}

TEST(StudyMpi, WithoutMpirunTheCommandRunsAsOneProcess) {
  // The binary linked with MPI runs without a launcher, and never starts MPI there.
  const fs::path f = study_file("plain", 1.0);
  const fs::path dir = fresh_path("plain");
  const CommandResult r = run_command(std::string(SOFTPINCH_EXE) + study_args(f, dir, 1));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("ranks"), std::string::npos) << r.out;
  EXPECT_FALSE(read_json(dir / "study.json").contains("mpi"));
}

// A sensitivity study over two ranks: the rows, and the indices and intervals computed from
// them on rank 0, are those of one process.
TEST(StudyMpi, ASensitivityStudyOverTwoRanksEqualsOneProcess) {
  const fs::path f = write_sensitivity_study("sens_ranks", 0.4);
  const fs::path one = fresh_path("sens_one"), two = fresh_path("sens_two");
  ASSERT_EQ(run_command(std::string(SOFTPINCH_EXE) + study_args(f, one, 2)).exit_code, 0);
  const CommandResult b = run_command(mpirun(2) + SOFTPINCH_EXE + study_args(f, two, 1));
  ASSERT_EQ(b.exit_code, 0) << b.out;
  EXPECT_EQ(read_file(one / "samples.csv"), read_file(two / "samples.csv"));
  EXPECT_EQ(read_file(one / "sensitivity.json"), read_file(two / "sensitivity.json"));
  EXPECT_EQ(read_file(one / "sensitivity.csv"), read_file(two / "sensitivity.csv"));
}

}  // namespace
