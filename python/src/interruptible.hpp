// Running C++ from Python: the GIL released while it computes, and Ctrl-C honoured. Called
// from the main thread, the work runs on a worker thread while the main thread checks for
// signals every 20 ms; a KeyboardInterrupt (or whatever a Python signal handler raises)
// requests a stop (stop_request.hpp), which every computation polls, so the work ends
// within a second and the exception is raised. Called from another thread, the work runs on
// that thread (Python delivers signals to the main thread only).
//
// The request is the process's: Ctrl-C during a call on the main thread stops every softpinch
// call running at that time (in other threads they raise KeyboardInterrupt too). It is
// cleared when the last call ends. Ctrl-C while the main thread is not in a softpinch call
// reaches none; stop_running_calls() (softpinch.stop()) does, from any thread.
#pragma once

#include <functional>
#include <optional>
#include <type_traits>
#include <utility>

#include <pybind11/pybind11.h>

namespace softpinch::python {

// BODY must not touch Python objects. Its exceptions are rethrown here.
void run_interruptibly(const std::function<void()>& body);

// softpinch.stop(): asks every softpinch call running now, in any thread, to stop (each
// raises KeyboardInterrupt within a second). False, and nothing asked, when none runs: a
// request then would stop the next call.
bool stop_running_calls();

template <class F>
auto interruptible(F&& f) -> std::invoke_result_t<F&> {
  using R = std::invoke_result_t<F&>;
  if constexpr (std::is_void_v<R>) {
    run_interruptibly([&] { f(); });
  } else {
    std::optional<R> result;
    run_interruptibly([&] { result.emplace(f()); });
    return std::move(*result);
  }
}

}  // namespace softpinch::python
