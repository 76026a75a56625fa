#include "util/progress.hpp"

#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

namespace bionicwear {

Progress::Progress(std::string label, double total, bool force)
    : label_(std::move(label)), total_(total > 0 ? total : 1.0),
      enabled_(force || ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()), last_(start_ - std::chrono::seconds(1)) {}

Progress::~Progress() {
  if (enabled_ && !finished_) std::fputc('\n', stderr);
}

void Progress::update(double done, const std::string& extra) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200) && done < total_) return;
  last_ = now;
  const double frac = std::min(1.0, std::max(0.0, done / total_));
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = frac > 1e-9 ? elapsed * (1.0 - frac) / frac : 0.0;
  constexpr int kWidth = 24;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(kWidth - filled), '.');
  fmt::print(stderr, "\r{} [{}] {:5.1f}%  elapsed {:.0f}s  ETA {:.0f}s  {}\x1b[K", label_, bar, 100 * frac,
             elapsed, eta, extra);
  std::fflush(stderr);
}

void Progress::finish(const std::string& extra) {
  if (!enabled_ || finished_) return;
  last_ = {};
  update(total_, extra);
  std::fputc('\n', stderr);
  finished_ = true;
}

}  // namespace bionicwear
