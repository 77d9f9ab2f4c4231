#include "core/thread_pool.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

TEST(ParallelFor, EachIndexOnceWhateverTheThreadCount) {
  for (const int threads : {1, 2, 5}) {
    std::vector<int> visits(1000, 0);
    ParallelFor(visits.size(), threads, [&](std::size_t i) { visits[i] += 1; });
    EXPECT_EQ(std::accumulate(visits.begin(), visits.end(), 0), 1000);
    EXPECT_EQ(*std::min_element(visits.begin(), visits.end()), 1);
  }
}

TEST(ParallelFor, RethrowsTheFirstError) {
  EXPECT_THROW(ParallelFor(100, 2,
                           [](std::size_t i) {
                             if (i == 37) throw std::invalid_argument("bad item");
                           }),
               std::invalid_argument);
}

}  // namespace
}  // namespace uwsfm
