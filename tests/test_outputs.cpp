// The checked, all-or-nothing output files, the number grammar and message text, progress
// lines, run limits, the interrupt flag, and non-finite numbers in JSON and CSV.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "command_support.hpp"
#include <nlohmann/json.hpp>

#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/progress.hpp"
#include "softpinch/io/run_limits.hpp"
#include "softpinch/io/scenario.hpp"
#include "softpinch/io/trajectory_csv.hpp"

namespace {

namespace fs = std::filesystem;
using softpinch::test::read_file;
using namespace softpinch::studies;
using namespace softpinch::io;
using namespace softpinch::app;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "softpinch_test_outputs" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void put(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// PATH.partial made a link to /dev/full: every write to it fails with ENOSPC, as on a
// full disk, and no root or tmpfs is needed.
void full_disk_for(const fs::path& path) {
  fs::create_symlink("/dev/full", fs::path(path).concat(".partial"));
}

bool partial_left(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".partial") return true;
  return false;
}

TEST(AtomicFile, AppearsOnlyOnCommit) {
  const fs::path dir = fresh_dir("commit");
  put(dir / "a.txt", "old");
  {
    AtomicFile f(dir / "a.txt");
    f << "new " << std::string(200000, 'x');  // past the buffer: some bytes reach the .partial early
    EXPECT_EQ(read_file(dir / "a.txt"), "old");
    EXPECT_TRUE(fs::exists(dir / "a.txt.partial"));
    f.commit();
  }
  EXPECT_EQ(read_file(dir / "a.txt").substr(0, 4), "new ");
  EXPECT_EQ(fs::file_size(dir / "a.txt"), 200004u);
  EXPECT_FALSE(partial_left(dir));
}

TEST(AtomicFile, AnUncommittedFileLeavesTheOldOneAndNoPartial) {
  const fs::path dir = fresh_dir("abandon");
  put(dir / "a.txt", "old");
  {
    AtomicFile f(dir / "a.txt");
    f << "new";
    f.close();
  }
  EXPECT_EQ(read_file(dir / "a.txt"), "old");
  EXPECT_FALSE(partial_left(dir));
}

TEST(AtomicFile, AFullDiskThrowsNamingTheFile) {
  const fs::path dir = fresh_dir("full");
  put(dir / "a.txt", "old");
  full_disk_for(dir / "a.txt");
  try {
    AtomicFile f(dir / "a.txt");
    f << "new";
    f.commit();  // the small write reaches the disk only here
    FAIL() << "no error on a full disk";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(dir / "a.txt"), "old");
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "a.txt.partial")));
}

TEST(AtomicFile, AFolderInPlaceOfTheFileIsRefusedUpFront) {
  const fs::path dir = fresh_dir("folder");
  fs::create_directories(dir / "a.txt");
  EXPECT_THROW(AtomicFile(dir / "a.txt"), OutputError);
  EXPECT_FALSE(partial_left(dir));
}

TEST(OutputSet, FilesChangeTogetherOrNotAtAll) {
  const fs::path dir = fresh_dir("set");
  put(dir / "a.csv", "old a");
  put(dir / "b.json", "old b");
  full_disk_for(dir / "b.json");
  {
    OutputSet set;
    set.add(dir / "a.csv") << "new a";
    set.add(dir / "b.json") << "new b";
    EXPECT_THROW(set.commit(), OutputError);
  }
  // b failed, so a, although complete, was not renamed either.
  EXPECT_EQ(read_file(dir / "a.csv"), "old a");
  EXPECT_EQ(read_file(dir / "b.json"), "old b");
  EXPECT_FALSE(partial_left(dir));
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "b.json.partial")));

  OutputSet set;
  set.add(dir / "a.csv") << "new a";
  set.add(dir / "b.json") << "new b";
  set.commit();
  EXPECT_EQ(read_file(dir / "a.csv"), "new a");
  EXPECT_EQ(read_file(dir / "b.json"), "new b");
}

TEST(OutputSet, RetiredAndDiscardedFiles) {
  const fs::path dir = fresh_dir("retire");
  put(dir / "old.png", "stale");
  put(dir / "keep.png", "kept");
  {
    OutputSet set;
    set.retire(dir / "old.png");
    set.add(dir / "a.csv") << "a";
    set.abandon();  // an abandoned set removes nothing
  }
  EXPECT_TRUE(fs::exists(dir / "old.png"));
  OutputSet set;
  set.retire(dir / "old.png");
  set.retire(dir / "never_there.png");
  AtomicFile& png = set.add(dir / "keep.png");
  png << "not drawn";
  set.discard(png);
  set.add(dir / "a.csv") << "a";
  set.commit();
  EXPECT_FALSE(fs::exists(dir / "old.png"));
  EXPECT_EQ(read_file(dir / "keep.png"), "kept");
  EXPECT_EQ(read_file(dir / "a.csv"), "a");
  EXPECT_FALSE(partial_left(dir));
}

