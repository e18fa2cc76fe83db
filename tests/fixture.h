// What the tests share: the shipped scenarios, a scratch folder per test, the CLI run as a user
// runs it (an argument vector, no shell: names with quotes and spaces arrive as they are). The
// tests in tests/<layer>/ include it as "fixture.h", and a layer's own helpers as
// "<layer>/<x>_fixture.h".
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "knuckle/scenario/scenario.h"

namespace knuckle::test {

namespace fs = std::filesystem;

inline std::string model(const std::string& name) { return std::string(KNUCKLE_MODELS) + "/" + name; }
inline Scenario shipped(const std::string& name) { return load_scenario(model(name)); }
// A shipped grasp ("pinch", "wrap") as its scenario file says.
inline Scenario grasp(const std::string& name) { return shipped(name + ".yaml"); }
// A shipped gripper scenario ("pinch", "wrap").
inline Scenario gripper(const std::string& g) { return shipped("gripper_" + g + ".yaml"); }

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
inline void write_file(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
struct CliRun {
  int status = -1;  // exit status; 128 + signal if killed
  std::string output;  // stdout and stderr
};

// Runs `knuckle args...` in `cwd` with `env` added ("NAME=value"). `while_running`, if given, is
// called with the child's pid after the start (to signal it); the run is then waited for.
// `before_exec`, if given, runs in the forked child just before the exec (a process group of its
// own, a resource limit).
inline CliRun run_cli(const std::vector<std::string>& args, const fs::path& cwd = {},
                      const std::vector<std::string>& env = {},
                      const std::function<void(pid_t)>& while_running = nullptr,
                      const std::function<void()>& before_exec = nullptr) {
  char name[] = "/tmp/knuckle-test-out-XXXXXX";
  const int fd = ::mkstemp(name);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(127);
    for (const std::string& e : env) ::putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv = {const_cast<char*>(KNUCKLE_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (before_exec) before_exec();
    ::execv(KNUCKLE_CLI, argv.data());
    ::_exit(127);
  }
  if (while_running) while_running(pid);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ::close(fd);
  CliRun r;
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  r.output = read_file(name);
  ::unlink(name);
  return r;
}

// A run folder of the shipped pinch episode at `dir` (a failure of the test if it does not run).
inline fs::path pinch_run_folder(const fs::path& dir) {
  const CliRun r = run_cli({"episode", model("pinch.yaml"), "--dir", dir.string(), "--quiet"});
  EXPECT_EQ(r.status, 0) << r.output;
  return dir;
}

// Runs a shell command line: a test tool (ffprobe, ffmpeg) or the CLI with a line of flags.
inline CliRun run_shell(const std::string& cmd) {
  CliRun r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}
// `knuckle ARGS` where ARGS is one line of flags (no quoting needed in the tests that use it).
inline CliRun cli(const std::string& args) { return run_shell(std::string(KNUCKLE_CLI) + " " + args); }

// Waits (up to `timeout_s`) until `p` exists; false on time-out.
inline bool wait_for_file(const fs::path& p, double timeout_s = 60) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(p)) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// The entries of a folder whose names hold ".tmp." (what an interrupted or failed write leaves).
inline std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) v.push_back(e.path().string());
  return v;
}

// A scratch folder for one test, removed after it.
class ScratchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("knuckle_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace knuckle::test
