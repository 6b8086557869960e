// Data parallelism for loops whose iterations are independent: fn(begin, end) over [0, n) in
// contiguous ranges, one per thread. Every index belongs to exactly one range, so a loop that
// writes only its own indices (or reduces with max/min) gives the same result on any number
// of threads; sums must be reduced in index order by the caller to stay bit-exact.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

namespace mc {

// The threads to use for `requested` (0: the hardware's concurrency), in 1..64.
inline int thread_count(int requested = 0) {
  const int n = requested > 0 ? requested : int(std::thread::hardware_concurrency());
  return std::clamp(n, 1, 64);
}

// Runs fn(begin, end) over [0, n) split into `threads` (clamped to 1..64) contiguous ranges
// (serially below `min_parallel` items, where starting threads costs more than it saves). A
// thread that cannot be started runs its range on the calling thread. An exception thrown by
// fn on any thread is rethrown here once every range has ended (the first range's first).
template <typename Fn>
void parallel_ranges(size_t n, int threads, Fn&& fn, size_t min_parallel = 2048) {
  const size_t parts = size_t(std::clamp(threads, 1, 64));
  if (parts == 1 || n < min_parallel) {
    fn(size_t(0), n);
    return;
  }
  const size_t chunk = (n + parts - 1) / parts;
  std::vector<std::exception_ptr> errors(parts);
  auto run = [&fn, &errors](size_t part, size_t b, size_t e) {
    try {
      fn(b, e);
    } catch (...) {
      errors[part] = std::current_exception();
    }
  };
  std::vector<std::tuple<size_t, size_t, size_t>> here{{0, 0, std::min(n, chunk)}};
  std::vector<std::thread> pool;
  for (size_t p = 1; p < parts; ++p) {
    const size_t b = std::min(n, p * chunk), e = std::min(n, (p + 1) * chunk);
    if (b >= e) continue;
    try {
      pool.emplace_back(run, p, b, e);
    } catch (...) {  // no thread available: run this range here
      here.emplace_back(p, b, e);
    }
  }
  for (const auto& [part, b, e] : here) run(part, b, e);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& error : errors)
    if (error) std::rethrow_exception(error);
}

// The largest of the values fn(begin, end) returns over the ranges of parallel_ranges() (each
// range's own maximum, non-negative): the same on any number of threads, as a maximum does not
// depend on the order. 0 when n is 0.
template <typename Fn>
double parallel_max(size_t n, int threads, Fn&& fn, size_t min_parallel = 2048) {
  double largest = 0.0;
  std::mutex mutex;
  parallel_ranges(
      n, threads,
      [&](size_t begin, size_t end) {
        const double local = fn(begin, end);
        const std::lock_guard<std::mutex> lock(mutex);
        largest = std::max(largest, local);
      },
      min_parallel);
  return largest;
}

}  // namespace mc
