#pragma once
// A progress bar with an estimate of the time left, on stderr. On a terminal it redraws one line;
// otherwise (a log file, CI) it prints a line at every tenth of the work, so logs stay short.
#include <chrono>
#include <string>

namespace eta {

class ProgressBar {
 public:
  ProgressBar(std::string label, int total, bool enabled = true);
  ~ProgressBar();  // ends the line
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Marks `done` of `total` finished; `note` is shown after the bar (e.g. the current object).
  void Update(int done, const std::string& note = "");

 private:
  std::string label_;
  int total_ = 0;
  bool enabled_ = true;
  bool tty_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace eta
