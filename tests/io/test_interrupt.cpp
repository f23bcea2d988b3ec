// The interrupt flag (io/interrupt.hpp): set by a signal, thrown, and ending the process at
// once with 130 where asked.
#include <csignal>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "softpinch/io/interrupt.hpp"

namespace {

using namespace softpinch::io;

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
