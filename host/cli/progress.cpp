#include "cli/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace mpuface::cli {

ProgressBar::ProgressBar(std::string label, std::size_t total)
    : label_(std::move(label)),
      total_(total),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {
  // Off a terminal (a log, a pipe) the first line comes at once, not after the first item: a
  // slow first scan must not look like a hang.
  if (!tty_ && total_ > 0) update(0);
}

void ProgressBar::update(std::size_t done) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  const double fraction = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  if (tty_) {
    if (done != total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    const int width = 30;
    const int filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r%s [%.*s%*s] %zu/%zu %.1f/s ETA %.0f s ", label_.c_str(), filled,
                 "==============================", width - filled, "", done, total_, rate, eta);
    std::fflush(stderr);
    return;
  }
  const int decile = static_cast<int>(fraction * 10);
  if (decile == last_decile_) return;
  last_decile_ = decile;
  std::fprintf(stderr, "%s: %zu/%zu (%.0f%%), %.1f/s, ETA %.0f s\n", label_.c_str(), done, total_,
               fraction * 100, rate, eta);
}

void ProgressBar::finish() {
  if (tty_) std::fprintf(stderr, "\n");
}

void StageProgress::operator()(const std::string& stage, std::size_t done, std::size_t total) {
  if (total > 1) {
    if (!bar_ || stage != stage_) {
      if (bar_) bar_->finish();
      bar_ = std::make_unique<ProgressBar>(stage, total);
      stage_ = stage;
    }
    bar_->update(done);
    if (done == total) {
      bar_->finish();
      bar_.reset();
    }
    return;
  }
  if (done == 0) {
    start_ = std::chrono::steady_clock::now();
    std::fprintf(stderr, "%s ...\n", stage.c_str());
  } else {
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, "%s: done in %.1f s\n", stage.c_str(), s);
  }
}

}  // namespace mpuface::cli
