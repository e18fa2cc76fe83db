// Interrupts, file-size limits and output names, as a user meets them through the CLI:
// - SIGINT or SIGTERM at any moment, sent to knuckle alone or to its whole process group (as a
//   terminal's Ctrl-C is, so that ffmpeg gets it too), ends knuckle within seconds with 130 / 143,
//   with no temporary and no child program left;
// - a write past the file-size limit (`ulimit -f`) is a failure naming the file, not a death by
//   SIGXFSZ, and leaves no temporary;
// - an output name is a file name, never an option or a protocol of ffmpeg's or the plot script's.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <sstream>

#include "fixture.h"
#include "knuckle/io/cleanup.h"
#include "knuckle/io/files.h"

using namespace knuckle::test;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The processes whose parent is this test, not counting zombies (which are reaped). With the test
// a child subreaper (prctl), a child program that knuckle left running when it exited (an ffmpeg,
// the plot script) is reparented to the test and shows here.
std::vector<pid_t> live_children() {
  std::vector<pid_t> v;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = read_file(e.path() / "stat");
    const size_t paren = stat.rfind(')');  // the command name in parentheses may hold anything
    char state = 0;
    int ppid = 0;
    if (paren == std::string::npos || std::sscanf(stat.c_str() + paren + 1, " %c %d", &state, &ppid) != 2) continue;
    if (ppid == ::getpid() && state != 'Z') v.push_back(std::stoi(name));
  }
  while (::waitpid(-1, nullptr, WNOHANG) > 0) {
  }
  return v;
}

// Whether `pid` (a child of this test) has exited, without reaping it (run_cli reaps it).
bool has_exited(pid_t pid) {
  siginfo_t info{};
  return ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid;
}

// How an interrupted run ended.
struct Interrupted {
  CliRun run;
  double exit_s = 0;  // from the signal to the exit (0: it had exited before the signal was due)
  std::vector<std::string> temporaries;
  std::vector<pid_t> children_left;
};

