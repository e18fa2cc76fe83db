#include "knuckle/io/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "knuckle/io/errors.h"
#include "knuckle/io/progress.h"

namespace knuckle {

void parallel_for(size_t n, int jobs, bool show_progress, const char* what, const std::function<void(size_t)>& fn) {
  jobs = std::max(1, jobs > 0 ? jobs : static_cast<int>(std::thread::hardware_concurrency()));
  std::atomic<size_t> next{0};
  std::mutex mu;
  std::string first_error;
  bool first_is_input = false;  // bad input stays bad input (exit 2), whichever thread met it
  {
    Progress progress(what, n, show_progress);
    auto worker = [&] {
      for (size_t i; (i = next.fetch_add(1)) < n;) {
        try {
          fn(i);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mu);
          if (first_error.empty()) {
            first_error = std::string(what) + " " + std::to_string(i) + ": " + e.what();
            first_is_input = dynamic_cast<const InputError*>(&e) != nullptr;
          }
        }
        progress.advance();
      }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < jobs; ++k) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }
  if (!first_error.empty()) {
    if (first_is_input) throw InputError(first_error);
    throw std::runtime_error(first_error);
  }
}

WorkerPool::WorkerPool(int threads) {
  const int n = threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  for (int i = 1; i < n; ++i) workers_.emplace_back([this, i] { work(i); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

namespace {
// Part `index` of `parts` of [0, n).
std::pair<size_t, size_t> part(size_t n, int index, int parts) {
  const size_t p = static_cast<size_t>(parts), i = static_cast<size_t>(index);
  return {n * i / p, n * (i + 1) / p};
}
}  // namespace

void WorkerPool::work(int index) {
  uint64_t seen = 0;
  for (;;) {
    const std::function<void(size_t, size_t)>* fn;
    size_t n;
    {
      std::unique_lock<std::mutex> lock(mu_);
      wake_.wait(lock, [&] { return quit_ || batch_ != seen; });
      if (quit_) return;
      seen = batch_;
      fn = fn_;
      n = n_;
    }
    std::exception_ptr err;
    const auto [b, e] = part(n, index, threads());
    try {
      if (b < e) (*fn)(b, e);
    } catch (...) {
      err = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mu_);
    if (err && !error_) error_ = err;
    if (--pending_ == 0) done_.notify_one();
  }
}

void WorkerPool::run(size_t n, const std::function<void(size_t, size_t)>& fn) {
  if (workers_.empty() || n < 2) {
    if (n) fn(0, n);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    fn_ = &fn;
    n_ = n;
    pending_ = static_cast<int>(workers_.size());
    error_ = nullptr;
    ++batch_;
  }
  wake_.notify_all();
  std::exception_ptr mine;
  const auto [b, e] = part(n, 0, threads());
  try {
    if (b < e) fn(b, e);
  } catch (...) {
    mine = std::current_exception();
  }
  std::unique_lock<std::mutex> lock(mu_);
  done_.wait(lock, [&] { return pending_ == 0; });
  if (mine) std::rethrow_exception(mine);
  if (error_) std::rethrow_exception(error_);
}

}  // namespace knuckle
