// Interrupts as a user meets them: SIGINT or SIGTERM at every stage (the picture, a stiff
// run between samples, a study's settling run, a continuation, a simulation, an
// equilibrium's simulation): exit 130, earlier outputs kept, no gnuplot left running.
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

// A command that prints nothing while it works, sent SIGINT 1.5 s after its start: it exits
// 130 within a second.
void expect_sigint_exit_within_a_second(const std::vector<std::string>& args) {
  Child c(args, {});
  ASSERT_GT(c.pid, 0);
  usleep(1500000);
  const auto t0 = std::chrono::steady_clock::now();
  kill(c.pid, SIGINT);
  EXPECT_EQ(c.finish(), 130) << c.text;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 1.0) << seconds << " s from the signal to the exit";
}

// Inside a study's settling run (a stiff c_phi = 10 N m s for 100 s, minutes of tiny dopri5
// steps; method = "auto" would take them in a second): exit 130 within a second, and the
// sample it was in is not recorded.
TEST(Interrupt, InsideAStudysSettlingRun) {
  const fs::path dir = fresh_path("interrupt_settling");
  fs::create_directories(dir);
  const fs::path study = dir / "settling.toml";
  std::ofstream(study) << "scenario = \"paper\"\n[set]\nmethod = \"dopri5\"\nt_end = 0.5\nc_phi = 0.0\n[[axis]]\nname = \"spin_rate0\"\n"
                          "values = [5.0]\n[evaluate]\nstability = true\nequilibrium = \"simulation\"\n"
                          "settle_c_phi = 10.0\nsettle_time = 100.0\n";
  expect_sigint_exit_within_a_second({"study", study.string(), "--threads", "1", "--no-plot", "--out",
                                      (dir / "out").string()});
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

// SIGHUP (a closed terminal, a dropped ssh session) as SIGTERM: outputs and lock cleaned up.
TEST(Interrupt, SighupAsSigterm) {
  expect_interrupted("interrupt_sighup", {"simulate", "paper", "--t-end", "20000", "--dt-out", "1"},
                     "softpinch: simulate paper t = ", SIGHUP, kSimulateOutputs);
}

// The family track, simulating and following the envelope (each prints a row's progress).
TEST(Interrupt, DuringAFamilyTrack) {
  const std::vector<std::string> outputs = {"family_track.csv", "track.json", "family_track.png"};
  expect_interrupted("interrupt_track", {"track", "paper", "--set", "c_phi=0", "--t-end", "1e5", "--no-plot"},
                     "softpinch: track paper t = ", SIGINT, outputs);
  expect_interrupted("interrupt_track_envelope",
                     {"track", "paper", "--set", "c_phi=0", "--t-end", "1e7", "--envelope", "--no-plot"},
                     "softpinch: track paper t = ", SIGTERM, outputs);
}

// In an orbit solve (the centred scenario's slow swing: a period of 10 s, tens of seconds of
// returns with their variational equations; it prints nothing while it works): exit 130
// within a second, nothing written.
TEST(Interrupt, DuringAnOrbitSolve) {
  const fs::path dir = fresh_path("interrupt_orbit");
  expect_sigint_exit_within_a_second(
      {"orbit", "centred", "--set", "c_phi=0", "--amplitude", "0.3", "--no-plot", "--out", dir.string()});
  for (const char* f : {"orbit.json", "orbit.csv", "orbit_multipliers.csv"}) EXPECT_FALSE(fs::exists(dir / f)) << f;
}

// And in an equilibrium's simulation, which writes nothing of its own.
TEST(Interrupt, DuringAnEquilibriumSimulation) {
  expect_interrupted("interrupt_equilibrium", {"equilibrium", "paper", "--from-simulation", "20000"},
                     "from-simulation t = ", SIGINT, {"equilibrium.json"});
}

}  // namespace