// Runs knuckle `args` in `cwd` and sends it `sig` after `delay_s`, to knuckle alone or to its
// process group. A run that has not ended a while after the signal is killed (its group and the
// children it left), so that one hang fails the test instead of stopping the loop.
Interrupted interrupt(const std::vector<std::string>& args, const fs::path& cwd, int sig, double delay_s, bool group) {
  constexpr double kGiveUpS = 12;
  Interrupted out;
  out.run = run_cli(
      args, cwd, {},
      [&](pid_t pid) {
        if (group) ::setpgid(pid, pid);  // as the child does itself: whichever runs first
        const auto t0 = Clock::now();
        while (seconds_since(t0) < delay_s) {
          if (has_exited(pid)) return;
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        ::kill(group ? -pid : pid, sig);
        const auto sent = Clock::now();
        while (!has_exited(pid) && seconds_since(sent) < kGiveUpS)
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        out.exit_s = seconds_since(sent);
        if (!has_exited(pid)) {
          ::kill(-pid, SIGKILL);
          ::kill(pid, SIGKILL);
        }
      },
      [group] {
        if (group) ::setpgid(0, 0);
      });
  out.temporaries = temporaries_in(cwd);
  out.children_left = live_children();
  for (pid_t p : out.children_left) ::kill(p, SIGKILL);
  if (!out.children_left.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    live_children();  // reaps them
  }
  return out;
}

// Every name in `v`, for a message.
template <class T>
std::string list(const std::vector<T>& v) {
  std::ostringstream s;
  for (const T& x : v) s << " " << x;
  return s.str();
}

class Interrupts : public ScratchTest {
 protected:
  void SetUp() override {
    ScratchTest::SetUp();
    // Children that knuckle leaves behind become this test's, where live_children() sees them.
    ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
    live_children();
  }
  // A run folder of the shipped pinch episode.
  fs::path run_folder() { return pinch_run_folder(dir_ / "run"); }
};

// Whether a file begins as an MP4 does ("ftyp" at byte 4) or as a GIF.
bool is_mp4(const fs::path& p) {
  const std::string h = read_file(p).substr(0, 8);
  return h.size() == 8 && h.substr(4) == "ftyp";
}
bool is_gif(const fs::path& p) { return read_file(p).rfind("GIF8", 0) == 0; }

// How many rounds an interrupt loop runs: fewer under the sanitizers (every process is several
// times slower there); KNUCKLE_INTERRUPT_ROUNDS=N, if set, runs N in each loop.
int rounds(int release_rounds) {
  if (const char* e = std::getenv("KNUCKLE_INTERRUPT_ROUNDS")) return std::max(1, std::atoi(e));
#ifdef KNUCKLE_SANITIZED
  return std::max(6, release_rounds / 3);
#else
  return release_rounds;
#endif
}

// How soon after the signal an interrupted run must have ended: 5 s, the promise, in a plain build;
// under the sanitizers, where every process is several times slower and two suites share the
// cores, 10 s (a deadlock still never ends, and the loop kills a run after 12 s).
#ifdef KNUCKLE_SANITIZED
constexpr double kMaxExitS = 10.0;
#else
constexpr double kMaxExitS = 5.0;
#endif

class InterruptLoop : public Interrupts {
 protected:
  // Runs `args` once uninterrupted (it works, and its duration says when to interrupt it), then
  // `n` times with SIGINT or SIGTERM at seeded random moments across most of that duration (the
  // first run is the slowest: caches are cold, the machine may be busier), sent to
  // knuckle alone or to its process group (the four kinds in turn). Each must end within 5 s of
  // the signal with 130 / 143 (or 0 if it was done first), with no temporary and no child left;
  // most must really have been interrupted.
  void loop(const std::string& name, const std::vector<std::string>& args, int n, unsigned seed) {
    const fs::path work = dir_ / "work";
    fs::create_directories(work);
    const auto t0 = Clock::now();
    const CliRun first = run_cli(args, work);
    const double duration = seconds_since(t0);
    ASSERT_EQ(first.status, 0) << name << ": " << first.output;
    ASSERT_TRUE(temporaries_in(work).empty()) << name << list(temporaries_in(work));
    fs::remove_all(work);
    std::mt19937 rng(seed);
    int interrupted = 0, finished_first = 0;
    double slowest = 0;
    for (int k = 0; k < n; ++k) {
      const int sig = k % 2 ? SIGTERM : SIGINT;
      const bool group = (k / 2) % 2 == 1;
      const double delay = std::uniform_real_distribution<double>(0.05, 0.7 * duration)(rng);
      fs::create_directories(work);
      const Interrupted r = interrupt(args, work, sig, delay, group);
      const std::string what = name + " " + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
                               (group ? " to its process group" : " to knuckle alone") + " after " +
                               std::to_string(delay) + " s";
      if (r.run.status == 0) {
        ++finished_first;  // it was done before the signal came (or before it was handled)
      } else {
        ++interrupted;
        EXPECT_EQ(r.run.status, sig == SIGINT ? 130 : 143) << what << ": " << r.run.output;
      }
      EXPECT_LE(r.exit_s, kMaxExitS) << what << ": it took " << r.exit_s << " s to end";
      EXPECT_TRUE(r.temporaries.empty()) << what << ": left" << list(r.temporaries);
      EXPECT_TRUE(r.children_left.empty()) << what << ": child processes left running:" << list(r.children_left);
      slowest = std::max(slowest, r.exit_s);
      fs::remove_all(work);
      if (HasFailure()) break;  // one failure says enough: the rest of the loop is not worth its minutes
    }
    std::printf("%s: %d interrupted, %d done before the signal; the slowest ended %.2f s after it (a run takes %.1f s)\n",
                name.c_str(), interrupted, finished_first, slowest, duration);
    if (!HasFailure()) {
      EXPECT_GE(4 * interrupted, 3 * n) << "most runs must really be interrupted";
    }
  }
};

// The deadlock: SIGINT to the process group during `render` with an MP4, a GIF and a still made
// knuckle's interrupt thread wait, holding the registry's lock, for the MP4's ffmpeg, which waited
// for the end of its input, which the main thread held open while it blocked on that lock (the
// GIF's ffmpeg had died of the SIGINT). The real ffmpeg, as there.
TEST_F(InterruptLoop, RenderToMp4GifAndStill) {
  const fs::path run = run_folder();
  loop("render", {"render", run.string(), "--out", "v.mp4", "--gif", "v.gif", "--still", "v.png", "--width", "320",
                  "--height", "240", "--frames-per-step", "1", "--quiet"},
       rounds(24), 1);
}

TEST_F(InterruptLoop, EpisodeWithVideo) {
  loop("episode --video", {"episode", model("pinch.yaml"), "--video", "e.mp4", "--dir", "ep", "--set", "render.width=160",
                           "--set", "render.height=120", "--set", "render.frames_per_step=1", "--quiet"},
       rounds(12), 2);
}

// Worker threads, the folder being built, the plot script (a child) and Fig. 5's rendering.
TEST_F(InterruptLoop, SweepWithPlots) {
  loop("sweep", {"sweep", "--out", "sw", "--world", "quasi_static", "--models", KNUCKLE_MODELS, "--table1-trials", "1",
                 "--fig7-trials", "1", "--fig8-trials", "1", "--noise-trials", "0", "--jobs", "2", "--quiet"},
       rounds(10), 3);
}

// Forks a process that installs the interrupt clean-up, runs what `make` returns on two threads
// without pause (each stops where the work throws: refused, or the folder gone, as the handler
// exits) and signals itself SIGTERM after `delay_ms`; returns its wait status.
int status_when_signalled(int delay_ms, const std::function<std::function<void(int)>()>& make) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    knuckle::install_interrupt_cleanup();
    const std::function<void(int)> work = make();
    auto thread = [&work](int who) {
      try {
        work(who);
      } catch (...) {
      }
      for (;;) ::pause();
    };
    std::thread a(thread, 0), b(thread, 1);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(::getpid(), SIGTERM);
    a.join();  // never returns: the handler exits the process
    ::_exit(1);
  }
  int status = 0;
  if (pid < 0 || ::waitpid(pid, &status, 0) != pid) return -1;
  return status;
}

