#include "softpinch/io/interrupt.hpp"

#include <csignal>
#include <cstring>

namespace softpinch::io {

namespace {
extern "C" void on_interrupt(int sig) { request_stop(sig); }
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  // No SA_RESTART: a blocking wait returns EINTR and notices the request at once.
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // A closed terminal or a dropped ssh session: stop as for SIGTERM (outputs cleaned up, the
  // lock released), not die at once with .partial files and the lock left behind.
  sigaction(SIGHUP, &sa, nullptr);
}

}  // namespace softpinch::io
