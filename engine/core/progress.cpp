#include "engine/core/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace eta {

ProgressBar::ProgressBar(std::string label, int total, bool enabled)
    : label_(std::move(label)),
      total_(std::max(total, 1)),
      enabled_(enabled),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() {
  if (enabled_ && tty_) std::fputc('\n', stderr);
}

void ProgressBar::Update(int done, const std::string& note) {
  if (!enabled_) return;
  done = std::clamp(done, 0, total_);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double left = done > 0 ? elapsed * (total_ - done) / done : 0.0;
  constexpr int kWidth = 30;
  const int filled = kWidth * done / total_;
  if (tty_) {
    std::fprintf(stderr, "\r%s [%s%s] %d/%d  %.0f s elapsed, ~%.0f s left  %-30.30s",
                 label_.c_str(), std::string(static_cast<size_t>(filled), '#').c_str(),
                 std::string(static_cast<size_t>(kWidth - filled), '.').c_str(), done, total_,
                 elapsed, left, note.c_str());
    std::fflush(stderr);
    return;
  }
  const int decile = 10 * done / total_;
  if (decile == last_decile_) return;
  last_decile_ = decile;
  std::fprintf(stderr, "%s %d/%d (%d %%)  %.0f s elapsed, ~%.0f s left  %s\n", label_.c_str(), done,
               total_, 100 * done / total_, elapsed, left, note.c_str());
}

}  // namespace eta