TEST(OutputFile, WritableDirectory) {
  const fs::path dir = fresh_dir("writable");
  EXPECT_NO_THROW(ensure_writable_directory(dir / "x" / "y"));
  EXPECT_TRUE(fs::is_directory(dir / "x" / "y"));
  EXPECT_TRUE(fs::is_empty(dir / "x" / "y"));  // the probe is gone
  put(dir / "file", "");
  EXPECT_THROW(ensure_writable_directory(dir / "file"), OutputError);
  EXPECT_THROW(ensure_writable_directory(dir / "file" / "below"), OutputError);
}

TEST(AppendFile, HeaderJournalAndACutLastLine) {
  const fs::path dir = fresh_dir("append");
  const fs::path p = dir / "samples.csv";
  {
    AppendFile f(p, "i,x");
    f.append("0,1.5\n1,2.5\n");
    f.sync();
    f.append("2,3.5\n");  // not synced: dropped by the destructor
  }
  EXPECT_EQ(read_file(p), "i,x\n0,1.5\n1,2.5\n");
  put(p, "i,x\n0,1.5\n1,2.");  // a kill cut the last row short
  {
    AppendFile f(p, "i,x");
    EXPECT_EQ(read_file(p), "i,x\n0,1.5\n");
    f.append("1,2.5\n");
    f.close();
  }
  EXPECT_EQ(read_file(p), "i,x\n0,1.5\n1,2.5\n");
  put(p, "i,y\n0,1\n");
  EXPECT_THROW(AppendFile(p, "i,x"), OutputError);
  put(p, "i,");  // even the header was cut short: start again
  {
    AppendFile f(p, "i,x");
  }
  EXPECT_EQ(read_file(p), "i,x\n");
}

TEST(AppendFile, AFullDiskThrows) {
  const fs::path dir = fresh_dir("append_full");
  fs::create_symlink("/dev/full", dir / "samples.csv");
  // /dev/full reads as endless zeros: not this file's header, or a write that fails.
  EXPECT_THROW(
      {
        AppendFile f(dir / "samples.csv", "i,x");
        f.append("0,1\n");
        f.sync();
      },
      OutputError);
}

TEST(InputText, OneNumberGrammar) {
  EXPECT_EQ(parse_number("3e5"), 3e5);
  EXPECT_EQ(parse_number("+1.5e-3"), 1.5e-3);
  EXPECT_EQ(parse_number("-0.5"), -0.5);
  EXPECT_EQ(parse_number(".5"), 0.5);
  EXPECT_TRUE(std::isinf(*parse_number("inf")));  // read, so that the caller can say "not finite"
  for (const char* bad : {"", " 1", "1 ", "0x1p3", "1_000", "1,5", "++1", "+-1", "1e", "e5", "5s", "1e400"})
    EXPECT_FALSE(parse_number(bad).has_value()) << bad;
  EXPECT_EQ(parse_count("25"), 25);
  EXPECT_EQ(parse_count("1e6"), 1000000);
  EXPECT_FALSE(parse_count("2.5").has_value());
  EXPECT_FALSE(parse_count("1e30").has_value());
}

TEST(InputText, ShownValuesAreShortAndOnOneLine) {
  EXPECT_EQ(shown("k1"), "k1");
  const std::string s = shown(std::string(300, 'a'));
  EXPECT_LT(s.size(), 90u);
  EXPECT_NE(s.find("(300 characters)"), std::string::npos) << s;
  EXPECT_EQ(shown("a\nb"), "a\\nb");
  EXPECT_EQ(shown(std::string(59, 'a') + "\xc3\xa9" + "zz", 60), std::string(59, 'a') + "... (63 characters)");
}

TEST(InputText, ClosestName) {
  const std::vector<std::string> names = {"simulate", "stability", "equilibrium", "parameters", "desired-compression"};
  EXPECT_EQ(closest("simulat", names), "simulate");
  EXPECT_EQ(closest("stabilty", names), "stability");
  EXPECT_EQ(closest("equilbrium", names), "equilibrium");
  EXPECT_EQ(closest("desired", names), "desired-compression");
  EXPECT_EQ(closest("zzz", names), "");
}

TEST(Progress, PeriodicLinesOffATerminalAndNothingWhenQuiet) {
  setenv("SOFTPINCH_PROGRESS_SECONDS", "0", 1);  // a line at every update
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(Progress::style_for(false, f), Progress::Style::periodic_lines);
  EXPECT_EQ(Progress::style_for(true, f), Progress::Style::quiet);
  {
    Progress p("simulate paper t =", 6, "s", Progress::style_for(false, f), f);
    for (double t : {0.0, 3.0, 6.0}) p.update(t);
  }
  {
    Progress p("simulate paper t =", 6, "s", Progress::style_for(true, f), f);
    p.update(3.0);
  }
  std::rewind(f);
  std::string text;
  for (int c; (c = std::fgetc(f)) != EOF;) text += static_cast<char>(c);
  std::fclose(f);
  unsetenv("SOFTPINCH_PROGRESS_SECONDS");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3) << text;
  EXPECT_NE(text.find("softpinch: simulate paper t = 3 / 6 s (50%)"), std::string::npos) << text;
  EXPECT_EQ(text.find('\r'), std::string::npos) << text;
  EXPECT_EQ(Progress::line_interval_seconds(), 10);  // the default: short runs print nothing
}

