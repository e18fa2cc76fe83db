#include "knuckle/io/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "knuckle/io/cleanup.h"

extern char** environ;

namespace knuckle {

std::string ChildStatus::describe() const {
  std::string s = exited ? "exit status " + std::to_string(code)
                         : "killed by signal " + std::to_string(signal) + " (" + ::strsignal(signal) + ")";
  std::string e = stderr_text;
  while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
  if (!e.empty()) s += ": " + e;
  return s;
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, bool pipe_stdin) {
  // The child's stderr goes to an unlinked temporary file, read back when it ends: a pipe could
  // fill while we block writing its stdin.
  char name[] = "/tmp/knuckle-child-stderr-XXXXXX";
  stderr_fd_ = ::mkostemp(name, O_CLOEXEC);
  if (stderr_fd_ < 0) throw std::runtime_error(argv[0] + ": cannot make a file for its messages (" + std::strerror(errno) + ")");
  ::unlink(name);
  int in_pipe[2] = {-1, -1};
  if (pipe_stdin && ::pipe2(in_pipe, O_CLOEXEC) != 0) {
    ::close(stderr_fd_);
    stderr_fd_ = -1;
    throw std::runtime_error(argv[0] + ": cannot make a pipe");
  }

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (pipe_stdin) posix_spawn_file_actions_adddup2(&fa, in_pipe[0], STDIN_FILENO);
  else posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, stderr_fd_, STDERR_FILENO);
  // The child starts with default signal handling and nothing blocked, whatever knuckle does
  // with SIGPIPE and the interrupt signals (cleanup.cc blocks those in knuckle's threads) and
  // SIGXFSZ (which knuckle ignores, to report a write past the file-size limit itself). A child
  // past that limit is then killed by SIGXFSZ, as any program run from a shell would be, and
  // knuckle reports its output failed: a program that does not check its writes cannot leave a
  // truncated file that looks finished.
  posix_spawnattr_t at;
  posix_spawnattr_init(&at);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int sig : {SIGPIPE, SIGINT, SIGTERM, SIGHUP, SIGXFSZ}) sigaddset(&defaults, sig);
  posix_spawnattr_setsigmask(&at, &none);
  posix_spawnattr_setsigdefault(&at, &defaults);
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);

  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // Started and registered with its pipe as one step (an interrupt redirects the pipe: cleanup.h).
  int rc = 0;
  std::string interrupted;
  try {
    pid_ = start_child(
        [&] {
          pid_t pid = -1;
          rc = ::posix_spawn(&pid, argv[0].c_str(), &fa, &at, args.data(), environ);
          return rc == 0 ? pid : -1;
        },
        pipe_stdin ? in_pipe[1] : -1);
  } catch (const std::exception& e) {
    interrupted = e.what();
  }
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&at);
  if (pipe_stdin) ::close(in_pipe[0]);
  if (rc != 0 || !interrupted.empty()) {
    if (pipe_stdin) ::close(in_pipe[1]);
    ::close(stderr_fd_);
    pid_ = -1;
    stderr_fd_ = -1;
    throw std::runtime_error(argv[0] + ": " + (interrupted.empty() ? "cannot start it (" + std::string(std::strerror(rc)) + ")" : interrupted));
  }
  stdin_fd_ = pipe_stdin ? in_pipe[1] : -1;
}

bool ChildProcess::write(const void* data, size_t size) {
  if (stdin_fd_ < 0) return false;
  // SIGPIPE for a write is sent to the writing thread: block it here, and take a pending one
  // away before unblocking, so a child that quits early is an error value, not knuckle's death.
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  bool ok = true;
  const char* p = static_cast<const char*>(data);
  for (size_t done = 0; done < size;) {
    const ssize_t n = ::write(stdin_fd_, p + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = false;
      break;
    }
    done += static_cast<size_t>(n);
  }
  // Also after a success: a write that the reader's exit cut short returns its partial count with
  // SIGPIPE raised, and the rest can then succeed (an interrupt points the pipe at /dev/null).
  const timespec zero{0, 0};
  while (sigtimedwait(&pipe_set, nullptr, &zero) == SIGPIPE) {
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

ChildStatus ChildProcess::wait() {
  ChildStatus st;
  close_child_stdin(pid_, stdin_fd_);
  if (pid_ < 0) return st;
  // Waited for without reaping it: reap_child reaps it only if no interrupt is being handled (the
  // handler may be signalling this pid, which must not be reused meanwhile).
  siginfo_t info{};
  int rc;
  while ((rc = ::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOWAIT)) != 0 && errno == EINTR) {
  }
  reap_child(pid_);
  pid_ = -1;
  if (rc != 0) {  // not a child of ours any more: it was stopped, never a success
    st.signal = SIGTERM;
  } else {
    st.exited = info.si_code == CLD_EXITED;
    st.code = st.exited ? info.si_status : -1;
    st.signal = st.exited ? 0 : info.si_status;
  }
  // The last 4 kB of what it said.
  const off_t end = ::lseek(stderr_fd_, 0, SEEK_END);
  const off_t from = end > 4096 ? end - 4096 : 0;
  ::lseek(stderr_fd_, from, SEEK_SET);
  char buf[4096];
  for (ssize_t n; (n = ::read(stderr_fd_, buf, sizeof buf)) > 0;) st.stderr_text.append(buf, static_cast<size_t>(n));
  ::close(stderr_fd_);
  stderr_fd_ = -1;
  return st;
}

namespace {

// Whether the child has exited, without reaping it.
bool has_exited(pid_t pid) {
  siginfo_t info{};
  return ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid != 0;
}

}  // namespace

ChildProcess::~ChildProcess() {
  if (pid_ > 0) {
    close_child_stdin(pid_, stdin_fd_);
    stop_child(pid_);
    // A child that ignores SIGTERM is killed after a grace period, so an error's unwinding never
    // waits on it for ever.
    constexpr int kGraceMs = 2000, kPollMs = 10;
    for (int waited = 0; waited < kGraceMs && !has_exited(pid_); waited += kPollMs) ::usleep(kPollMs * 1000);
    if (!has_exited(pid_)) stop_child(pid_, SIGKILL);
    wait();
  }
  if (stderr_fd_ >= 0) ::close(stderr_fd_);
}

ChildStatus run_child(const std::vector<std::string>& argv) { return ChildProcess(argv, false).wait(); }

std::string path_argument(const std::string& path) { return !path.empty() && path[0] == '-' ? "./" + path : path; }

std::string find_program(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t from = 0;
  while (from <= dirs.size()) {
    size_t colon = dirs.find(':', from);
    if (colon == std::string::npos) colon = dirs.size();
    const std::string dir = dirs.substr(from, colon - from);
    const std::string f = (dir.empty() ? "." : dir) + "/" + name;
    if (::access(f.c_str(), X_OK) == 0) return f;
    from = colon + 1;
  }
  return "";
}

std::string executable_folder() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  std::string p(buf, static_cast<size_t>(n));
  const size_t slash = p.find_last_of('/');
  return slash == std::string::npos ? "" : p.substr(0, slash);
}

}  // namespace knuckle
