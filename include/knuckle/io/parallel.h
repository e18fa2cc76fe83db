// Fork/join over independent items: many trials on a few threads, each result in its own slot;
// and a pool of threads kept for batch after batch (a vector of environments).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace knuckle {

// Runs fn(i) for i in [0, n) on `jobs` threads (0: the machine's cores). Results go to slot i, so
// the thread count cannot change them; progress on stderr unless !show_progress. Rethrows the first
// failure, naming `what` and the item: an InputError as an InputError (exit 2), else runtime_error.
void parallel_for(size_t n, int jobs, bool show_progress, const char* what, const std::function<void(size_t)>& fn);

// Runs fn(begin, end) over [0, n) split among a fixed set of threads, the caller's among them:
// one batch after another, with no thread started per batch.
class WorkerPool {
 public:
  explicit WorkerPool(int threads);  // 0: the machine's cores
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  // Rethrows the first exception a part threw (after every part has ended).
  void run(size_t n, const std::function<void(size_t, size_t)>& fn);

 private:
  void work(int index);

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  const std::function<void(size_t, size_t)>* fn_ = nullptr;
  size_t n_ = 0;
  uint64_t batch_ = 0;
  int pending_ = 0;
  bool quit_ = false;
  std::exception_ptr error_;
};

}  // namespace knuckle
