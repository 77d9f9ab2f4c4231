#include "core/progress.h"

#include <unistd.h>

#include <cmath>

namespace uwsfm {

std::string FormatDuration(double seconds) {
  char text[32];
  if (!std::isfinite(seconds)) return "?";
  if (seconds < 60) {
    std::snprintf(text, sizeof(text), "%.1fs", seconds);
  } else if (seconds < 3600) {
    std::snprintf(text, sizeof(text), "%dm%02ds", static_cast<int>(seconds / 60),
                  static_cast<int>(seconds) % 60);
  } else {
    std::snprintf(text, sizeof(text), "%dh%02dm", static_cast<int>(seconds / 3600),
                  static_cast<int>(seconds / 60) % 60);
  }
  return text;
}

Progress::Progress(std::string label, std::size_t total, std::string unit, double interval_s,
                   std::FILE* stream)
    : label_(std::move(label)),
      total_(total),
      unit_(std::move(unit)),
      is_terminal_(isatty(fileno(stream)) == 1),
      interval_s_(is_terminal_ ? 0.2 : interval_s),
      stream_(stream),
      start_(Clock::now()),
      last_print_(start_) {}

Progress::~Progress() { Finish(); }

std::string Progress::Line() const {
  const std::size_t done = done_.load();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  // Under one a second (a depth map of 15 s), the time each: "0.1/s" would say little.
  char pace[64];
  if (rate >= 1.0 || done == 0) {
    std::snprintf(pace, sizeof(pace), "%.1f/s", rate);
  } else {
    std::snprintf(pace, sizeof(pace), "%.1f s each", 1.0 / rate);
  }
  char text[320];
  if (total_ > 0) {
    const double eta = rate > 0 ? (total_ - std::min(done, total_)) / rate : NAN;
    std::snprintf(text, sizeof(text), "[%s] %zu/%zu %s (%.1f%%), %s, ETA %s", label_.c_str(), done, total_,
                  unit_.c_str(), 100.0 * done / total_, pace, FormatDuration(eta).c_str());
  } else {
    std::snprintf(text, sizeof(text), "[%s] %zu %s, %s", label_.c_str(), done, unit_.c_str(), pace);
  }
  return text;
}

void Progress::Advance(std::size_t count) {
  done_ += count;
  const Clock::time_point now = Clock::now();
  std::unique_lock lock(print_mutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;  // another thread is printing; skip, never wait
  if (std::chrono::duration<double>(now - last_print_).count() < interval_s_) return;
  last_print_ = now;
  Print(false);
}

void Progress::Finish() {
  std::lock_guard lock(print_mutex_);
  if (finished_) return;
  finished_ = true;
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const std::string line = Line() + " in " + FormatDuration(elapsed);
  std::fprintf(stream_, is_terminal_ ? "\r%s\033[K\n" : "%s\n", line.c_str());
  std::fflush(stream_);
}

void Progress::Print(bool final) {
  const std::string line = Line();
  if (is_terminal_ && !final) {
    std::fprintf(stream_, "\r%s\033[K", line.c_str());
  } else {
    std::fprintf(stream_, "%s\n", line.c_str());
  }
  std::fflush(stream_);
}

}  // namespace uwsfm
