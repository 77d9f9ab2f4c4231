#pragma once

#include <chrono>
#include <map>
#include <string>
#include <utility>

namespace uwsfm {

// Runs f() and adds its wall time (s) to seconds[phase], also when f throws; returns f's result.
// What every stage's report of time per phase is made of.
template <typename F>
auto Timed(std::map<std::string, double>& seconds, const std::string& phase, F&& f) {
  struct Stop {
    double& total;
    std::chrono::steady_clock::time_point start;
    ~Stop() { total += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
  } stop{seconds[phase], std::chrono::steady_clock::now()};
  return std::forward<F>(f)();
}

}  // namespace uwsfm
