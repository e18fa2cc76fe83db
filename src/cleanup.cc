#include "knuckle/cleanup.h"

#include <pthread.h>
#include <signal.h>
#include <sys/wait.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "knuckle/errors.h"

namespace knuckle {
namespace {

// Never destroyed: the interrupt thread may use them while the process exits.
std::mutex& registry_mutex() {
  static std::mutex* m = new std::mutex;
  return *m;
}
std::set<std::string>& temporaries() {
  static std::set<std::string>* s = new std::set<std::string>;
  return *s;
}
std::set<pid_t>& children() {
  static std::set<pid_t>* s = new std::set<pid_t>;
  return *s;
}

void remove_path(const std::string& p) {
  std::error_code ec;
  std::filesystem::remove_all(p, ec);
}

std::atomic<bool> g_interrupted{false};

// Runs on its own thread: the signals are blocked everywhere else.
[[noreturn]] void wait_for_interrupt(sigset_t set) {
  int sig = 0;
  while (sigwait(&set, &sig) != 0) {
  }
  g_interrupted = true;
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    for (pid_t pid : children()) ::kill(pid, SIGTERM);
    for (pid_t pid : children()) ::waitpid(pid, nullptr, 0);
    for (const std::string& p : temporaries()) remove_path(p);
    char msg[160];
    std::snprintf(msg, sizeof msg, "\nknuckle: interrupted (%s); unfinished outputs removed (finished ones are kept whole)\n",
                  sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP");
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, msg, std::strlen(msg));
  }
  ::_exit(sig == SIGINT ? kExitSigInt : sig == SIGTERM ? kExitSigTerm : 128 + sig);
}

}  // namespace

void install_interrupt_cleanup() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  // Threads started later (sweep workers) inherit the mask; child programs get it cleared
  // (child_process.cc), so Ctrl-C still stops them.
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread(wait_for_interrupt, set).detach();
}

std::string temporary_name(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

int exit_status(int code) {
  while (g_interrupted) std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the handler exits
  return code;
}

void register_temporary(const std::string& path) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  temporaries().insert(path);
}
void unregister_temporary(const std::string& path) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  temporaries().erase(path);
}
void rename_into_place(const std::string& tmp, const std::string& dst, bool replace_folder) {
  std::string old;
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    if (g_interrupted) throw std::runtime_error(dst + ": interrupted before it was renamed into place");
    struct stat st;
    std::error_code ec;
    if (replace_folder && ::lstat(dst.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && !std::filesystem::is_empty(dst, ec)) {
      old = temporary_name(dst + ".old");
      if (std::rename(dst.c_str(), old.c_str()) != 0)
        throw std::runtime_error(dst + ": cannot move the previous output aside (" + std::strerror(errno) + ")");
      temporaries().insert(old);  // the replaced output: removed below, or by an interrupt
    }
    if (std::rename(tmp.c_str(), dst.c_str()) != 0) {
      const std::string err = std::strerror(errno);
      if (!old.empty() && std::rename(old.c_str(), dst.c_str()) == 0) temporaries().erase(old);
      throw std::runtime_error(dst + ": cannot rename the finished output into place (" + err + ")");
    }
    temporaries().erase(tmp);
  }
  if (!old.empty()) {
    remove_path(old);
    unregister_temporary(old);
  }
}

void register_child(pid_t pid) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  children().insert(pid);
}
void unregister_child(pid_t pid) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  children().erase(pid);
}

TemporaryGuard::TemporaryGuard(std::string path) : path_(std::move(path)) { register_temporary(path_); }
TemporaryGuard::~TemporaryGuard() {
  if (!active_) return;
  unregister_temporary(path_);
  remove_path(path_);
}
void TemporaryGuard::release() {
  if (active_) unregister_temporary(path_);
  active_ = false;
}

}  // namespace knuckle
