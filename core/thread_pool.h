#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace uwsfm {

// A fixed set of worker threads with a bounded queue: Submit blocks while the queue is full,
// so a producer of millions of tasks (pairs to match, images to render) never holds them all.
class ThreadPool {
 public:
  // num_threads <= 0 means one per hardware thread; max_queued <= 0 means 4 per thread.
  explicit ThreadPool(int num_threads = 0, int max_queued = 0);
  ~ThreadPool();  // finishes every queued task, then joins
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int NumThreads() const { return static_cast<int>(workers_.size()); }

  template <typename F>
  std::future<std::invoke_result_t<F>> Submit(F&& task) {
    using Result = std::invoke_result_t<F>;
    auto packaged = std::make_shared<std::packaged_task<Result()>>(std::forward<F>(task));
    std::future<Result> future = packaged->get_future();
    Enqueue([packaged] { (*packaged)(); });
    return future;
  }

 private:
  void Enqueue(std::function<void()> task);
  void WorkerLoop();

  std::vector<std::thread> workers_;
  std::deque<std::function<void()>> queue_;
  std::size_t max_queued_;
  std::mutex mutex_;
  std::condition_variable task_available_;
  std::condition_variable space_available_;
  bool stopping_ = false;
};

// The number of threads an option asks for: <= 0 means all hardware threads.
int EffectiveNumThreads(int num_threads);

// Runs body(i) for i in [0, count) on num_threads threads and rethrows the first exception.
// Each index runs exactly once; results written by index are deterministic whatever the
// thread count.
void ParallelFor(std::size_t count, int num_threads, const std::function<void(std::size_t)>& body);

}  // namespace uwsfm