// The sweep's plots: a SIGTERM to the process group killed the plot script, the main thread went on
// to write Fig. 5 and the folder's list into the folder while the handler removed it, and the
// folder was left behind (its removal met a file that appeared meanwhile). Here threads write into
// an output folder without pause while the process signals itself: the folder must go whole.
TEST_F(Interrupts, AFolderBeingWrittenIsRemovedWholeWhileThreadsStillWriteIntoIt) {
  for (int round = 0; round < 20; ++round) {
    const fs::path work = dir_ / ("w" + std::to_string(round));
    fs::create_directories(work);
    const int status = status_when_signalled(20 + 5 * round, [&work] {
      auto out = std::make_shared<knuckle::OutputFolder>((work / "out").string(), "test");
      return [out](int who) {
        for (int i = 0;; ++i) out->write("f" + std::to_string(who) + "_" + std::to_string(i % 500), "x");
      };
    });
    ASSERT_TRUE(WIFEXITED(status)) << "round " << round << ": status " << status;
    EXPECT_EQ(WEXITSTATUS(status), 143) << "round " << round;
    EXPECT_TRUE(temporaries_in(work).empty()) << "round " << round << ": left" << list(temporaries_in(work));
    EXPECT_FALSE(fs::exists(work / "out")) << "round " << round;
    if (HasFailure()) break;
  }
}

// The sweep makes its output folder after the work: a SIGTERM after the folder's name was
// registered and before the folder was made left the folder behind (the handler removed nothing,
// then the main thread made it). Here threads make output folders without pause while the process
// signals itself: none may be left.
TEST_F(Interrupts, AFolderBeingMadeWhenTheSignalComesIsNotLeftBehind) {
  for (int round = 0; round < 20; ++round) {
    const fs::path work = dir_ / ("w" + std::to_string(round));
    fs::create_directories(work);
    const int status = status_when_signalled(20 + 3 * round, [&work] {
      return [&work](int who) {
        for (;;) knuckle::OutputFolder out((work / ("out" + std::to_string(who))).string(), "test");
      };
    });
    ASSERT_TRUE(WIFEXITED(status)) << "round " << round << ": status " << status;
    EXPECT_EQ(WEXITSTATUS(status), 143) << "round " << round;
    EXPECT_TRUE(temporaries_in(work).empty()) << "round " << round << ": left" << list(temporaries_in(work));
    if (HasFailure()) break;
  }
}

