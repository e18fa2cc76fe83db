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

}  // namespace knuckle
