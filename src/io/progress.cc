#include "knuckle/io/progress.h"

#include <atomic>
#include <cstdio>

#include <unistd.h>

namespace knuckle {

namespace {
std::atomic<bool> g_quiet{false};
}

void set_quiet(bool quiet) { g_quiet = quiet; }

bool progress_shown() { return !g_quiet && ::isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::string what, size_t total, bool shown)
    : what_(std::move(what)), total_(total), shown_(shown && progress_shown()) {}

Progress::~Progress() {
  if (drawn_) std::fputs("\n", stderr);
}

void Progress::advance(size_t n) {
  if (!shown_) return;
  std::lock_guard<std::mutex> lock(mu_);
  done_ += n;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  if (done_ < total_ && el < last_draw_s_ + 0.5) return;  // at most two lines a second
  draw_locked(el);
}

void Progress::set_what(std::string what) {
  if (!shown_) return;
  std::lock_guard<std::mutex> lock(mu_);
  what_ = std::move(what);
}

void Progress::draw_locked(double el) {
  last_draw_s_ = el;
  drawn_ = true;
  const double left = done_ > 0 ? el / static_cast<double>(done_) * static_cast<double>(total_ - done_) : 0;
  // "\33[K" clears what a longer caption left on the line.
  std::fprintf(stderr, "\r%s: %zu/%zu (%.0f%%), %.0f s elapsed, ~%.0f s left\33[K", what_.c_str(), done_, total_,
               total_ ? 100.0 * static_cast<double>(done_) / static_cast<double>(total_) : 100.0, el, left);
  std::fflush(stderr);
}

}  // namespace knuckle
