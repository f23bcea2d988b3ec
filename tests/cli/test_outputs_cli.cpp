// The simulate command's outputs as a user meets them: the files of a run, the stop statuses
// of MODEL.md §4, bad input that exits 2 with one line and writes nothing, bit-identical
// reruns, and outputs that change together or not at all (a full disk, a folder where a file
// goes, a picture retired, a quote in a path).
#include <algorithm>
#include <array>
#include <chrono>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cli_outputs.hpp"
#include "cli_support.hpp"
#include "file_size_limit.hpp"
#include "study_files.hpp"
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::test;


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
                      std::pair{"paper --max-rows 0", "--max-rows 0: allowed is a finite whole number >= 1"}));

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


// ---- Outputs change together or not at all --------------------------------------------

// A full disk under one output of a command: the file-size limit (file_size_limit.hpp) set
// 100 bytes short of that output's size in a clean run into the same folder (the margin: a
// wall time printed shorter), the earlier outputs planted first. The limited run's result
// and the planted outputs.
struct FullDiskRun {
  CommandResult result;
  std::map<std::string, std::string> old;
};
FullDiskRun run_onto_a_full_disk(const std::string& args, const fs::path& dir, const std::string& file,
                                 const std::vector<std::string>& outputs) {
  fs::remove_all(dir);
  const CommandResult clean = run(args + " --out " + dir.string());
  EXPECT_EQ(clean.exit_code, 0) << clean.out;
  const std::uintmax_t size = fs::exists(dir / file) ? fs::file_size(dir / file) : 0;
  EXPECT_GT(size, 200u) << file << " of a clean run: " << clean.out;
  fs::remove_all(dir);
  FullDiskRun r;
  r.old = plant_old_outputs(dir, outputs);
  const FileSizeLimit full(size > 200 ? size - 100 : 100);
  r.result = run(args + " --out " + dir.string());
  return r;
}

// Exit 2, one line naming FILE and the limit it ran into, every earlier output as it was, no
// .partial left.
void expect_refused_whole(const FullDiskRun& r, const fs::path& dir, const std::string& file) {
  EXPECT_EQ(r.result.exit_code, 2) << file << ": " << r.result.out;
  EXPECT_EQ(lines(r.result.out), 1) << r.result.out;
  EXPECT_NE(r.result.out.find("cannot write " + (dir / file).string()), std::string::npos) << r.result.out;
  EXPECT_NE(r.result.out.find("the file-size limit"), std::string::npos) << r.result.out;
  expect_unchanged(dir, r.old);
}

// A full disk under each of simulate's outputs, in a run whose files written before it are
// smaller: simulate writes the trajectory's first 64 KiB as it runs, then the picture's
// script, the trajectory's last rows, the picture, and summary.json last of all.
struct FullOutput {
  const char* file;
  const char* args;
};
void PrintTo(const FullOutput& o, std::ostream* os) { *os << o.file << " (" << o.args << ")"; }
class FullDisk : public ::testing::TestWithParam<FullOutput> {};

TEST_P(FullDisk, SimulateKeepsEveryEarlierOutput) {
  const std::string full = GetParam().file;
  if (full == "transients.png" && !have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path dir = fresh_path("full_" + full);
  const FullDiskRun r = run_onto_a_full_disk(std::string("simulate paper ") + GetParam().args, dir, full,
                                             kSimulateOutputs);
  expect_refused_whole(r, dir, full);
}

INSTANTIATE_TEST_SUITE_P(EachOutput, FullDisk,
                         ::testing::Values(FullOutput{"trajectory.csv", "--t-end 0.2"},
                                           FullOutput{"transients.gp", "--t-end 0.2 --dt-out 0.1"},
                                           FullOutput{"transients.png", "--t-end 0.2 --dt-out 0.1"},
                                           FullOutput{"summary.json", "--t-end 0.2 --dt-out 0.1 --no-plot"}),
                         [](const ::testing::TestParamInfo<FullOutput>& i) {
                           std::string name = i.param.file;
                           std::replace(name.begin(), name.end(), '.', '_');
                           return name;
                         });

// A sweep's rows on a full disk: today's code exited 0 with a cut file. stability.json is
// written first, then the sweep's two files; the picture's script before them (so the rows'
// own file is filled in a run that draws).
TEST(FullDisk, StabilitySweepKeepsEveryEarlierOutput) {
  const std::string sweep = "stability paper " + kAtEquilibrium + " --sweep c_phi=1e-4:1e-2:40:log";
  const std::vector<std::string> outputs = {"stability.json", "stability_sweep.csv", "stability_sweep_eigenvalues.csv"};
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"stability_sweep.csv", ""}, {"stability_sweep_eigenvalues.csv", " --no-plot"}, {"stability.json", " --no-plot"}};
  for (const auto& [full, plot] : cases) {
    const fs::path dir = fresh_path("full_" + full);
    expect_refused_whole(run_onto_a_full_disk(sweep + plot, dir, full, outputs), dir, full);
  }
}

