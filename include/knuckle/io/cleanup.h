// Interrupted runs leave nothing behind: temporary outputs and child programs are registered here,
// and on SIGINT/SIGTERM/SIGHUP they are removed (or stopped) before the process exits 128 + signal.
//
// The CLI calls install_interrupt_cleanup() first thing in main: it blocks those signals in every
// thread and waits for them on a thread of its own, so that the clean-up runs as ordinary code,
// not in an async signal handler. Library code registers and unregisters whether or not the
// handler is installed (tests do not install it).
//
// The handler never holds the registry's lock while it waits for a child: a thread that needs the
// lock (to reap or unregister a child) may hold the very pipe that child waits on. So, under the
// lock, it marks the interrupt and turns every child's stdin pipe into /dev/null (the child reads
// the end of its input at once); then, without the lock, it stops the children (SIGTERM, SIGKILL
// after a grace period) and waits for their exit; then it waits for the writes in progress to end
// (TemporaryWrite) and, holding that and the lock again to the exit, it removes the temporaries, reaps the children and exits. Once the interrupt is marked, no other thread reaps
// or signals a registered child, so no pid that the handler signals or reaps is ever reused.
#pragma once

#include <csignal>
#include <functional>
#include <string>
#include <sys/types.h>

namespace knuckle {

// Also ignores SIGXFSZ, so that a write past the file-size limit (ulimit -f) fails with EFBIG and
// is reported as a write error naming the file, instead of killing knuckle with its temporaries.
void install_interrupt_cleanup();

// What main() returns through: if an interrupt is being handled or is pending (a child killed by a
// Ctrl-C to the process group may have made the work fail before the handler woke), it waits for
// the handler to exit 130 / 143 instead, so that an interrupted run never reports an ordinary
// failure or success.
int exit_status(int code);

// A name for a temporary beside `path` ("PATH.tmp.PID.N") that no other writer uses.
std::string temporary_name(const std::string& path);

// A temporary file or folder (removed recursively) that is not yet renamed into place. Throws
// std::runtime_error once an interrupt is being handled: nothing new is started then.
void register_temporary(const std::string& path);
void unregister_temporary(const std::string& path);

// Renames a finished temporary into place and unregisters it, under the lock the interrupt
// handler takes: either the rename happens whole before the handler runs, or the handler removes
// the temporary and the rename never happens (then this throws; the process is exiting anyway).
// With `replace_folder`, an existing non-empty folder at `dst` is moved aside first and removed
// after (restored if the rename fails).
void rename_into_place(const std::string& tmp, const std::string& dst, bool replace_folder = false);

// Starts a child process to stop if knuckle is interrupted: runs `start` (which starts it and
// returns its pid, or -1 if it could not) under the registry's lock, and registers the child with
// the write end of its stdin pipe (-1 if none), which the handler may point at /dev/null (the
// number stays open, so a later write or close by its owner never reaches another file). So the
// handler either knows the child or it is never started: once an interrupt is being handled this
// throws std::runtime_error without calling `start`.
pid_t start_child(const std::function<pid_t()>& start, int stdin_fd = -1);
// Closes a registered child's stdin pipe (`fd`, then -1), under the lock: the handler never
// redirects a number that is closed or reused.
void close_child_stdin(pid_t pid, int& fd);
// Sends `sig` (SIGTERM unless told) to a registered child that has not been reaped, unless an
// interrupt is being handled (the handler stops the children then, and reaps them before it exits).
void stop_child(pid_t pid, int sig = SIGTERM);
// After the child has exited (waited for with WNOWAIT): reaps and unregisters it, and returns true;
// if an interrupt is being handled, leaves it to the handler (unreaped, so its pid is not reused
// while the handler may still signal it) and returns false.
bool reap_child(pid_t pid);

// Held by a thread while it creates or writes a file inside a temporary (a file of an output
// folder, or a file written atomically): the handler takes it exclusively before it removes the
// temporaries, so no file appears in a folder while it is being removed (which would leave the
// folder behind). Throws std::runtime_error, naming `path`, once an interrupt is being handled.
// Hold it only across the write itself, never while waiting for a child or another thread, and
// never while a TemporaryGuard or an OutputFolder is destroyed (that takes it too).
class TemporaryWrite {
 public:
  explicit TemporaryWrite(const std::string& path);
  ~TemporaryWrite();
  TemporaryWrite(const TemporaryWrite&) = delete;
  TemporaryWrite& operator=(const TemporaryWrite&) = delete;
};

// Registers a temporary for the lifetime of the guard; release() keeps it (it was renamed).
class TemporaryGuard {
 public:
  explicit TemporaryGuard(std::string path);
  ~TemporaryGuard();  // removes the temporary unless released (once an interrupt is marked, the handler does)
  TemporaryGuard(const TemporaryGuard&) = delete;
  TemporaryGuard& operator=(const TemporaryGuard&) = delete;
  void release();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool active_ = true;
};

}  // namespace knuckle
