#include "knuckle/io/cleanup.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <shared_mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "knuckle/io/errors.h"

namespace knuckle {
namespace {

// How long the children have to end after SIGTERM before they get SIGKILL. An ffmpeg whose input
// has ended finishes its file (removed after) within this; the whole interrupt stays well within
// the few seconds a user waits after Ctrl-C.
constexpr auto kGracePeriod = std::chrono::milliseconds(1500);

// Never destroyed: the interrupt thread may use them while the process exits.
std::mutex& registry_mutex() {
  static std::mutex* m = new std::mutex;
  return *m;
}
// Shared by the threads writing inside temporaries, taken exclusively by the handler (TemporaryWrite).
std::shared_mutex& write_gate() {
  static std::shared_mutex* m = new std::shared_mutex;
  return *m;
}
std::set<std::string>& temporaries() {
  static std::set<std::string>* s = new std::set<std::string>;
  return *s;
}
std::map<pid_t, int>& children() {  // pid -> the write end of its stdin pipe, or -1
  static std::map<pid_t, int>* m = new std::map<pid_t, int>;
  return *m;
}

void remove_path(const std::string& p) {
  std::error_code ec;
  std::filesystem::remove_all(p, ec);
}

// Set (under the registry's lock) once an interrupt is being handled; never cleared.
std::atomic<bool> g_interrupted{false};

// Removes a registered temporary, then unregisters it, inside a write: unregistered first, an
// interrupt handled in between would not remove it and would exit before this thread did; removed
// outside a write, the handler's removal of the same tree would race this one and stop at the
// first entry gone. Once an interrupt is marked it is the handler's to remove.
void remove_temporary(const std::string& path) {
  const std::shared_lock<std::shared_mutex> writing(write_gate());
  if (g_interrupted) return;
  remove_path(path);
  std::lock_guard<std::mutex> lock(registry_mutex());
  temporaries().erase(path);
}

std::atomic<bool> g_installed{false};

bool exited(pid_t pid) {
  siginfo_t info{};
  const int rc = ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT);
  return rc != 0 || info.si_pid == pid;  // an error (no such child) counts as gone
}

// Runs on its own thread: the signals are blocked everywhere else. It learns of a signal from a
// signalfd before taking it: the signal stays pending until the interrupt is marked, so that
// exit_status() always sees one or the other.
[[noreturn]] void wait_for_interrupt(int sfd) {
  // Its message must not kill knuckle by SIGPIPE when stderr is a pipe whose reader the same
  // Ctrl-C stopped (`knuckle ... 2>&1 | less`): the exit status is the interrupt's.
  sigset_t pipe_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, nullptr);
  pollfd p{sfd, POLLIN, 0};
  while (::poll(&p, 1, -1) != 1 || !(p.revents & POLLIN)) {
  }
  std::vector<pid_t> kids;
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    g_interrupted = true;
    // The children's stdin pipes become /dev/null: a child waiting for the end of its input (an
    // ffmpeg survives SIGTERM that way) gets it now, even while another thread still holds the
    // descriptor; that thread's writes go nowhere and its close closes /dev/null.
    const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    for (const auto& [pid, fd] : children()) {
      kids.push_back(pid);
      if (fd >= 0 && null_fd >= 0) ::dup3(null_fd, fd, O_CLOEXEC);
    }
    if (null_fd >= 0) ::close(null_fd);
  }
  int sig = 0;
  signalfd_siginfo si{};
  if (::read(sfd, &si, sizeof si) == static_cast<ssize_t>(sizeof si)) sig = static_cast<int>(si.ssi_signo);
  // Without the lock: the children are stopped and waited for. They stay unreaped until the end (no
  // other thread reaps them now), so no pid here can be reused by another process meanwhile.
  for (pid_t pid : kids) ::kill(pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + kGracePeriod;
  std::vector<pid_t> left = kids;
  while (!left.empty()) {
    std::vector<pid_t> still;
    for (pid_t pid : left)
      if (!exited(pid)) still.push_back(pid);
    left.swap(still);
    if (left.empty() || std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (pid_t pid : left) ::kill(pid, SIGKILL);
  for (pid_t pid : left) {
    siginfo_t info{};
    while (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT) != 0 && errno == EINTR) {
    }
  }
  // The children are gone, so none can write a temporary again; once the writes in progress have
  // ended, no thread of knuckle's can either (a new one throws). Both locks are held to the exit:
  // no other thread signals a pid after this (stop_child takes the registry's).
  write_gate().lock();
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    for (pid_t pid : kids) ::waitpid(pid, nullptr, WNOHANG);
    for (const std::string& path : temporaries()) remove_path(path);
    char msg[160];
    std::snprintf(msg, sizeof msg, "\nknuckle: interrupted (%s); unfinished outputs removed (finished ones are kept whole)\n",
                  sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP");
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, msg, std::strlen(msg));
    ::_exit(sig == SIGINT ? kExitSigInt : sig == SIGTERM ? kExitSigTerm : 128 + sig);
  }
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
  // A write past the file-size limit then fails (EFBIG), and the writer reports it naming the
  // file. Children get the default action back (child_process.cc says why).
  ::signal(SIGXFSZ, SIG_IGN);
  const int sfd = ::signalfd(-1, &set, SFD_CLOEXEC);
  if (sfd < 0) {  // no clean-up then, but Ctrl-C still stops knuckle
    std::perror("knuckle: cannot wait for interrupts (signalfd); an interrupt may leave temporaries");
    pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
    return;
  }
  g_installed = true;
  std::thread(wait_for_interrupt, sfd).detach();
}

