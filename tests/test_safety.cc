// The reproducers of issue 9, run as a user runs knuckle: each one deleted a file, ran a command,
// crashed, hung or left a temporary behind. Now each is a clear exit and an intact folder.
#include <fcntl.h>
#include <sys/stat.h>

#include "fixture.h"
#include "knuckle/files.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

class Safety : public ScratchTest {
 protected:
  // A small executable script in the scratch folder.
  std::string script(const std::string& name, const std::string& body) {
    const fs::path p = dir_ / name;
    write_file(p, "#!/bin/sh\n" + body);
    fs::permissions(p, fs::perms::owner_all);
    return p.string();
  }
  // A run folder of the shipped pinch episode.
  fs::path run_folder() {
    const fs::path d = dir_ / "run";
    const CliRun r = run_cli({"episode", model("pinch.yaml"), "--dir", d.string()});
    EXPECT_EQ(r.status, 0) << r.output;
    return d;
  }
};

// Item 1: `--dir d` deleted thesis.tex; `--dir d/` deleted both; `--dir .` emptied the folder.
TEST_F(Safety, EpisodeDirNeverDeletesWhatKnuckleDidNotWrite) {
  fs::create_directories(dir_ / "d" / "sub");
  write_file(dir_ / "d" / "thesis.tex", "x");
  write_file(dir_ / "keep.txt", "k");
  for (const std::string target : {"d", "d/", "."}) {
    const CliRun r = run_cli({"episode", model("pinch.yaml"), "--dir", target}, dir_);
    EXPECT_EQ(r.status, 2) << target << ": " << r.output;
    EXPECT_NE(r.output.find(target + ": "), std::string::npos) << r.output;
  }
  EXPECT_EQ(read_file(dir_ / "d" / "thesis.tex"), "x");
  EXPECT_TRUE(fs::is_directory(dir_ / "d" / "sub"));
  EXPECT_EQ(read_file(dir_ / "keep.txt"), "k");
  EXPECT_TRUE(temporaries_in(dir_).empty());
  // Its own run folder it replaces, with or without the slash.
  for (const std::string target : {"run", "run/"}) {
    const CliRun r = run_cli({"episode", model("pinch.yaml"), "--dir", target}, dir_);
    EXPECT_EQ(r.status, 0) << r.output;
  }
  EXPECT_TRUE(fs::exists(dir_ / "run" / "trace.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "run" / kOutputMarker));
}

TEST_F(Safety, OutOverAFolderAndFramesIntoAForeignFolderAreRefused) {
  fs::create_directories(dir_ / "folder");
  write_file(dir_ / "folder" / "mine", "m");
  CliRun r = run_cli({"plan", model("pinch.yaml"), "--out", (dir_ / "folder").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("is a folder"), std::string::npos) << r.output;
  const fs::path run = run_folder();
  r = run_cli({"render", run.string(), "--frames", (dir_ / "folder").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(read_file(dir_ / "folder" / "mine"), "m");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "folder"), {}), 1);
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

// Found in review: an output of one kind never replaces another (frames over the run folder they
// are drawn from), and a path under a file is refused before the work.
TEST_F(Safety, AnOutputOfAnotherKindOrUnderAFileIsRefusedBeforeTheWork) {
  const fs::path run = run_folder();
  CliRun r = run_cli({"render", run.string(), "--frames", run.string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("is a run folder of knuckle episode, not a frames of knuckle render"), std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(run / "trace.csv"));
  write_file(dir_ / "plain", "p");
  r = run_cli({"episode", model("pinch.yaml"), "--dir", (dir_ / "plain" / "run").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("is not a folder"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("steps"), std::string::npos) << "the episode ran first: " << r.output;
  r = run_cli({"sweep", "--models", (dir_ / "nowhere").string(), "--out", (dir_ / "sw").string(), "--no-plot", "--quiet",
               "--table1-trials", "1", "--fig7-trials", "1", "--fig8-trials", "1", "--noise-trials", "0"});
  EXPECT_EQ(r.status, 2) << r.output;  // a missing scenario is bad input, whichever worker meets it
  EXPECT_FALSE(fs::exists(dir_ / "sw"));
}

// Item 2: `--out "x'; touch PWNED; '"` ran `touch`.
TEST_F(Safety, NoNameIsEverRunAsACommand) {
  const std::string hostile = "x'; touch PWNED; '\"$(touch PWNED2)\"";
  const CliRun r = run_cli({"sweep", "--models", KNUCKLE_MODELS, "--out", hostile, "--table1-trials", "1",
                            "--fig7-trials", "1", "--fig8-trials", "1", "--noise-trials", "0", "--quiet"},
                           dir_);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "PWNED"));
  EXPECT_FALSE(fs::exists(dir_ / "PWNED2"));
  EXPECT_TRUE(fs::exists(dir_ / hostile / "table1.md"));
  EXPECT_TRUE(fs::exists(dir_ / hostile / "table1.png")) << r.output;  // the plot script got the name intact
}

// Item 3: a repeated column in trace.csv was a segfault.
TEST_F(Safety, ARepeatedTraceColumnIsAnInputError) {
  const fs::path run = run_folder();
  write_file(run / "trace.csv",
             "step,action,p1_psi,p2_psi,p3_psi,t_n,pred1_deg,pred2_deg,pred3_deg,cum_eq2_nmm,cum_positive_work_nmm,"
             "sim_time_s,mj_state,step\n0,start,0,0,0,0,50,0,0,0,0,0,0 0.87 0 0\n");
  const CliRun r = run_cli({"render", run.string(), "--still", (dir_ / "x.png").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((run / "trace.csv").string() + ": line 1, column 'step': named twice"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

// Item 4: an ffmpeg that exits early killed knuckle with SIGPIPE (exit 141, no message).
TEST_F(Safety, AnFfmpegThatQuitsIsReportedWithItsOwnMessage) {
  const fs::path run = run_folder();
  const std::string out = (dir_ / "x.mp4").string();
  CliRun r = run_cli({"render", run.string(), "--out", out}, {}, {"KNUCKLE_FFMPEG=/bin/false"});
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("ffmpeg exit status 1"), std::string::npos) << r.output;
  // One that takes some frames, complains and dies midway.
  const std::string midway = script("ffmpeg", "head -c 3000000 > /dev/null\necho 'codec exploded' >&2\nexit 3\n");
  r = run_cli({"render", run.string(), "--out", out}, {}, {"KNUCKLE_FFMPEG=" + midway});
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("exit status 3: codec exploded"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

// Item 5: SIGINT/SIGTERM during `episode --video` left `<name>.mp4.tmp.<pid>` every time.
TEST_F(Safety, AnInterruptRemovesTheTemporariesAndTheChildAndExits130Or143) {
  // A stand-in ffmpeg that says when it has started and then takes frames forever.
  const std::string slow = script("ffmpeg", "echo $$ > \"" + (dir_ / "started").string() + "\"\ncat > /dev/null\n");
  for (const auto& [sig, code] : {std::pair{SIGINT, 130}, std::pair{SIGTERM, 143}}) {
    fs::remove(dir_ / "started");
    const std::string video = (dir_ / "v.mp4").string();
    pid_t ffmpeg_pid = 0;
    const CliRun r = run_cli({"episode", model("pinch.yaml"), "--video", video, "--dir", (dir_ / "ep").string()}, {},
                             {"KNUCKLE_FFMPEG=" + slow}, [&](pid_t pid) {
                               ASSERT_TRUE(wait_for_file(dir_ / "started"));
                               std::this_thread::sleep_for(std::chrono::milliseconds(200));
                               ffmpeg_pid = std::stoi(read_file(dir_ / "started"));
                               ::kill(pid, sig);
                             });
    EXPECT_EQ(r.status, code) << r.output;
    EXPECT_NE(r.output.find("interrupted"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(video));
    EXPECT_TRUE(temporaries_in(dir_).empty()) << temporaries_in(dir_)[0];
    EXPECT_NE(::kill(ffmpeg_pid, 0), 0) << "the child ffmpeg still runs";
  }
}

// Item 5: Ctrl-C during the sweep's plotting reported success with the PNGs missing.
TEST_F(Safety, AnInterruptWhilePlottingLeavesNoFolderAndFails) {
  // The plot script is run by Debian's python3: a stand-in that says it started, then dawdles.
  const std::string plot = (dir_ / "plot.py").string();
  write_file(plot, "import time\nopen('" + (dir_ / "plotting").string() + "', 'w').close()\ntime.sleep(30)\n");
  const fs::path out = dir_ / "sweep";
  const CliRun r = run_cli({"sweep", "--models", KNUCKLE_MODELS, "--out", out.string(), "--table1-trials", "1",
                            "--fig7-trials", "1", "--fig8-trials", "1", "--noise-trials", "0", "--quiet", "--plot-script", plot},
                           {}, {}, [&](pid_t pid) {
                             ASSERT_TRUE(wait_for_file(dir_ / "plotting"));
                             ::kill(pid, SIGINT);
                           });
  EXPECT_EQ(r.status, 130) << r.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

TEST_F(Safety, APlotScriptThatFailsIsAFailureButTheTablesAreKept) {
  const std::string plot = (dir_ / "plot.py").string();
  write_file(plot, "import sys\nsys.stderr.write('no matplotlib here\\n')\nsys.exit(1)\n");
  const fs::path out = dir_ / "sweep";
  const CliRun r = run_cli({"sweep", "--models", KNUCKLE_MODELS, "--out", out.string(), "--table1-trials", "1",
                            "--fig7-trials", "1", "--fig8-trials", "1", "--noise-trials", "0", "--quiet", "--plot-script", plot});
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("no matplotlib here"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "table1.md"));
}

// Item 6: timestep="0" made `episode` loop forever.
TEST_F(Safety, AZeroOrNegativeTimestepIsAModelError) {
  const std::string xml = read_file(model("finger.xml"));
  const size_t at = xml.find("timestep=\"");
  ASSERT_NE(at, std::string::npos);
  for (const std::string dt : {"0", "-0.001", "1e-12"}) {
    std::string bad = xml;
    bad.replace(at, xml.find('"', at + 10) - at + 1, "timestep=\"" + dt + "\"");
    write_file(dir_ / "finger.xml", bad);
    std::string scenario = read_file(model("pinch.yaml"));
    write_file(dir_ / "pinch.yaml", scenario);  // plant.model is relative: it finds the bad finger.xml
    const CliRun r = run_cli({"episode", (dir_ / "pinch.yaml").string()});
    EXPECT_EQ(r.status, 2) << dt << ": " << r.output;
    EXPECT_NE(r.output.find("timestep"), std::string::npos) << r.output;
  }
}

// Item 8: flags that were silently accepted or wrapped around.
TEST_F(Safety, BadFlagsAreRefusedNamingTheFlag) {
  for (const auto& [args, flag] :
       std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"plan", model("pinch.yaml"), "--neutral", "1,2,3,4"}, "--neutral"},
           {{"plan", model("pinch.yaml"), "--neutral", "1,2,"}, "--neutral"},
           {{"plan", model("pinch.yaml"), "--seed", "-1"}, "--seed"},
           {{"plan", model("pinch.yaml"), "--seed", "18446744073709551615"}, "--seed"},
           {{"sweep", "--jobs", "100000"}, "--jobs"},
           {{"sweep", "--jobs", "0"}, "--jobs"}}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.status, 2) << args[2] << " " << args.back() << ": " << r.output;
    EXPECT_NE(r.output.find(flag), std::string::npos) << r.output;
  }
}

TEST_F(Safety, ReplayRefusesNanInfiniteAndNegativeControls) {
  for (const std::string value : {"nan", "inf", "-0.25", "1e999", "0.25x"}) {
    write_file(dir_ / "t.csv", "step,action,p1_psi,p2_psi,p3_psi,t_n\n0,start,0,0,0,0\n1,P1+," + value + ",0,0,0\n");
    const CliRun r = run_cli({"replay", (dir_ / "t.csv").string(), "--scenario", model("pinch.yaml")});
    EXPECT_EQ(r.status, 2) << value << ": " << r.output;
    EXPECT_NE(r.output.find("t.csv: line 3, column 'p1_psi'"), std::string::npos) << r.output;
  }
}

TEST_F(Safety, MergeOfAShardWithANonNumberNamesTheFileAndLine) {
  fs::create_directories(dir_ / "s0");
  write_file(dir_ / "s0" / "trials.csv",
             "index,experiment,grasp,neutral1_deg,sigma,trial,seed,status,steps,cost_positive_work_nmm,cost_eq2_nmm,"
             "planning_s,wall_s,world,noise,gravity,free_reversals,reference_status,reference_cost_nmm,"
             "reference_expected_nmm\nzero,table1,pinch,50.0,0.00,0,1,reached,74,1,1,0,0,mujoco,per_action,scenario,0,"
             "none,0,\n");
  const CliRun r = run_cli({"sweep", "--merge", (dir_ / "s0").string(), "--out", (dir_ / "m").string(), "--no-plot"});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("trials.csv: line 2, column 'index'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "m"));
}

}  // namespace

// Fast start (issue 14): `knuckle` plans without loading MuJoCo, OSMesa or Mesa (the dynamic
// loader's own log says which libraries a process opened), and hands the commands that need
// them to knuckle-sim with the arguments and the exit status unchanged.
TEST(FastStart, PlanLoadsNoMujocoAndSimCommandsStillRun) {
  const CliRun plan = run_cli({"plan", model("pinch.yaml"), "--iters", "20"}, {}, {"LD_DEBUG=libs"});
  EXPECT_EQ(plan.status, 0) << plan.output;
  EXPECT_NE(plan.output.find("libyaml-cpp"), std::string::npos) << "LD_DEBUG showed nothing: the test sees no loads";
  for (const char* lib : {"libmujoco", "libOSMesa", "libLLVM", "libGL"})
    EXPECT_EQ(plan.output.find(lib), std::string::npos) << lib << " was loaded by knuckle plan";
  // --help lists every command, also those knuckle-sim runs.
  const CliRun help = run_cli({"--help"});
  EXPECT_EQ(help.status, 0);
  for (const char* c : {"plan", "optimal", "episode", "render", "replay", "sweep", "bench"})
    EXPECT_NE(help.output.find(std::string("  ") + c), std::string::npos) << c;
  // Handed over: MuJoCo's version, a sim command's own flags and its exit status for bad input.
  const CliRun version = run_cli({"--version"});
  EXPECT_EQ(version.status, 0);
  EXPECT_NE(version.output.find("(MuJoCo 2."), std::string::npos) << version.output;
  const CliRun episode_help = run_cli({"episode", "--help"});
  EXPECT_NE(episode_help.output.find("--adapt-stiffness"), std::string::npos) << episode_help.output;
  const CliRun bad = run_cli({"replay", "nowhere.csv", "--scenario", model("pinch.yaml")});
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("nowhere.csv"), std::string::npos) << bad.output;
}

// Progress (issue 14): a line with the count and the time left on a terminal (script(1) gives the
// command one), nothing on a file or a pipe, nothing with --quiet.
TEST_F(Safety, ProgressIsDrawnOnATerminalOnly) {
  const std::string sweep = std::string(KNUCKLE_CLI) + " sweep --models " + KNUCKLE_MODELS + " --no-plot --jobs 1 " +
                            "--table1-trials 1 --fig7-trials 1 --fig8-trials 1 --noise-trials 0 --out ";
  auto on_terminal = [&](const std::string& flags, const std::string& out) {
    return run_shell("script -qec '" + sweep + (dir_ / out).string() + flags + "' /dev/null");
  };
  const CliRun shown = on_terminal("", "a");
  EXPECT_EQ(shown.status, 0) << shown.output;
  EXPECT_NE(shown.output.find("sweep trials: "), std::string::npos) << shown.output;
  EXPECT_NE(shown.output.find("(100%)"), std::string::npos) << shown.output;
  EXPECT_NE(shown.output.find("s left"), std::string::npos) << shown.output;
  const CliRun quiet = on_terminal(" --quiet", "b");
  EXPECT_EQ(quiet.status, 0) << quiet.output;
  EXPECT_NE(quiet.output.find("Table I"), std::string::npos) << quiet.output;
  EXPECT_EQ(quiet.output.find("sweep trials: "), std::string::npos) << quiet.output;
  const CliRun file = run_cli({"sweep", "--models", KNUCKLE_MODELS, "--no-plot", "--jobs", "1", "--table1-trials", "1",
                               "--fig7-trials", "1", "--fig8-trials", "1", "--noise-trials", "0", "--out", (dir_ / "c").string()});
  EXPECT_EQ(file.status, 0) << file.output;
  EXPECT_EQ(file.output.find("sweep trials: "), std::string::npos) << file.output;
}
