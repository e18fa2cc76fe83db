// Fork/join over independent items: many trials on a few threads, each result in its own slot.
#pragma once

#include <cstddef>
#include <functional>

namespace knuckle {

// Runs fn(i) for i in [0, n) on `jobs` threads (0: the machine's cores). Results go to slot i, so
// the thread count cannot change them; progress on stderr unless !show_progress. Rethrows the first
// failure, naming `what` and the item: an InputError as an InputError (exit 2), else runtime_error.
void parallel_for(size_t n, int jobs, bool show_progress, const char* what, const std::function<void(size_t)>& fn);

}  // namespace knuckle