// The case: a sweep onto a really full file system (a 64 KiB tmpfs).
TEST(FullDisk, StabilitySweepOntoASmallTmpfs) {
  const fs::path dir = fresh_path("tmpfs");
  fs::create_directories(dir);
  if (mount("tmpfs", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "; needs root); the "
                 << "file-size limit cases cover the same paths";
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

// A symbolic link planted at the folder's lock, at an output's name or at its .partial, to a
// file outside the folder or to a device, never lets simulate write through it: the link's
// target stays as it was; a link at the lock or at a .partial is refused in one line naming
// it (the link and the earlier outputs left as they were), and one at an output's own name is
// replaced by the new file, not written through.
TEST(Outputs, ALinkPlantedInTheFolderIsNeverWrittenThrough) {
  std::vector<std::string> names = {".softpinch.lock"};
  for (const auto& output : kSimulateOutputs) {
    names.push_back(output);
    names.push_back(output + ".partial");
  }
  for (const auto& name : names)
    for (const bool device : {false, true}) {
      const fs::path dir = fresh_path("linked");
      const fs::path precious = dir.parent_path() / "precious.txt";
      std::ofstream(precious) << "precious\n";
      const fs::path target = device ? fs::path("/dev/null") : precious;
      const bool refused = name == ".softpinch.lock" || name.ends_with(".partial");
      const auto old = plant_old_outputs(dir, refused ? kSimulateOutputs : std::vector<std::string>{});
      fs::create_symlink(target, dir / name);
      const CommandResult r = run("simulate paper --t-end 0.1 --quiet --out " + dir.string());
      EXPECT_EQ(read_file(precious), "precious\n") << name << ": " << r.out;
      if (refused) {
        EXPECT_EQ(r.exit_code, 2) << name << " to " << target << ": " << r.out;
        EXPECT_EQ(r.out, "softpinch: error: " + (dir / name).string() +
                             " is a symbolic link: refused; softpinch writes only files of its own folder, never "
                             "through a link (remove the link)\n")
            << name << " to " << target;
        EXPECT_EQ(fs::read_symlink(dir / name), target) << name;
        fs::remove(dir / name);
        expect_unchanged(dir, old);
      } else {
        EXPECT_EQ(r.exit_code, 0) << name << " to " << target << ": " << r.out;
        EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir / name))) << name << " to " << target;
      }
    }
}

// The lock's name (or an output's .partial) taken by a folder or a FIFO: refused in one line
// that says what is in the way, not "Is a directory" about the output folder, and no block
// on the FIFO.
TEST(Outputs, ALockOrAPartialThatIsAFolderOrAFifoIsRefusedInOneLine) {
  for (const char* name : {".softpinch.lock", "summary.json.partial"})
    for (const bool folder : {true, false}) {
      const fs::path dir = fresh_dir("lock_in_the_way");
      if (folder) fs::create_directories(dir / name);
      else ASSERT_EQ(::mkfifo((dir / name).c_str(), 0600), 0);
      const CommandResult r = run("simulate paper --t-end 0.05 --no-plot --quiet --out " + dir.string());
      EXPECT_EQ(r.exit_code, 2) << name << ": " << r.out;
      EXPECT_EQ(lines(r.out), 1) << name << ": " << r.out;
      const std::string says = std::string(name) == ".softpinch.lock"
                                   ? std::string(" is ") + (folder ? "a folder" : "not a regular file") +
                                         ", not softpinch's lock file: refused (remove it)"
                                   : (folder ? "Is a directory" : (dir / name).string() + " is not a regular file");
      EXPECT_NE(r.out.find(says), std::string::npos) << name << ": " << r.out;
      EXPECT_FALSE(fs::exists(dir / "summary.json")) << name;
    }
}

// Every command, a link planted at each name it writes (found from a clean run: its outputs,
// their .partial files, the lock): the link's target is never written, and the run either
// replaces the link with its own file (exit 0) or refuses it in one line (exit 2: the lock, a
// .partial, a journal, a design.json that is no study's).
struct LinkedCommand {
  const char* name;
  std::string args;        // OUT stands for the folder
  std::string setup = "";  // run first (OUT the same folder): what the command reads
};
// Test lists and failures name the command, not the struct's bytes.
void PrintTo(const LinkedCommand& c, std::ostream* os) { *os << c.name; }
class PlantedLink : public ::testing::TestWithParam<LinkedCommand> {};

