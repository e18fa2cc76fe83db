// Interrupted runs leave nothing behind: temporary outputs and child programs are registered here,
// and on SIGINT/SIGTERM/SIGHUP they are removed (or stopped) before the process exits 128 + signal.
//
// The CLI calls install_interrupt_cleanup() first thing in main: it blocks those signals in every
// thread and waits for them on a thread of its own (sigwait), so that the clean-up runs as
// ordinary code, not in an async signal handler. Library code registers and unregisters whether
// or not the handler is installed (tests do not install it).
#pragma once

#include <string>
#include <sys/types.h>

namespace knuckle {

void install_interrupt_cleanup();

// What main() returns through: if an interrupt is being handled (a child killed by it may have
// made the work fail meanwhile), it waits for the handler to exit 130 / 143 instead, so that an
// interrupted run never reports an ordinary failure or success.
int exit_status(int code);

// A name for a temporary beside `path` ("PATH.tmp.PID.N") that no other writer uses.
std::string temporary_name(const std::string& path);

// A temporary file or folder (removed recursively) that is not yet renamed into place.
void register_temporary(const std::string& path);
void unregister_temporary(const std::string& path);

// Renames a finished temporary into place and unregisters it, under the lock the interrupt
// handler takes: either the rename happens whole before the handler runs, or the handler removes
// the temporary and the rename never happens (then this throws; the process is exiting anyway).
// With `replace_folder`, an existing non-empty folder at `dst` is moved aside first and removed
// after (restored if the rename fails).
void rename_into_place(const std::string& tmp, const std::string& dst, bool replace_folder = false);

// A child process to stop (SIGTERM, then reap) if knuckle is interrupted.
void register_child(pid_t pid);
void unregister_child(pid_t pid);

// Registers a temporary for the lifetime of the guard; release() keeps it (it was renamed).
class TemporaryGuard {
 public:
  explicit TemporaryGuard(std::string path);
  ~TemporaryGuard();  // removes the temporary unless released
  TemporaryGuard(const TemporaryGuard&) = delete;
  TemporaryGuard& operator=(const TemporaryGuard&) = delete;
  void release();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool active_ = true;
};

}  // namespace knuckle
