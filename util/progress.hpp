#pragma once
// A small terminal progress line for long runs: shown only when stderr is
// a TTY (or when forced), quiet in CI and logs.
#include <chrono>
#include <string>

namespace bionicwear {

class Progress {
 public:
  /// `label` is printed before the bar; `total` is the amount of work
  /// (e.g. simulated seconds or evaluations).
  Progress(std::string label, double total, bool force = false);
  ~Progress();
  /// Updates the line at most ~5 times a second.  `extra` is free text
  /// (e.g. "12034 particles, 1.2e7 p-steps/s").
  void update(double done, const std::string& extra = {});
  void finish(const std::string& extra = {});
  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  double total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace bionicwear
