#pragma once
/// \file parallel.hpp
/// \brief A parallel loop over an index range whose results do not depend on the thread
/// count (parallel_for): the flutter sweeps (flutter/boundary.hpp, flutter/pk.hpp) run their
/// sweep points, branches and crossing refinements through it.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "ase/core/config.hpp"
#include "ase/core/types.hpp"

namespace ase {

/// \brief Threads parallel_for() was asked for but could not create: the largest
/// shortfall since the start of the process (0: none). The results do not depend on it;
/// a program reports it as a warning.
ASE_INLINE std::atomic<int>& thread_shortfall();
/// \brief How many threads the parallel_for() call that fell short by thread_shortfall() asked for.
ASE_INLINE std::atomic<int>& thread_shortfall_asked();

/// \brief fn(i, worker) for every i in [0, n) on min(threads, n) threads (the calling
/// thread is worker 0), the indices handed out one at a time in increasing order.
///
/// Results that fn writes to per-index slots do not depend on the thread count. An
/// exception thrown by fn stops handing out indices; every lower index still runs, and
/// the exception of the lowest throwing index is rethrown (the one a serial loop throws).
/// Fewer threads than asked when the system cannot create more (see thread_shortfall()).
template <class Fn>
void parallel_for(Index n, int threads, Fn&& fn) {
  const int nt = int(std::max<Index>(1, std::min<Index>(threads, n)));
  if (nt <= 1) {
    for (Index i = 0; i < n; ++i) fn(i, 0);
    return;
  }
  std::atomic<Index> next{0};
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  Index error_index = n;
  std::exception_ptr error;
  const auto loop = [&](int worker) {
    while (!stop.load()) {
      const Index i = next.fetch_add(1);
      if (i >= n) return;
      try {
        fn(i, worker);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  // a thread the system cannot create (memory or process limits) is not an error: the
  // loop runs on the threads that were created, and thread_shortfall() reports it
  try {
    pool.reserve(std::size_t(nt - 1));
    for (int t = 1; t < nt; ++t) pool.emplace_back(loop, t);
  } catch (const std::exception&) {
    thread_shortfall().store(std::max(thread_shortfall().load(), nt - int(pool.size()) - 1));
    thread_shortfall_asked().store(std::max(thread_shortfall_asked().load(), nt));
  }
  loop(0);
  for (std::thread& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace ase

#if !ASE_COMPILED
#include "ase/core/parallel-inl.hpp"
#endif
