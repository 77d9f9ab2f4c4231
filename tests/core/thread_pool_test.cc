#include "core/thread_pool.h"

#include <atomic>
#include <numeric>

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

TEST(ThreadPool, RunsEveryTaskAndReturnsResults) {
  ThreadPool pool(3, 2);
  std::vector<std::future<int>> results;
  for (int i = 0; i < 100; ++i) results.push_back(pool.Submit([i] { return i * i; }));
  int sum = 0;
  for (auto& result : results) sum += result.get();
  EXPECT_EQ(sum, 328350);
}

TEST(ThreadPool, QueueIsBounded) {
  std::atomic<int> running{0}, max_pending{0};
  std::atomic<int> submitted{0}, finished{0};
  {
    ThreadPool pool(2, 3);
    for (int i = 0; i < 50; ++i) {
      pool.Submit([&] {
        ++running;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        ++finished;
      });
      ++submitted;
      // Submit blocks while 3 tasks wait, so at most 2 running + 3 queued + this one are pending.
      max_pending = std::max(max_pending.load(), submitted.load() - finished.load());
    }
  }
  EXPECT_EQ(finished.load(), 50);
  EXPECT_LE(max_pending.load(), 6);
}

TEST(ThreadPool, ExceptionsReachTheFuture) {
  ThreadPool pool(1);
  auto result = pool.Submit([]() -> int { throw std::runtime_error("boom"); });
  EXPECT_THROW(result.get(), std::runtime_error);
}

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
