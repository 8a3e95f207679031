#pragma once
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace sh::lab {

// A one-line progress bar on a terminal; silent otherwise (logs stay clean).
class ProgressBar {
 public:
  ProgressBar(std::string label, int total)
      : label_(std::move(label)), total_(total), tty_(isatty(STDERR_FILENO)), t0_(std::chrono::steady_clock::now()) {}
  void update(int done) {
    if (!tty_) return;
    const int width = 30, filled = width * done / total_;
    std::fprintf(stderr, "\r%-12s [%s%s] %5d/%d %6.1f frames/s", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done, total_, done / seconds());
    if (done == total_) std::fputc('\n', stderr);
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  std::string label_;
  int total_;
  bool tty_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace sh::lab
