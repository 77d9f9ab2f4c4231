#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>

namespace uwsfm {

// A progress line for long work, safe to advance from many threads:
//   [extract] 1200/5000 images (24.0%), 35.1/s, ETA 1m48s
// On a terminal it rewrites one line up to a few times a second; otherwise (a log file, CI)
// it prints a new line every `interval_s` seconds, so logs stay short but show the work moves.
class Progress {
 public:
  Progress(std::string label, std::size_t total, std::string unit = "items",
           double interval_s = 5.0, std::FILE* stream = stderr);
  ~Progress();  // prints the final line if Finish was not called

  void Advance(std::size_t count = 1);
  void Finish();

  std::size_t Done() const { return done_.load(); }
  // The line as it would be printed now (without line ending).
  std::string Line() const;

 private:
  void Print(bool final);

  using Clock = std::chrono::steady_clock;
  const std::string label_;
  const std::size_t total_;
  const std::string unit_;
  const bool is_terminal_;
  const double interval_s_;
  std::FILE* const stream_;
  const Clock::time_point start_;
  std::atomic<std::size_t> done_{0};
  std::mutex print_mutex_;
  Clock::time_point last_print_;
  bool finished_ = false;
};

// "1h02m", "3m05s", "12.3s".
std::string FormatDuration(double seconds);

}  // namespace uwsfm