// ARGS with OUT the folder DIR, and STUDY a two-sample grid study.
std::string with_out(std::string args, const fs::path& dir) {
  for (size_t at; (at = args.find("OUT")) != std::string::npos;) args.replace(at, 3, dir.string());
  const std::string study =
      write_study("linked", "[set]\nt_end = 0.05\n[[axis]]\nname = \"k1\"\nvalues = [1e5, 2e5]\n").string();
  for (size_t at; (at = args.find("STUDY")) != std::string::npos;) args.replace(at, 5, study);
  return args;
}

TEST_P(PlantedLink, NoFileOutsideTheFolderIsEverWritten) {
  const LinkedCommand& c = GetParam();
  const fs::path clean = fresh_dir(std::string("clean_") + c.name);
  if (!c.setup.empty()) ASSERT_EQ(run(with_out(c.setup, clean)).exit_code, 0);
  std::set<std::string> read;  // the setup's files: the command reads them
  for (const auto& e : fs::directory_iterator(clean)) read.insert(e.path().filename().string());
  const CommandResult first = run(with_out(c.args, clean));
  ASSERT_EQ(first.exit_code, 0) << first.out;
  std::vector<std::string> names = {".softpinch.lock"};
  for (const auto& e : fs::directory_iterator(clean)) {
    if (read.count(e.path().filename().string())) continue;
    names.push_back(e.path().filename().string());
    names.push_back(e.path().filename().string() + ".partial");
  }
  ASSERT_GT(names.size(), 2u);
  for (const std::string& name : names) {
    const fs::path dir = fresh_dir(std::string("planted_") + c.name);
    if (!c.setup.empty()) ASSERT_EQ(run(with_out(c.setup, dir)).exit_code, 0);
    const fs::path precious = dir.parent_path() / "precious.txt";
    std::ofstream(precious) << "precious\n";
    fs::create_symlink(precious, dir / name);
    const CommandResult r = run(with_out(c.args, dir));
    EXPECT_EQ(read_file(precious), "precious\n") << c.name << " " << name << ": " << r.out;
    // (A .partial the run does not stage, samples.csv's when it is sorted, keeps the link.)
    if (r.exit_code == 0) {
      if (!name.ends_with(".partial")) EXPECT_FALSE(fs::is_symlink(dir / name)) << c.name << " " << name;
    } else {
      EXPECT_EQ(r.exit_code, 2) << c.name << " " << name << ": " << r.out;
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.name << " " << name << ": " << r.out;
    }
    if (name == ".softpinch.lock" || (name.ends_with(".partial") && r.exit_code != 0))
      EXPECT_NE(r.out.find(" is a symbolic link: refused"), std::string::npos) << c.name << " " << name << ": " << r.out;
    if (name == ".softpinch.lock") EXPECT_EQ(r.exit_code, 2) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    EachCommand, PlantedLink,
    ::testing::Values(LinkedCommand{"simulate", "simulate paper --t-end 0.05 --quiet --out OUT"},
                      LinkedCommand{"equilibrium", "equilibrium paper --quiet --out OUT"},
                      LinkedCommand{"stability", "stability paper " + kAtEquilibrium +
                                                     " --sweep c_phi=1e-3:2e-3:2 --no-plot --quiet --out OUT"},
                      LinkedCommand{"continuation", "continuation paper --param k=3e5:2.9e5 --no-plot --quiet --out OUT"},
                      LinkedCommand{"study", "study STUDY --no-plot --quiet --out OUT"},
                      LinkedCommand{"track", "track paper --t-end 0.2 --no-plot --quiet --out OUT"},
                      LinkedCommand{"orbit", "orbit paper --set c_phi=0 --amplitude 0.05 --tolerance 1e-4 --quiet "
                                             "--out OUT"},
                      LinkedCommand{"view", "view OUT", "simulate paper --t-end 0.05 --no-plot --quiet --out OUT"},
                      LinkedCommand{"merge", "study merge OUT/../s1 OUT/../s2 --no-plot --out OUT",
                                    "study STUDY --shard 1/2 --no-plot --quiet --out OUT/../s1 && " + kExe +
                                        " study STUDY --shard 2/2 --no-plot --quiet --out OUT/../s2"}),
    [](const ::testing::TestParamInfo<LinkedCommand>& i) { return std::string(i.param.name); });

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

}  // namespace
