// Reproducers of data loss and hangs found by probing the CLI as a user would, each run as a user
// runs knuckle: each one deleted a file, ran a command, crashed, hung or left a temporary behind.
// Each must end in a clear exit and an intact folder.
#include <fcntl.h>
#include <sys/stat.h>

#include "fixture.h"
#include "knuckle/io/files.h"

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
  fs::path run_folder() { return pinch_run_folder(dir_ / "run"); }
};

// Guards against: `--dir d` deleted thesis.tex; `--dir d/` deleted both; `--dir .` emptied the folder.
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

// Guards against: `--out "x'; touch PWNED; '"` ran `touch`.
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

// Guards against: a repeated column in trace.csv was a segfault.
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

// Guards against: an ffmpeg that exits early killed knuckle with SIGPIPE (exit 141, no message).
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

// An encoder that ignores SIGTERM and does not end at the end of its input: when the other video
// fails, the error's unwinding stops it (SIGKILL after a grace period) instead of waiting for ever.
TEST_F(Safety, AnEncoderThatIgnoresSigtermDoesNotHoldUpAnError) {
  const fs::path run = run_folder();
  // The GIF's encoder fails at once; the MP4's ignores SIGTERM and sleeps past its input's end.
  const std::string ffmpeg = script(
      "ffmpeg", "for a; do last=$a; done\ncase $last in *.gif.tmp.*) exit 1;; esac\ntrap '' TERM\ncat > /dev/null\nexec sleep 60\n");
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun r = run_cli({"render", run.string(), "--out", (dir_ / "v.mp4").string(), "--gif", (dir_ / "v.gif").string(),
                            "--width", "64", "--height", "48", "--quiet"},
                           {}, {"KNUCKLE_FFMPEG=" + ffmpeg});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("v.gif"), std::string::npos) << r.output;
  EXPECT_LT(s, 20) << "the error waited on an encoder that ignores SIGTERM";
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

// Guards against: SIGINT/SIGTERM during `episode --video` left `<name>.mp4.tmp.<pid>` every time.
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

// Guards against: Ctrl-C during the sweep's plotting reported success with the PNGs missing.
TEST_F(Safety, AnInterruptWhilePlottingLeavesNoFolderAndFails) {
  // The plot script is run by Debian's python3: a stand-in that says it started, then dawdles.
  const std::string plot = (dir_ / "plot.py").string();
  write_file(plot, "import time\nopen('" + (dir_ / "plotting").string() + "', 'w').close()\ntime.sleep(30)\n");
  const fs::path out = dir_ / "sweep";
  // Table I alone: the plot stage comes within seconds, also under the sanitizers (the plant
  // variants' exact searches on the balance would take minutes there).
  const CliRun r = run_cli({"sweep", "--models", KNUCKLE_MODELS, "--out", out.string(), "--table1-trials", "1",
                            "--only", "table1", "--quiet", "--plot-script", plot},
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
                            "--only", "table1", "--quiet", "--plot-script", plot});
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("no matplotlib here"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "table1.md"));
}

// Guards against: timestep="0" made `episode` loop forever.
TEST_F(Safety, AZeroOrNegativeTimestepIsAModelError) {
  const std::string xml = read_file(model("finger.xml"));
  const size_t at = xml.find("timestep=\"");
  ASSERT_NE(at, std::string::npos);
  for (const std::string dt : {"0", "-0.001", "1e-12"}) {
    std::string bad = xml;
    bad.replace(at, xml.find('"', at + 10) - at + 1, "timestep=\"" + dt + "\"");
    write_file(dir_ / "finger.xml", bad);
    std::string scenario = read_file(model("pinch.yaml"));
    scenario.replace(scenario.find("model: generated"), 16, "model: finger.xml");
    write_file(dir_ / "pinch.yaml", scenario);  // plant.model is relative: it finds the bad finger.xml
    const CliRun r = run_cli({"episode", (dir_ / "pinch.yaml").string()});
    EXPECT_EQ(r.status, 2) << dt << ": " << r.output;
    EXPECT_NE(r.output.find("timestep"), std::string::npos) << r.output;
  }
}

