// Tests of base/parallel.h: every index is visited exactly once whatever the thread count, and
// an exception thrown on a worker thread reaches the caller (where the encoder's boundary
// turns it into a Status) instead of ending the process.
#include "base/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace mc {
namespace {

TEST(ParallelRanges, VisitsEveryIndexOnce) {
  for (const int threads : {1, 2, 3, 7}) {
    for (const size_t n : {size_t(0), size_t(5), size_t(4096), size_t(10007)}) {
      std::vector<std::atomic<int>> visits(n);
      parallel_ranges(n, threads, [&](size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i) visits[i].fetch_add(1);
      });
      for (size_t i = 0; i < n; ++i)
        ASSERT_EQ(visits[i].load(), 1) << "index " << i << " of " << n << ", threads " << threads;
    }
  }
}

TEST(ParallelRanges, WorkerExceptionReachesTheCaller) {
  for (const int threads : {1, 4}) {
    EXPECT_THROW(parallel_ranges(size_t(10000), threads,
                                 [](size_t begin, size_t end) {
                                   if (begin <= 9999 && 9999 < end)
                                     throw std::runtime_error("last index");
                                 }),
                 std::runtime_error)
        << threads;
  }
}

}  // namespace
}  // namespace mc
