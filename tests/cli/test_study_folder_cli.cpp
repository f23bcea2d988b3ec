// A study folder holds one run, and it is verified: one writer at a time (a second run is
// refused at once, a killed one leaves nothing stuck), design.json and every row checked on
// resume, --plot-only, --sample and merge, no file of an earlier run left beside a new one,
// and --dry-run saying what the run would do, refusals included.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include "cli_support.hpp"
#include "study_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch::test;

const std::string kGrid = "[set]\nt_end = 0.2\n[[axis]]\nname = \"k1\"\ntied = [\"k2\"]\nvalues = [1e5, 2e5]\n";
const std::string kRandom = kGrid + "[random]\nsamples = 2\nseed = 1\n[[random.input]]\nname = \"mean_Z0\"\n"
                                    "low = -6e-3\nhigh = -4e-3\n";

std::string study(const fs::path& f, const fs::path& dir, const std::string& extra = "") {
  return "study " + f.string() + " --out " + dir.string() + " " + extra;
}

void replace_in(const fs::path& p, const std::string& from, const std::string& to) {
  std::string text = read_file(p);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << p;
  text.replace(at, from.size(), to);
  std::ofstream(p, std::ios::binary) << text;
}

// A grid study run to its end in a fresh folder, then one file of the folder edited by hand:
// what the tests of a folder that no longer matches its design start from.
struct EditedStudy {
  fs::path file, dir;
};
void run_then_edit(const std::string& name, const std::string& edited, const std::string& from,
                   const std::string& to, EditedStudy& s) {
  s = {write_study(name, kGrid), fresh_path(name)};
  const CommandResult r = run(study(s.file, s.dir, "--no-plot"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  replace_in(s.dir / edited, from, to);
}

// Only the rows of sample 0 left in DIR's samples.csv: an unfinished run.
void keep_only_sample_0(const fs::path& dir) {
  std::string text = read_file(dir / "samples.csv");
  text.resize(text.find("\n1,") + 1);
  std::ofstream(dir / "samples.csv", std::ios::binary) << text;
}

// The one line of a refusal, exit 2.
void expect_refused(const CommandResult& r, const std::string& says) {
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.out.rfind("softpinch: error: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find(says), std::string::npos) << "wants: " << says << "\n" << r.out;
}

TEST(StudyFolder, ASecondRunIntoAFolderInUseIsRefusedAtOnce) {
  const fs::path f = write_spin_kick_study("busy", {"long enough to be busy", 4.0, "0.0", 16, "monte-carlo", 3});
  const fs::path dir = fresh_path("busy");
  const fs::path log = dir.parent_path() / "busy.log";
  const pid_t pid = start_command(kExe + " " + study(f, dir, "--no-plot --threads 1"), log);
  ASSERT_GT(pid, 0);
  for (int k = 0; k < 1000 && data_rows(dir / "samples.csv") < 1; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GT(data_rows(dir / "samples.csv"), 0) << read_file(log);
  const auto t0 = std::chrono::steady_clock::now();
  const CommandResult second = run(study(f, dir, "--no-plot"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  expect_refused(second, dir.string() + " is in use by another softpinch run (process ");
  expect_refused(run(study(f, dir, "--dry-run")), "is in use");
  expect_refused(run(study(f, dir, "--plot-only")), "is in use");
  // Killed, it leaves the lock file behind, and nothing stuck: the same command continues.
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const CommandResult again = run(study(f, dir, "--no-plot"));
  EXPECT_EQ(again.exit_code, 0) << again.out;
  EXPECT_EQ(data_rows(dir / "samples.csv"), 160);
  EXPECT_FALSE(fs::exists(dir / ".softpinch.lock"));
}

TEST(StudyFolder, AHandEditedDesignIsRefusedOnResumePlotOnlyAndSample) {
  EditedStudy s;
  ASSERT_NO_FATAL_FAILURE(run_then_edit("edited", "design.json", "\"values\": [", "\"values\": [5e4, ", s));
  for (const char* option : {"--no-plot", "--plot-only", "--sample 1", "--dry-run"})
    expect_refused(run(study(s.file, s.dir, option)), "does not record design");
  EXPECT_FALSE(fs::exists(s.dir / "sample_1"));
  EXPECT_EQ(run(study(s.file, s.dir, "--fresh --no-plot")).exit_code, 0);  // --fresh starts over
}

// design.json that is a folder: one line saying so (it once said "basic_filebuf::underflow
// error"), on resume, --plot-only and --sample.
TEST(StudyFolder, ADesignJsonThatIsAFolderIsRefusedSayingSo) {
  const fs::path f = write_study("design_folder", kGrid);
  const fs::path dir = fresh_path("design_folder");
  ASSERT_EQ(run(study(f, dir, "--no-plot")).exit_code, 0);
  fs::remove(dir / "design.json");
  fs::create_directories(dir / "design.json");
  for (const char* option : {"--no-plot", "--plot-only", "--sample 1 --no-plot", "--dry-run"})
    expect_refused(run(study(f, dir, option)), (dir / "design.json").string() + " is a folder, not a study's design.json");
  EXPECT_FALSE(fs::exists(dir / "sample_1"));
}

// samples.csv that is a FIFO: refused at once wherever the folder is read (it blocked the
// open of --plot-only, which no SIGTERM ended), nothing replayed.
TEST(StudyFolder, AJournalThatIsAFifoIsRefusedWhereverTheFolderIsRead) {
  const fs::path f = write_study("fifo_journal", kGrid);
  const fs::path dir = fresh_path("fifo_journal"), merged = fresh_path("fifo_merged");
  ASSERT_EQ(run(study(f, dir, "--no-plot")).exit_code, 0);
  fs::remove(dir / "samples.csv");
  ASSERT_EQ(::mkfifo((dir / "samples.csv").c_str(), 0600), 0);
  for (const char* option : {"--plot-only", "--sample 1 --no-plot", "--dry-run", "--no-plot"})
    expect_refused(run(study(f, dir, option)),
                   (dir / "samples.csv").string() + " is not a regular file (a FIFO, a device or a socket)");
  EXPECT_FALSE(fs::exists(dir / "sample_1"));
}

// samples.csv as a link to another study's journal: resume refuses it and writes nothing
// into the other file.
TEST(StudyFolder, AJournalThatIsALinkIsRefused) {
  const fs::path f = write_study("linked_journal", kGrid);
  const fs::path other = fresh_path("other_study"), dir = fresh_path("linked_journal");
  ASSERT_EQ(run(study(f, other, "--no-plot")).exit_code, 0);
  ASSERT_EQ(run(study(f, dir, "--no-plot")).exit_code, 0);
  const std::string before = read_file(other / "samples.csv");
  fs::remove(dir / "samples.csv");
  fs::create_symlink(fs::absolute(other / "samples.csv"), dir / "samples.csv");
  const CommandResult r = run(study(f, dir, "--no-plot"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("samples.csv is a symbolic link: refused"), std::string::npos) << r.out;
  EXPECT_EQ(read_file(other / "samples.csv"), before);
}

TEST(StudyFolder, ARowOfOtherInputsIsRefusedOnResumeAndPlotOnly) {
  EditedStudy s;
  ASSERT_NO_FATAL_FAILURE(run_then_edit("rows", "samples.csv", "\n1,2e+05,", "\n1,3e+05,", s));
  expect_refused(run(study(s.file, s.dir, "--plot-only")),
                 "samples.csv:3: sample 1 has k1 = 3e+05, but the design gives it 2e+05");
  // An unfinished run's rows are read back the same way.
  replace_in(s.dir / "samples.csv", "\n0,1e+05,", "\n0,100001,");
  keep_only_sample_0(s.dir);
  expect_refused(run(study(s.file, s.dir, "--no-plot")), "sample 0 has k1 = 100001");
}

// Every field of a row is verified wherever a folder is read: a status outside the closed
// set, a metric that is no number, or one beyond a double (which once ended in "stod"),
// each named by file, row and column; nothing is replayed or drawn.
TEST(StudyFolder, AFieldOfTheWrongKindIsRefusedOnResumePlotOnlySampleAndDryRun) {
  struct Edit {
    std::string from, to, says;
  };
  const Edit edits[] = {
      {",held,", ",banana,", "column status = 'banana': allowed is held, contact_lost, tip_crushed, off_face, "
                             "past_rim, failed"},
      {",held,,0.2,", ",held,,notanumber,", "column t_stop = 'notanumber': allowed is a finite number, or empty"},
      {",held,,0.2,", ",held,,1e999,", "column t_stop = '1e999': allowed is a finite number, or empty"},
  };
  for (const Edit& e : edits) {
    EditedStudy s;
    ASSERT_NO_FATAL_FAILURE(run_then_edit("fields", "samples.csv", "\n0,1e+05" + e.from, "\n0,1e+05" + e.to, s));
    for (const char* option : {"--plot-only", "--sample 1 --no-plot", "--dry-run"})
      expect_refused(run(study(s.file, s.dir, option)), "samples.csv:2: sample 0, " + e.says);
    EXPECT_FALSE(fs::exists(s.dir / "sample_1"));
    keep_only_sample_0(s.dir);  // an unfinished run: its rows are read back the same way
    expect_refused(run(study(s.file, s.dir, "--no-plot")), "samples.csv:2: sample 0, " + e.says);
  }
}

TEST(StudyFolder, AMergeRefusesAnEditedShard) {
  const fs::path f = write_study("shards", kGrid);
  const fs::path a = fresh_path("shard1"), b = fresh_path("shard2"), merged = fresh_path("merged");
  ASSERT_EQ(run(study(f, a, "--shard 1/2 --no-plot")).exit_code, 0);
  ASSERT_EQ(run(study(f, b, "--shard 2/2 --no-plot")).exit_code, 0);
  replace_in(b / "samples.csv", "\n1,2e+05,", "\n1,2.5e+05,");
  expect_refused(run("study merge " + a.string() + " " + b.string() + " --no-plot --out " + merged.string()),
                 "sample 1 has k1 = 2.5e+05");
  replace_in(b / "samples.csv", "\n1,2.5e+05,", "\n1,2e+05,");
  replace_in(b / "samples.csv", "\n1,2e+05,held,", "\n1,2e+05,banana,");
  expect_refused(run("study merge " + a.string() + " " + b.string() + " --no-plot --out " + merged.string()),
                 "sample 1, column status = 'banana'");
  replace_in(b / "samples.csv", "\n1,2e+05,banana,", "\n1,2e+05,held,");
  replace_in(a / "design.json", "\"sample_count\": 2", "\"sample_count\": 3");
  expect_refused(run("study merge " + a.string() + " " + b.string() + " --no-plot --out " + merged.string()),
                 "does not record design");
  EXPECT_FALSE(fs::exists(merged));
}

TEST(StudyFolder, FreshLeavesNoFileOfTheEarlierRun) {
  const fs::path random = write_study("random", kRandom), grid = write_study("grid", kGrid);
  const fs::path dir = fresh_path("fresh");
  ASSERT_EQ(run(study(random, dir)).exit_code, 0);
  ASSERT_EQ(run(study(random, dir, "--sample 1 --no-plot")).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir / "scatter.gp"));
  EXPECT_TRUE(fs::exists(dir / "sample_1" / "summary.json"));
  const CommandResult r = run(study(grid, dir, "--fresh"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* stale : {"scatter.gp", "scatter.png", "sample_1"}) EXPECT_FALSE(fs::exists(dir / stale)) << stale;
  EXPECT_TRUE(fs::exists(dir / "map.csv"));
  EXPECT_EQ(read_json(dir / "design.json")["random"], nullptr);
}

TEST(StudyFolder, ARunLeavesNoViewOfAnEarlierOne) {
  const fs::path dir = fresh_dir("view");
  std::ofstream(dir / "view.html") << "an earlier run's page";
  ASSERT_EQ(run("simulate paper --t-end 0.01 --no-plot --quiet --out " + dir.string()).exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "view.html"));
}

TEST(StudyFolder, DryRunSaysWhatTheRunWouldDo) {
  const fs::path grid = write_study("plan", kGrid), random = write_study("other", kRandom);
  const fs::path dir = fresh_path("plan");
  CommandResult r = run(study(grid, dir, "--dry-run"));
  EXPECT_NE(r.out.find("would evaluate 2 samples into " + (dir / "samples.csv").string()), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir));
  ASSERT_EQ(run(study(grid, dir, "--no-plot")).exit_code, 0);
  keep_only_sample_0(dir);  // one of the two samples kept
  r = run(study(grid, dir, "--dry-run"));
  EXPECT_NE(r.out.find("would continue " + (dir / "samples.csv").string() + ": 1 of 2 samples finished, 1 to evaluate"),
            std::string::npos)
      << r.out;
  // Another design: the dry run is refused as the run is, with the same line.
  const CommandResult dry = run(study(random, dir, "--dry-run")), real = run(study(random, dir));
  expect_refused(dry, "holds results of another design");
  EXPECT_EQ(dry.out, real.out);
  expect_refused(run(study(random, dir, "--sample 0")), "holds results of another design");
  EXPECT_FALSE(fs::exists(dir / "sample_0"));
  r = run(study(random, dir, "--fresh --dry-run"));
  EXPECT_NE(r.out.find("would discard the earlier results in " + dir.string()), std::string::npos) << r.out;
}

}  // namespace