// Guards against: flags that were silently accepted or wrapped around.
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

// A user's file nested under a name the marker lists (summary.json replaced by a folder holding
// notes) survives: the marker is compared over the whole tree, type included.
TEST_F(Safety, FilesNestedUnderAListedNameAreNeverDeleted) {
  const fs::path run = run_folder();
  fs::remove(run / "summary.json");
  fs::create_directories(run / "summary.json");
  write_file(run / "summary.json" / "notes.txt", "mine");
  CliRun r = run_cli({"episode", model("pinch.yaml"), "--dir", run.string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("summary.json/"), std::string::npos) << r.output;
  EXPECT_EQ(read_file(run / "summary.json" / "notes.txt"), "mine");
  // A link or a pipe under a listed name is foreign too, and a listed file is still replaced.
  fs::remove_all(run / "summary.json");
  fs::create_symlink(dir_ / "elsewhere", run / "summary.json");
  r = run_cli({"episode", model("pinch.yaml"), "--dir", run.string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("summary.json (a link or a special file)"), std::string::npos) << r.output;
  fs::remove(run / "summary.json");
  r = run_cli({"episode", model("pinch.yaml"), "--dir", run.string()});
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(run / "summary.json"));
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

// No output is one of the command's inputs or another output, however it is spelled: the same
// name, ./name, a link to the folder, a hard link.
TEST_F(Safety, NoOutputIsAnInputOrAnotherOutput) {
  const fs::path run = run_folder();
  const std::string scenario = (dir_ / "S.yaml").string();
  write_file(scenario, read_file(model("pinch.yaml")));
  fs::create_directory_symlink(dir_, dir_ / "here");
  fs::create_hard_link(scenario, dir_ / "H.yaml");
  const std::string trace = (dir_ / "P.csv").string();
  ASSERT_EQ(run_cli({"plan", model("pinch.yaml"), "--iters", "20", "--out", trace}).status, 0);
  const std::string plan_csv = read_file(trace), run_trace = read_file(run / "trace.csv");
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"plan", scenario, "--summary-json", scenario}, "would overwrite what it reads: the scenario"},
      {{"plan", scenario, "--summary-json", (dir_ / "here" / "S.yaml").string()}, "would overwrite what it reads"},
      {{"plan", scenario, "--out", (dir_ / "H.yaml").string()}, "would overwrite what it reads"},
      {{"plan", scenario, "--out", (dir_ / "s.json").string(), "--summary-json", (dir_ / "." / "s.json").string()},
       "is also the path of --summary-json"},
      {{"render", run.string(), "--still", (run / "trace.csv").string()}, "the run folder's trace.csv"},
      {{"render", run.string(), "--out", (dir_ / "v.mp4").string(), "--still", (dir_ / "v.mp4").string()},
       "is also the path of the still"},
      {{"replay", trace, "--scenario", model("pinch.yaml"), "--out", trace}, "would overwrite what it reads: the trace"},
      {{"episode", (run / "scenario.yaml").string(), "--dir", run.string()}, "is a folder that holds an input"},
      {{"episode", scenario, "--dir", run.string(), "--video", (run / "v.mp4").string()}, "would hold another output"},
  };
  for (const Case& c : cases) {
    const CliRun r = run_cli(c.args);
    EXPECT_EQ(r.status, 2) << c.args[0] << " " << c.args.back() << ": " << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << r.output;
  }
  EXPECT_EQ(read_file(scenario), read_file(model("pinch.yaml")));
  EXPECT_EQ(read_file(trace), plan_csv);
  EXPECT_EQ(read_file(run / "trace.csv"), run_trace);
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
  EXPECT_TRUE(temporaries_in(dir_).empty());
  // Beside the inputs is fine: a still of the run inside its folder.
  const CliRun still = run_cli({"render", run.string(), "--still", (run / "final.png").string(), "--quiet"});
  EXPECT_EQ(still.status, 0) << still.output;
}

