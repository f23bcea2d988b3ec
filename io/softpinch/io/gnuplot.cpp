#include "softpinch/io/gnuplot.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <sstream>

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/stopwatch.hpp"

extern char** environ;

namespace softpinch::io {

namespace fs = std::filesystem;

namespace {

constexpr double kGnuplotSeconds = 300;   // a drawing that takes longer is given up
constexpr double kStopGraceSeconds = 1;   // SIGTERM, then SIGKILL after this
constexpr int kPollMilliseconds = 20;

// True once the child has exited; it stays a zombie (WNOWAIT), so its process group id
// cannot be reused while stragglers of the group are stopped.
bool has_exited(pid_t pid) {
  siginfo_t info;
  std::memset(&info, 0, sizeof info);
  while (waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0) {
    if (errno != EINTR) return true;  // ECHILD: nothing left to wait for
  }
  return info.si_pid == pid;
}

int reap(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

// Stops gnuplot's whole process group and reaps gnuplot.
void stop_group(pid_t pid) {
  ::kill(-pid, SIGTERM);
  const auto t0 = std::chrono::steady_clock::now();
  while (!has_exited(pid) && seconds_since(t0) < kStopGraceSeconds) ::poll(nullptr, 0, 10);
  ::kill(-pid, SIGKILL);
  reap(pid);
}

// The last non-empty line of gnuplot's output, for the message.
std::string last_line(const std::string& out) {
  std::size_t end = out.find_last_not_of(" \n\r\t");
  if (end == std::string::npos) return "";
  const std::size_t begin = out.rfind('\n', end);
  return out.substr(begin == std::string::npos ? 0 : begin + 1, end + 1 - (begin == std::string::npos ? 0 : begin + 1));
}

}  // namespace

void check_complete_png(const fs::path& file, const fs::path& shown_as) {
  static constexpr unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static constexpr unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  auto incomplete = [&](const std::string& why) {
    return OutputError("cannot write " + shown_as.string() + ": " + why +
                       " (is the disk full, or the file-size limit reached?)");
  };
  struct stat st;
  if (::stat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_size < 20)
    throw incomplete("gnuplot's picture is missing or empty");
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw incomplete(std::string("cannot read gnuplot's picture: ") + std::strerror(errno));
  unsigned char head[8], tail[12];
  const bool ok = ::pread(fd, head, sizeof head, 0) == sizeof head &&
                  ::pread(fd, tail, sizeof tail, st.st_size - static_cast<off_t>(sizeof tail)) == sizeof tail;
  ::close(fd);
  if (!ok || std::memcmp(head, signature, sizeof head) != 0 || std::memcmp(tail, iend, sizeof tail) != 0)
    throw incomplete("gnuplot's picture is cut short (" + std::to_string(st.st_size) + " bytes, no PNG end)");
}

std::string gnuplot_quoted(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

bool run_gnuplot(const fs::path& script, std::string& message,
                 const std::vector<std::pair<std::string, std::string>>& strings) {
  throw_if_interrupted();
  std::string assignments;
  for (const auto& [name, value] : strings) assignments += name + " = " + gnuplot_quoted(value) + "; ";
  std::vector<std::string> args = {"gnuplot"};
  if (!assignments.empty()) {
    args.push_back("-e");
    args.push_back(assignments);
  }
  args.push_back(script.string());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  // gnuplot's output (its errors) comes back through a pipe; its stdin is /dev/null.
  int out_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    message = std::string("cannot start gnuplot: ") + std::strerror(errno);
    return false;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Its own process group: a Ctrl-C at the terminal reaches softpinch only, which stops
  // gnuplot itself, and the whole group (anything gnuplot starts) can be stopped at once.
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, "gnuplot", &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(out_pipe[1]);
  if (spawned != 0) {
    ::close(out_pipe[0]);
    message = spawned == ENOENT
                  ? "gnuplot not found (apt-get install gnuplot-nox); run `gnuplot " + script.string() + "` later"
                  : "cannot start gnuplot: " + std::string(std::strerror(spawned));
    return false;
  }

  std::string output;
  bool pipe_open = true;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    pollfd pfd{out_pipe[0], POLLIN, 0};
    const int ready = ::poll(pipe_open ? &pfd : nullptr, pipe_open ? 1 : 0, kPollMilliseconds);
    if (ready > 0) {
      char buf[4096];
      const ssize_t n = ::read(out_pipe[0], buf, sizeof buf);
      if (n > 0) {
        output.append(buf, static_cast<std::size_t>(n));
        if (output.size() > 16384) output.erase(0, output.size() - 8192);
      } else if (n == 0 || errno != EINTR) {
        pipe_open = false;
      }
    }
    if (interrupted()) {
      ::close(out_pipe[0]);
      stop_group(pid);
      throw Interrupted();
    }
    if (has_exited(pid)) break;
    if (seconds_since(t0) > kGnuplotSeconds) {
      ::close(out_pipe[0]);
      stop_group(pid);
      message = "gnuplot did not finish " + script.string() + " in " + format_number(kGnuplotSeconds) + " s";
      return false;
    }
  }
  ::kill(-pid, SIGKILL);  // anything gnuplot left running in its group
  const int status = reap(pid);
  for (char buf[4096]; pipe_open;) {  // what it wrote last
    const ssize_t n = ::read(out_pipe[0], buf, sizeof buf);
    if (n > 0) output.append(buf, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR) pipe_open = false;
  }
  ::close(out_pipe[0]);
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    const std::string why = last_line(output);
    message = "gnuplot failed on " + script.string() + (why.empty() ? "" : ": " + shown(why, 200));
    return false;
  }
  return true;
}

PlotResult draw_picture(OutputSet& set, const fs::path& script, const std::string& comment,
                        const std::vector<PlotData>& data, const fs::path& image, const std::string& body) {
  PlotResult r{false, script, image, ""};
  std::ostringstream gp;
  gp << comment << "# Run where softpinch ran: gnuplot " << script.string()
     << "  (the paths below are as given; -e \"image='other.png'\" draws elsewhere)\n";
  for (const PlotData& d : data)
    gp << "if (!exists(\"" << d.variable << "\")) " << d.variable << " = " << gnuplot_quoted(d.file.path().string())
       << "\n";
  gp << "if (!exists(\"image\")) image = " << gnuplot_quoted(image.string()) << "\n" << body;
  AtomicFile& script_file = set.add(script);
  script_file << gp.str();
  script_file.close();

  // gnuplot writes IMAGE.partial itself (it truncates the staged file and writes into it).
  AtomicFile& image_file = set.add(image);
  image_file.close();
  std::vector<std::pair<std::string, std::string>> strings;
  for (const PlotData& d : data) {
    d.file.close();  // everything on disk before gnuplot reads it
    strings.emplace_back(d.variable, d.file.partial_path().string());
  }
  strings.emplace_back("image", image_file.partial_path().string());
  r.drawn = run_gnuplot(script_file.partial_path(), r.message, strings);
  if (r.drawn) check_complete_png(image_file.partial_path(), image);
  if (!r.drawn) {
    // The message names the script the user keeps, not the .partial it ran as.
    const std::string staged = script_file.partial_path().string();
    if (const std::size_t at = r.message.find(staged); at != std::string::npos)
      r.message.replace(at, staged.size(), script.string());
    set.discard(image_file);
    set.retire(image);
  }
  return r;
}

void retire_picture(OutputSet& set, const fs::path& script, const fs::path& image) {
  set.retire(script);
  set.retire(image);
}

}  // namespace softpinch::io
