// Child programs (ffmpeg, the plot script) started with an argument vector, never through a
// shell, so no path or name a user gives is ever parsed as a command.
#pragma once

#include <string>
#include <sys/types.h>
#include <vector>

namespace knuckle {

// How a child ended, and what it said on stderr (its last few kB).
struct ChildStatus {
  bool exited = false;  // false: killed by a signal (`signal`)
  int code = -1;        // exit status when exited
  int signal = 0;
  std::string stderr_text;
  bool ok() const { return exited && code == 0; }
  std::string describe() const;  // "exit status 1: <stderr>" / "killed by signal 15 (Terminated)"
};

// A running child, optionally fed on stdin. Its stdout goes to /dev/null; its stderr is kept.
class ChildProcess {
 public:
  // argv[0] is the program's path. Throws std::runtime_error if it cannot be started.
  explicit ChildProcess(const std::vector<std::string>& argv, bool pipe_stdin);
  ~ChildProcess();  // still running: closes its stdin, stops it (SIGTERM) and waits for it
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Writes all of `data` to the child's stdin; false if the child stopped reading (it has
  // exited or closed its input). A broken pipe never raises SIGPIPE in knuckle.
  bool write(const void* data, size_t size);
  ChildStatus wait();  // closes stdin, waits for the exit

 private:
  pid_t pid_ = -1;
  int stdin_fd_ = -1, stderr_fd_ = -1;
};

// `path` as an argument that a child program takes as a file path: one starting with '-' gets
// "./" before it, so that no program reads it as an option. (ffmpeg's outputs need more: video.cc.)
std::string path_argument(const std::string& path);

// Runs a child to completion with no input.
ChildStatus run_child(const std::vector<std::string>& argv);

// `name` found on $PATH (as execvp would), or "" if there is none.
std::string find_program(const std::string& name);

// The folder of the running executable (from /proc/self/exe), "" if unknown.
std::string executable_folder();

}  // namespace knuckle