// A pipe as an input blocked for ever; /dev/zero and a sparse file were read up to the limit.
TEST_F(Safety, InputsThatAreNotRegularFilesOrAreTooLargeAreRefusedAtOnce) {
  const fs::path run = run_folder();
  fs::remove(run / "trace.csv");
  ASSERT_EQ(::mkfifo((run / "trace.csv").c_str(), 0600), 0);
  CliRun r = run_cli({"render", run.string(), "--still", (dir_ / "x.png").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("trace.csv: is not a regular file"), std::string::npos) << r.output;
  fs::remove(run / "trace.csv");
  fs::create_symlink("/dev/zero", run / "trace.csv");
  r = run_cli({"render", run.string(), "--still", (dir_ / "x.png").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("is not a regular file"), std::string::npos) << r.output;
  fs::remove(run / "trace.csv");
  std::ofstream(run / "trace.csv").close();
  ASSERT_EQ(::truncate((run / "trace.csv").c_str(), 300 << 20), 0);
  r = run_cli({"render", run.string(), "--still", (dir_ / "x.png").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("is 300 MiB, larger than 256 MiB"), std::string::npos) << r.output;
  fs::create_directories(dir_ / "s0");
  fs::create_symlink("/dev/zero", dir_ / "s0" / "trials.csv");
  r = run_cli({"sweep", "--merge", (dir_ / "s0").string(), "--out", (dir_ / "m").string(), "--no-plot"});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("s0/trials.csv: is not a regular file"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
  EXPECT_FALSE(fs::exists(dir_ / "m"));
}

// A run folder names its goal, and the default video is renders/<goal>.mp4: a goal of "../x"
// stays in renders/.
TEST_F(Safety, TheDefaultVideoNameStaysInRenders) {
  fs::create_directories(dir_ / "w");
  const CliRun ep = run_cli({"episode", model("pinch.yaml"), "--set", "goal.name=\"../../escape\"", "--dir",
                             (dir_ / "w" / "run").string(), "--quiet"});
  ASSERT_EQ(ep.status, 0) << ep.output;
  const CliRun r = run_cli({"render", "run", "--width", "64", "--height", "48", "--quiet"}, dir_ / "w");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "w" / "renders" / "_._.._escape.mp4")) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "escape.mp4"));
}

// What a command prints is an output too: a failed write to standard output is exit 1, named.
TEST_F(Safety, AFailedWriteToStandardOutputIsAFailure) {
  const CliRun r = run_shell("{ " + std::string(KNUCKLE_CLI) + " plan " + model("pinch.yaml") + " --iters 20 > /dev/full; }");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("standard output: write failed"), std::string::npos) << r.output;
}

// The smaller refusals: each exit 2 naming what was wrong.
TEST_F(Safety, ValuesThatLookRightButAreNotAreRefusedNamingTheKey) {
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::string pinch = model("pinch.yaml");
  const std::vector<Case> cases = {
      {{"plan", pinch, "--set", "goal.name=\"a\\x01b\""}, "goal.name': holds the control character 0x01"},
      {{"plan", pinch, "--set", "goal.name=\"a\\u009bb\""}, "goal.name': holds the control character U+009B"},
      {{"plan", pinch, "--seed", "9000000000000001"}, "--seed': expected a whole number in [0, 9000000000000000]"},
      {{"plan", pinch, "--set", "planner.iterations=\"150\""}, "expected a number, got the string '150'"},
      {{"plan", pinch, "--set", "planner.iterations=!!str 150"}, "expected a number, got the string '150'"},
      {{"plan", pinch, "--set", "plant.gravity=\"true\""}, "expected true or false"},
      {{"plan", pinch, "--set", "planner.seed=9000000000000001"}, "expected a whole number in [0, 9000000000000000]"},
      {{"plan", pinch, "--out", ""}, "--out: an empty value"},
      {{"bench", "--models", (dir_ / "nonexist").string()}, "nonexist/pinch.yaml"},
  };
  for (const Case& c : cases) {
    const CliRun r = run_cli(c.args);
    EXPECT_EQ(r.status, 2) << c.args.back() << ": " << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << r.output;
  }
}

