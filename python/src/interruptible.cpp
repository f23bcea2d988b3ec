#include "interruptible.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <exception>
#include <mutex>
#include <thread>

#include <pythread.h>

#include "softpinch/stop_request.hpp"

namespace softpinch::python {

namespace py = pybind11;

namespace {

std::atomic<int> g_active{0};

// Counts the calls running; the last to end clears a stop request.
struct ActiveCall {
  ActiveCall() { ++g_active; }
  ~ActiveCall() {
    if (--g_active == 0) clear_stop_request();
  }
};

bool on_main_thread() {
  static const unsigned long main_ident =
      py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
  return PyThread_get_thread_ident() == main_ident;
}

}  // namespace

void run_interruptibly(const std::function<void()>& body) {
  const ActiveCall active;
  if (!on_main_thread()) {
    const py::gil_scoped_release no_gil;
    body();
    return;
  }
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::exception_ptr error;
  std::thread worker([&] {
    try {
      body();
    } catch (...) {
      error = std::current_exception();
    }
    {
      const std::lock_guard<std::mutex> lock(m);
      done = true;
    }
    cv.notify_all();
  });
  std::optional<py::error_already_set> raised;
  for (;;) {
    bool finished = false;
    {
      const py::gil_scoped_release no_gil;
      std::unique_lock<std::mutex> lock(m);
      finished = cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return done; });
    }
    if (finished) break;
    // Python's own handler ran on this thread: KeyboardInterrupt is now the pending error.
    if (!raised && PyErr_CheckSignals() != 0) {
      raised.emplace();
      request_stop(SIGINT);
    }
  }
  worker.join();
  if (raised) throw std::move(*raised);
  if (error) std::rethrow_exception(error);
}

bool stop_running_calls() {
  if (g_active.load() == 0) return false;
  request_stop(SIGINT);
  return true;
}

}  // namespace softpinch::python
