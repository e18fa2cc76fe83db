// Progress of long work (sweeps, the grasp test, bench, rendering) on stderr: one line,
// rewritten in place, "sweep trials: 12/50 (24%), 8 s elapsed, ~25 s left". Shown only when
// stderr is a terminal and the user did not ask for quiet (--quiet): a log file or a pipe gets
// nothing, so scripts and CI see only results and errors.
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace knuckle {

// --quiet: no progress anywhere in this process.
void set_quiet(bool quiet);
// Whether progress lines are shown: stderr is a terminal and not quiet.
bool progress_shown();

class Progress {
 public:
  // `total` units of work; `shown` false keeps it silent (e.g. a caller's own --quiet).
  Progress(std::string what, size_t total, bool shown = true);
  ~Progress();  // ends the line, if one was drawn
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // `n` more units done (thread-safe); redraws at most twice a second, and at the end.
  void advance(size_t n = 1);
  // A new caption for the same line (e.g. the configuration being run).
  void set_what(std::string what);

 private:
  void draw_locked(double elapsed_s);

  std::mutex mu_;
  std::string what_;
  size_t total_, done_ = 0;
  bool shown_, drawn_ = false;
  double last_draw_s_ = -1;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace knuckle
