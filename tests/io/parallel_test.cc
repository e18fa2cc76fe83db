// The pool of threads kept from batch to batch (io/parallel.h WorkerPool): every item once, any
// batch size, a part's failure passed on to the caller, and the pool still usable after it.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "knuckle/io/parallel.h"

namespace knuckle::test {
namespace {

TEST(WorkerPool, SplitsABatchAmongItsThreadsAndPassesOnAFailure) {
  WorkerPool pool(3);
  EXPECT_EQ(pool.threads(), 3);
  for (size_t n : {size_t{1}, size_t{2}, size_t{7}, size_t{100}}) {
    std::vector<int> hits(n, 0);
    pool.run(n, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) ++hits[i];
    });
    EXPECT_EQ(hits, std::vector<int>(n, 1)) << n;
  }
  EXPECT_THROW(pool.run(10, [](size_t b, size_t) {
    if (b > 0) throw std::runtime_error("part failed");
  }), std::runtime_error);
  int after = 0;
  pool.run(4, [&](size_t b, size_t e) { if (b == 0) after = static_cast<int>(e); });  // still usable
  EXPECT_GT(after, 0);
}

}  // namespace
}  // namespace knuckle::test