std::string temporary_name(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

int exit_status(int code) {
  if (!g_installed) return code;
  for (;;) {  // the handler exits the process
    sigset_t pending;
    sigemptyset(&pending);
    ::sigpending(&pending);
    bool signalled = g_interrupted;
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) signalled = signalled || sigismember(&pending, sig) == 1;
    if (!signalled) return code;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void register_temporary(const std::string& path) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  if (g_interrupted) throw std::runtime_error(path + ": not started, knuckle is being interrupted");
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
  if (!old.empty()) remove_temporary(old);
}

pid_t start_child(const std::function<pid_t()>& start, int stdin_fd) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  if (g_interrupted) throw std::runtime_error("not started, knuckle is being interrupted");
  const pid_t pid = start();
  if (pid > 0) children()[pid] = stdin_fd;
  return pid;
}

void close_child_stdin(pid_t pid, int& fd) {
  if (fd < 0) return;
  std::lock_guard<std::mutex> lock(registry_mutex());
  ::close(fd);
  fd = -1;
  const auto it = children().find(pid);
  if (it != children().end()) it->second = -1;
}

void stop_child(pid_t pid, int sig) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  if (!g_interrupted) ::kill(pid, sig);  // else the handler stops it
}

bool reap_child(pid_t pid) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  if (g_interrupted) return false;
  int status = 0;
  ::waitpid(pid, &status, WNOHANG);  // it has exited: this does not wait
  children().erase(pid);
  return true;
}

TemporaryWrite::TemporaryWrite(const std::string& path) {
  write_gate().lock_shared();
  if (g_interrupted) {
    write_gate().unlock_shared();
    throw std::runtime_error(path + ": not written, knuckle is being interrupted");
  }
}
TemporaryWrite::~TemporaryWrite() { write_gate().unlock_shared(); }

TemporaryGuard::TemporaryGuard(std::string path) : path_(std::move(path)) { register_temporary(path_); }
TemporaryGuard::~TemporaryGuard() {
  if (active_) remove_temporary(path_);
}
void TemporaryGuard::release() {
  if (active_) unregister_temporary(path_);
  active_ = false;
}

}  // namespace knuckle