// A merge names the shard's file for a cost no run can have, takes no --shard, and says that
// --out is a folder.
TEST_F(Safety, AMergeNamesTheShardAndTakesNoShardFlag) {
  const std::vector<std::string> tiny = {"--models", KNUCKLE_MODELS, "--world", "quasi_static", "--table1-trials", "1",
                                         "--fig7-trials", "1", "--fig8-trials", "1", "--noise-trials", "0", "--quiet", "--no-plot"};
  auto sweep = [&](std::vector<std::string> args) {
    args.insert(args.begin(), "sweep");
    args.insert(args.end(), tiny.begin(), tiny.end());
    return run_cli(args);
  };
  const std::string s0 = (dir_ / "s0").string(), s1 = (dir_ / "s1").string(), m = (dir_ / "m").string();
  ASSERT_EQ(sweep({"--shard", "0/2", "--out", s0}).status, 0);
  ASSERT_EQ(sweep({"--shard", "1/2", "--out", s1}).status, 0);
  for (const char* shard : {"0/2", "0/1"}) {
    const CliRun r = sweep({"--merge", s0, s1, "--out", m, "--shard", shard});
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--shard: --merge joins shards into one folder"), std::string::npos) << r.output;
  }
  CliRun r;
  r = sweep({"--merge", s0, s1, "--out", s0});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("would overwrite what it reads: a shard folder"), std::string::npos) << r.output;
  r = sweep({"--merge", s0, s1, "--out", m});
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("merged 2 shard folders into the folder " + m + "/"), std::string::npos) << r.output;
  std::string trials = read_file(dir_ / "s0" / "trials.csv");
  const size_t row = trials.find('\n') + 1;
  size_t at = row;
  for (int k = 0; k < 9; ++k) at = trials.find(',', at) + 1;  // the 10th column: cost_positive_work_nmm
  trials.replace(at, trials.find(',', at) - at, "1e308");
  write_file(dir_ / "s0" / "trials.csv", trials);
  r = sweep({"--merge", s0, s1, "--out", (dir_ / "m2").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(s0 + "/trials.csv: line 2, column 'cost_positive_work_nmm'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "m2"));
}

}  // namespace

// Fast start: `knuckle` plans without loading MuJoCo, OSMesa or Mesa (the dynamic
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

// Progress: a line with the count and the time left on a terminal (script(1) gives the
// command one), nothing on a file or a pipe, nothing with --quiet.
TEST_F(Safety, ProgressIsDrawnOnATerminalOnly) {
  // The quasi-static world: the progress line is the same in either, and this one is quick.
  const std::string sweep = std::string(KNUCKLE_CLI) + " sweep --models " + KNUCKLE_MODELS + " --no-plot --jobs 1 " +
                            "--world quasi_static --table1-trials 1 --fig7-trials 1 --fig8-trials 1 --noise-trials 0 --out ";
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
  const CliRun file = run_cli({"sweep", "--models", KNUCKLE_MODELS, "--no-plot", "--jobs", "1", "--world", "quasi_static", "--table1-trials", "1",
                               "--fig7-trials", "1", "--fig8-trials", "1", "--noise-trials", "0", "--out", (dir_ / "c").string()});
  EXPECT_EQ(file.status, 0) << file.output;
  EXPECT_EQ(file.output.find("sweep trials: "), std::string::npos) << file.output;
}
