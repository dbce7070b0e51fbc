// Progress for long commands: a bar with rate and ETA on a terminal, plain lines otherwise.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

namespace mpuface::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total);
  void update(std::size_t done);  // call from one thread at a time
  void finish();

 private:
  std::string label_;
  std::size_t total_;
  bool tty_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

// Progress of a staged job (stage, done, total): stages with more than one step get a bar, the
// others a line when they start and one when they end, on stderr.
class StageProgress {
 public:
  void operator()(const std::string& stage, std::size_t done, std::size_t total);

 private:
  std::unique_ptr<ProgressBar> bar_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace mpuface::cli
