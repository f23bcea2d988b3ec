// The one parallel loop of the studies: iterations handed out dynamically to T threads.
//
// OpenMP (schedule(dynamic, 1)) in normal builds. ThreadSanitizer does not see the
// synchronisation inside GCC's libgomp (it is not instrumented) and reports its barriers as
// races, so a TSan build (SOFTPINCH_TSAN) runs the same loop on std::thread with an atomic
// counter, which TSan understands: the body, where races could be ours, is checked the same.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#if defined(_OPENMP) && !defined(SOFTPINCH_TSAN)
#include <omp.h>
#endif

namespace softpinch::studies {

// Every core, as OpenMP counts them.
inline int default_thread_count() {
#if defined(_OPENMP) && !defined(SOFTPINCH_TSAN)
  return omp_get_num_procs();
#else
  const unsigned n = std::thread::hardware_concurrency();
  return n ? static_cast<int>(n) : 1;
#endif
}

// body(i, thread) for i in [0, n); thread ∈ [0, threads) names the caller's workspace.
// body must not throw.
template <class Body>
void parallel_for_dynamic(std::int64_t n, int threads, Body&& body) {
#if defined(_OPENMP) && !defined(SOFTPINCH_TSAN)
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::int64_t i = 0; i < n; ++i) body(i, omp_get_thread_num());
#else
  std::atomic<std::int64_t> next{0};
  auto worker = [&](int t) {
    for (std::int64_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < n;) body(i, t);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& th : pool) th.join();
#endif
}

}  // namespace softpinch::studies
