// The interrupt handlers (io/interrupt.hpp): a signal requests a stop, which is thrown where
// a computation polls it.
#include <csignal>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "softpinch/io/interrupt.hpp"

namespace {

using namespace softpinch::io;

// In a child process, so that the request made here does not reach the other tests.
void expect_signal_requests_a_stop(int signal) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    install_interrupt_handlers();
    if (interrupted()) _exit(10);
    std::raise(signal);  // the handler returns: the process goes on, the request is set
    if (!interrupted() || interrupt_signal() != signal) _exit(11);
    try {
      throw_if_interrupted();
      _exit(12);
    } catch (const Interrupted&) {
    }
    softpinch::clear_stop_request();
    if (interrupted()) _exit(13);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the signal ended the process";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(Interrupt, SigintRequestsAStop) { expect_signal_requests_a_stop(SIGINT); }
TEST(Interrupt, SigtermRequestsAStop) { expect_signal_requests_a_stop(SIGTERM); }

}  // namespace