// SIGXFSZ at a file-size limit killed knuckle (status 153, no message) and left the temporary.
TEST_F(Interrupts, AFileSizeLimitIsAWriteFailureNamingTheFile) {
  const fs::path run = run_folder();
  auto limited = [](rlim_t bytes) {
    return [bytes] {
      const rlimit lim{bytes, bytes};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    };
  };
  // A run folder's trace (OutputFolder), a still (write_file_atomic), an MP4 (ffmpeg writes it:
  // the limit kills it, and knuckle reports that).
  struct Case {
    std::vector<std::string> args;
    std::string name, says;
  };
  const std::vector<Case> cases = {
      {{"episode", model("pinch.yaml"), "--dir", "ed", "--quiet"}, "ed/", "write failed (File too large)"},
      {{"render", run.string(), "--still", "s.png", "--quiet"}, "s.png", "write failed (File too large)"},
      {{"render", run.string(), "--out", "v.mp4", "--width", "320", "--height", "240", "--frames-per-step", "1",
        "--quiet"},
       "v.mp4", "ffmpeg"},
  };
  const fs::path work = dir_ / "work";
  fs::create_directories(work);
  for (const Case& c : cases) {
    const CliRun r = run_cli(c.args, work, {}, nullptr, limited(8 << 10));
    EXPECT_EQ(r.status, 1) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find("knuckle: " + c.name), std::string::npos) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.name << ": " << r.output;
    EXPECT_TRUE(temporaries_in(work).empty()) << c.name << list(temporaries_in(work));
    EXPECT_FALSE(fs::exists(work / c.name)) << c.name;
  }
}

// Output names that look like ffmpeg's options or protocols: `-y.mp4` was taken as an option,
// `a:b.mp4` as a protocol, `file:c.mp4` wrote `c.mp4.tmp...` (then the rename failed), `pipe:1.mp4`
// sent the video to stdout. Each is now the file of that name.
TEST_F(Interrupts, OutputNamesAreFileNamesNotOptionsOrProtocols) {
  const fs::path run = run_folder();
  const fs::path work = dir_ / "work";
  fs::create_directories(work);
  for (const auto& [mp4, gif] : std::vector<std::pair<std::string, std::string>>{
           {"-y.mp4", "-g.gif"}, {"a:b.mp4", "a:b.gif"}, {"file:c.mp4", "file:c.gif"}, {"pipe:1.mp4", "pipe:1.gif"}}) {
    const CliRun r = run_cli({"render", run.string(), "--out", mp4, "--gif", gif, "--width", "160", "--height", "120",
                              "--frames-per-step", "1", "--quiet"},
                             work);
    EXPECT_EQ(r.status, 0) << mp4 << ": " << r.output;
    EXPECT_LT(r.output.size(), 4096u) << mp4 << ": the video went to stdout";
    EXPECT_TRUE(is_mp4(work / mp4)) << mp4;
    EXPECT_TRUE(is_gif(work / gif)) << gif;
  }
  // Nothing else was written: no file without its prefix, no temporary.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(work)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(list(names), " -g.gif -y.mp4 a:b.gif a:b.mp4 file:c.gif file:c.mp4 pipe:1.gif pipe:1.mp4");
}

// The plot script's path and the folder it draws into are plain paths too: a folder or a script
// whose name starts with '-' is not an option of python3's or of a script that parses options.
TEST_F(Interrupts, ThePlotScriptGetsPathsThatAreNotOptions) {
  // A stand-in plot script that, like most, parses its arguments (argparse), and draws one file.
  write_file(dir_ / "-plot.py",
             "import argparse, os\np = argparse.ArgumentParser()\np.add_argument('out')\n"
             "a = p.parse_args()\nopen(os.path.join(a.out, 'drawn.png'), 'w').close()\n");
  const CliRun r = run_cli({"sweep", "--out=-x", "--plot-script=-plot.py", "--world", "quasi_static", "--models",
                            KNUCKLE_MODELS, "--table1-trials", "1", "--fig7-trials", "1", "--fig8-trials", "1",
                            "--noise-trials", "0", "--quiet"},
                           dir_);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "-x" / "drawn.png")) << r.output;
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

}  // namespace