TEST(RunLimits, UnboundedRunsAreRefusedNamingTheFlag) {
  softpinch::SimulationOptions sim;
  const RunLimits limits;
  EXPECT_NO_THROW(check_run_limits(sim, run_inputs_as_settings(sim), true, limits));
  auto message = [&](const softpinch::SimulationOptions& o, bool rows) {
    try {
      check_run_limits(o, run_inputs_as_settings(o), rows, limits);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  softpinch::SimulationOptions o = sim;
  o.dt_out = 1e-300;
  EXPECT_NE(message(o, true).find("dt_out = 1e-300"), std::string::npos) << message(o, true);
  EXPECT_NE(message(o, true).find("--max-rows"), std::string::npos);
  EXPECT_EQ(message(o, false), "");  // samples that are not written cost nothing to the disk
  o = sim;
  o.t_end = 1e12;
  EXPECT_NE(message(o, false).find("--max-steps"), std::string::npos) << message(o, false);
  o = sim;
  o.method = softpinch::Method::rk4;
  o.dt_fixed = 1e-300;
  EXPECT_NE(message(o, false).find("dt = 1e-300"), std::string::npos) << message(o, false);
  EXPECT_THROW(parse_limit("--max-rows", "0"), ScenarioError);
  EXPECT_EQ(parse_limit("--max-rows", "1e7"), 1e7);
}

TEST(NonFinite, JsonNumbersBecomeNamedStrings) {
  nlohmann::json j = {{"a", 1.0},
                      {"b", std::numeric_limits<double>::quiet_NaN()},
                      {"c", {{"d/e", -std::numeric_limits<double>::infinity()}}},
                      {"f", {1.0, std::numeric_limits<double>::infinity()}}};
  const fs::path dir = fresh_dir("json");
  const std::vector<std::string> found = write_json_file(dir / "x.json", j);
  EXPECT_EQ(found, (std::vector<std::string>{"/b", "/c/d~1e", "/f/1"}));
  const nlohmann::json back = nlohmann::json::parse(read_file(dir / "x.json"));
  EXPECT_EQ(back["b"], "nan");
  EXPECT_EQ(back["c"]["d/e"], "-inf");
  EXPECT_EQ(back["f"][1], "inf");
  EXPECT_EQ(back["a"], 1.0);
  EXPECT_EQ(back["non_finite"], nlohmann::json(found));
  EXPECT_EQ(read_file(dir / "x.json").find("null"), std::string::npos);
}

TEST(NonFinite, TrajectoryRowsAreCounted) {
  const fs::path dir = fresh_dir("csv");
  OutputSet set;
  AtomicFile& f = set.add(dir / "trajectory.csv");
  TrajectoryWriter w(f);
  softpinch::Observables o{};
  w.write(0.0, o);
  o.energy = std::numeric_limits<double>::infinity();
  o.f1 = -std::numeric_limits<double>::quiet_NaN();
  w.write(0.5, o);
  set.commit();
  EXPECT_EQ(w.rows(), 2);
  EXPECT_EQ(w.non_finite_rows(), 1);
  EXPECT_EQ(w.first_non_finite_t(), 0.5);
  EXPECT_EQ(w.non_finite_columns(), (std::set<std::string>{"E", "f1"}));
  const std::string text = read_file(dir / "trajectory.csv");
  EXPECT_NE(text.find(",inf,"), std::string::npos);
  EXPECT_EQ(text.find("-nan"), std::string::npos);  // one spelling: nan
}

// In a child process, so that the flag set here does not reach the other tests.
TEST(Interrupt, TheFlagIsSetAndThrownAndAtOnceEndsWith130) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    install_interrupt_handlers();
    if (interrupted()) _exit(10);
    std::raise(SIGTERM);
    if (!interrupted() || interrupt_signal() != SIGTERM) _exit(11);
    try {
      throw_if_interrupted();
      _exit(12);
    } catch (const Interrupted&) {
    }
    try {
      const EndAtOnceOnInterrupt at_once;  // the flag is already set: it throws
      _exit(13);
    } catch (const Interrupted&) {
    }
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);

  const pid_t pid2 = fork();
  ASSERT_GE(pid2, 0);
  if (pid2 == 0) {
    install_interrupt_handlers();
    const EndAtOnceOnInterrupt at_once;
    std::raise(SIGINT);  // ends the process in the handler
    _exit(14);
  }
  ASSERT_EQ(waitpid(pid2, &status, 0), pid2);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
}

}  // namespace
