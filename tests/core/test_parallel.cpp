// Tests of ase/core/parallel.hpp: parallel_for visits every index once whatever the thread
// count, its per-index results do not depend on it, and an exception is the one a serial
// loop throws (the lowest throwing index).
#include <ase/core/parallel.hpp>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/catch.hpp"

TEST_CASE("parallel_for visits every index once, per-index results independent of the thread count",
          "[core][parallel]") {
  for (const ase::Index n : {0, 1, 2, 7, 100}) {
    std::vector<double> ref;
    for (const int threads : {1, 2, 3, 8, 200}) {
      std::vector<double> out(static_cast<std::size_t>(n), -1.0);
      std::vector<std::atomic<int>> visits(static_cast<std::size_t>(n));
      std::atomic<int> max_worker{0};
      ase::parallel_for(n, threads, [&](ase::Index i, int worker) {
        ++visits[std::size_t(i)];
        double s = 0;
        for (int k = 1; k <= 1000; ++k) s += 1.0 / (double(k) + double(i));
        out[std::size_t(i)] = s;
        int m = max_worker.load();
        while (worker > m && !max_worker.compare_exchange_weak(m, worker)) {
        }
      });
      for (ase::Index i = 0; i < n; ++i) CHECK(visits[std::size_t(i)].load() == 1);
      // workers are numbered 0 .. min(threads, n) - 1
      CHECK(max_worker.load() < std::max<int>(1, int(std::min<ase::Index>(threads, n))));
      if (threads == 1) ref = out;
      CHECK(out == ref);
    }
  }
}

TEST_CASE("parallel_for rethrows the exception of the lowest throwing index", "[core][parallel]") {
  for (const int threads : {1, 2, 4}) {
    std::vector<std::atomic<int>> ran(50);
    try {
      ase::parallel_for(50, threads, [&](ase::Index i, int) {
        ++ran[std::size_t(i)];
        if (i == 13 || i == 31) throw std::runtime_error("index " + std::to_string(i));
      });
      FAIL("no exception");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "index 13");
    }
    // every index below the first throwing one ran, as in a serial loop
    for (int i = 0; i <= 13; ++i) CHECK(ran[std::size_t(i)].load() == 1);
  }
}
