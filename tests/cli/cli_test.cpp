// The `lgl` program's own behaviour: outputs of run/demo checked before and written whole after the episode,
// the options each agent reads, decimal command-line numbers, help texts and --version.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "../common/files.hpp"
#include "lgl/util/command.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/version.hpp"
#include "lgl/viz/video.hpp"

namespace fs = std::filesystem;

namespace {

struct CliResult {
  int status = 0;
  std::string out;  // standard output and error
};

CliResult lgl_cli(const std::string& args) {
  const lgl::CommandResult c = lgl::run_command(std::string(LGL_CLI) + " " + args + " 2>&1");
  return {c.status, c.out};
}

fs::path fresh_dir(const std::string& name) { return lgl::test::fresh_dir("lgl_cli_", name); }
using lgl::test::slurp;

long entries(const fs::path& d) { return std::distance(fs::directory_iterator(d), fs::directory_iterator()); }

// A folder in which no file can be created, or "" if this process can create files everywhere it tries: a
// read-only folder for a normal user; for root (who passes every permission check) sysfs, which takes no new files.
std::string unwritable_folder() {
  if (::geteuid() != 0) {
    const fs::path d = fresh_dir("read_only");
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
    return d.string();
  }
  const std::string sys = "/sys/kernel";
  const std::string probe = sys + "/lgl_probe";
  std::ofstream f(probe);
  if (!fs::is_directory(sys) || f.good()) return "";
  return sys;
}

const std::string kInit = std::string(LGL_SHARED_DIR) + "/data/highway_env/seed_3.init.json";

}  // namespace

// Every output of `lgl run --out` is checked before the episode runs, the PNG frames too (their names are known
// in advance); before, a frame that could not be written failed the run after the episode, with demo.gif
// already in place and no trace.
TEST(RunCli, EveryOutputIsCheckedBeforeTheEpisode) {
  const fs::path d = fresh_dir("frame_dir");
  fs::create_directories(d / "frame_0750.png");
  const CliResult r = lgl_cli("run --agent idm-mobil --seed 1 --out " + d.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("frame_0750.png: cannot write: is a directory"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("mean speed"), std::string::npos) << r.out;  // no episode ran
  EXPECT_EQ(entries(d), 1) << "something was written beside the frame folder";
  // With the way free, every file is written and nothing else is left (no temporaries).
  fs::remove(d / "frame_0750.png");
  const CliResult ok = lgl_cli("run --agent idm-mobil --seed 1 --out " + d.string());
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_TRUE(fs::is_regular_file(d / "trace.csv"));
  for (const char* frame : {"frame_0150.png", "frame_0300.png", "frame_0450.png", "frame_0600.png", "frame_0750.png"})
    EXPECT_TRUE(fs::is_regular_file(d / frame)) << frame;
  EXPECT_EQ(entries(d), 6 + (fs::exists(d / "demo.gif") ? 1 : 0));
}

// A folder where no file can be made is bad input found before the run (exit 2), also for the GIF's writer;
// it was an "internal error" (exit 1) of ffmpeg after the episode, or a failure of `lgl sim` after the simulation.
TEST(RunCli, AnUnwritableFolderIsAnInputErrorBeforeTheRun) {
  const std::string ro = unwritable_folder();
  if (ro.empty()) GTEST_SKIP() << "no folder here refuses new files";
  const CliResult run = lgl_cli("run --agent idm-mobil --out " + ro);
  EXPECT_EQ(run.status, 2) << run.out;
  EXPECT_NE(run.out.find("cannot write"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("mean speed"), std::string::npos) << run.out;
  const CliResult sim = lgl_cli("sim --seed 1 --trace " + ro + "/x.csv");
  EXPECT_EQ(sim.status, 2) << sim.out;
  EXPECT_NE(sim.out.find(ro + "/x.csv: cannot write"), std::string::npos) << sim.out;
  EXPECT_EQ(sim.out.find("\"frames\""), std::string::npos) << sim.out;  // no metrics: nothing ran
  if (lgl::viz::ffmpeg_available()) {
    try {
      lgl::viz::VideoWriter gif(ro + "/demo.gif", 8, 8, 5.0, lgl::viz::VideoFormat::kGif);
      ADD_FAILURE() << "a GIF writer started in " << ro;
    } catch (const lgl::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("demo.gif: cannot write"), std::string::npos) << e.what();
    }
  }
}

// Runs `lgl run --agent lgl --out <out>` and sends it Ctrl-C once the episode is under way: the GIF's temporary
// appears after the run has taken over Ctrl-C (its handler comes before the folders), and the episode takes
// seconds more. Returns what the shell printed, "rc=<exit status>".
std::string interrupted_run(const fs::path& out) {
  std::string script = "(";
  script += LGL_CLI;
  script += " run --agent lgl --seed 2 --out " + out.string() + " > /dev/null 2>&1 & p=$!; ";
  script += "for i in $(seq 1 1000); do ls " + out.string() + "/demo.gif.part.* > /dev/null 2>&1 && break; sleep 0.01; ";
  script += "done; kill -INT $p; wait $p; echo \"rc=$?\")";
  return lgl::run_command(script).out;
}

// A full disk is the machine's failure: exit 1 with an error naming the file, not an "internal error" (and not
// the exit 2 of bad input).
TEST(SimCli, AFullDiskIsAnErrorNotAnInternalOne) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const CliResult r = lgl_cli("sim --seed 1 --controller idm --trace /dev/full");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("lgl: error: /dev/full: cannot write: No space left on device"), std::string::npos) << r.out;
}

// Ctrl-C during `lgl sim --trace`: exit 130, no trace and no temporary left (the trace is streamed to its
// temporary, which a process ended by the signal left behind: 50 MB).
TEST(SimCli, AnInterruptedSimLeavesNoTrace) {
  const fs::path d = fresh_dir("sim_interrupt");
  const std::string yaml = (d / "long.yaml").string();
  std::ofstream(yaml) << "vehicles_count: 100\nduration: 3000\ntraffic: nde\n";
  const std::string trace = (d / "t.csv").string();
  std::string script = "(";
  script += LGL_CLI;
  script += " sim --config " + yaml + " --controller idm --trace " + trace + " > /dev/null 2>&1 & p=$!; ";
  script += "for i in $(seq 1 1000); do ls " + trace + ".tmp.* > /dev/null 2>&1 && break; sleep 0.01; done; ";
  script += "kill -INT $p; wait $p; echo \"rc=$?\")";
  const std::string rc = lgl::run_command(script).out;
  EXPECT_NE(rc.find("rc=130"), std::string::npos) << rc;
  EXPECT_FALSE(fs::exists(trace));
  EXPECT_EQ(entries(d), 1) << "only long.yaml";
}

// Ctrl-C during `lgl run --out A/B`: exit 130 and nothing written; the folders the run created are removed
// again (they stayed, empty), a folder that was there before is kept.
TEST(RunCli, AnInterruptedRunLeavesNoFolderItCreated) {
  if (!lgl::viz::ffmpeg_available()) GTEST_SKIP() << "no ffmpeg: no GIF temporary to wait for";
  const fs::path d = fresh_dir("interrupt");
  const std::string rc = interrupted_run(d / "new" / "sub");
  EXPECT_NE(rc.find("rc=130"), std::string::npos) << rc;
  EXPECT_FALSE(fs::exists(d / "new")) << "the folders created for --out stayed";
  EXPECT_EQ(entries(d), 0);
  // An existing --out folder stays, and so does what it held.
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "keep.txt") << "x";
  const std::string rc2 = interrupted_run(d / "mine");
  EXPECT_NE(rc2.find("rc=130"), std::string::npos) << rc2;
  EXPECT_EQ(entries(d / "mine"), 1);
  EXPECT_TRUE(fs::exists(d / "mine" / "keep.txt"));
}

// A stand-in for ffmpeg in `<dir>/bin`, to be first on PATH: it reads the frames to their end (lgl closes the
// pipe in VideoWriter::finish(), after the episode) and then runs `then`. Returns `<dir>/bin`.
fs::path fake_ffmpeg(const fs::path& dir, const std::string& then) {
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  std::ofstream(bin / "ffmpeg") << "#!/bin/sh\ncat > /dev/null\n" << then << "\n";
  fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
  return bin;
}

// `lgl <args>` with `bin` first on PATH and its own pid in LGL_TEST_PID (exec keeps the shell's pid), so that a
// fake ffmpeg can signal it as a terminal's Ctrl-C (the whole group) or a job scheduler's SIGTERM does.
CliResult lgl_with_path(const fs::path& bin, const std::string& args) {
  const lgl::CommandResult c = lgl::run_command("export LGL_TEST_PID=$$ PATH=" + bin.string() + ":\"$PATH\"; exec " +
                                                std::string(LGL_CLI) + " " + args + " 2>&1");
  return {c.status, c.out};
}

// ffmpeg failing to write the GIF (a full disk) is the machine's failure: exit 1 with an error naming the GIF,
// not an "internal error"; nothing is written, and the folders the run created are removed.
TEST(RunCli, AFailedGifWriteIsAnErrorNotAnInternalOne) {
  const fs::path d = fresh_dir("gif_full");
  const fs::path bin = fake_ffmpeg(d, "echo 'fake ffmpeg: No space left on device' >&2; exit 1");
  const fs::path out = d / "new" / "sub";
  const CliResult r = lgl_with_path(bin, "run --agent idm-mobil --seed 1 --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("lgl: error: " + (out / "demo.gif").string() + ": cannot write: ffmpeg failed (exit status 1)"),
            std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "new")) << "files or folders of a failed run stayed";
}

// Ctrl-C or SIGTERM while the GIF is encoded (about half of a run's time): exit 130 "interrupted; nothing written",
// no file and no created folder left. Ctrl-C reaches ffmpeg too, which dies (it was an "internal error": ffmpeg
// failed); a SIGTERM to lgl alone lets ffmpeg finish (the run went on and wrote every file, exit 0); and an ffmpeg
// still encoding when the signal comes is killed, not waited for (review 33, D4: the stand-in's minute was waited).
TEST(RunCli, AnInterruptWhileTheGifIsEncodedWritesNothing) {
  const fs::path d = fresh_dir("gif_interrupt");
  for (const char* then : {"kill -INT \"$LGL_TEST_PID\"; exit 255", "kill -TERM \"$LGL_TEST_PID\"; exit 0",
                           "kill -INT \"$LGL_TEST_PID\"; exec sleep 60"}) {
    const fs::path bin = fake_ffmpeg(d, then);  // rewrites the script
    for (const char* command : {"run --agent idm-mobil --seed 1", "demo --horizon 1"}) {
      const fs::path out = d / "new" / "sub";
      const auto start = std::chrono::steady_clock::now();
      const CliResult r = lgl_with_path(bin, std::string(command) + " --out " + out.string());
      // a bound for a hang, not a speed target: the run itself takes seconds, the stand-in a minute
      EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 45.0) << then;
      EXPECT_EQ(r.status, 130) << then << ", " << command << ": " << r.out;
      EXPECT_NE(r.out.find("lgl: interrupted; nothing written"), std::string::npos) << then << ": " << r.out;
      EXPECT_EQ(r.out.find("lgl: error"), std::string::npos) << then << ": " << r.out;
      EXPECT_EQ(r.out.find("internal error"), std::string::npos) << then << ": " << r.out;
      EXPECT_FALSE(fs::exists(d / "new")) << then << ", " << command << ": files or folders stayed";
    }
  }
  // An existing --out folder keeps exactly what it held (an earlier run's GIF is not replaced); the stand-in of
  // the loop's last pass (SIGTERM to lgl alone) is still in d/bin.
  const fs::path bin = d / "bin";
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "demo.gif") << "old";
  const CliResult r = lgl_with_path(bin, "run --agent idm-mobil --seed 1 --out " + (d / "mine").string());
  EXPECT_EQ(r.status, 130) << r.out;
  EXPECT_EQ(entries(d / "mine"), 1);
  EXPECT_EQ(slurp(d / "mine" / "demo.gif"), "old");
}

// `--no-timing` leaves out the wall-clock column, and then two runs of one episode write the same trace byte
// for byte; its numbers read back exactly (they were printed with 6 digits: 0.0666667 s, 0.01 m at 2 km).
TEST(RunCli, TracesOfTwoRunsWithoutTimingAreIdentical) {
  const fs::path d = fresh_dir("no_timing");
  for (const char* sub : {"a", "b"}) {
    const CliResult r = lgl_cli("run --agent lgl --seed 3 --no-timing --out " + (d / sub).string());
    ASSERT_EQ(r.status, 0) << r.out;
  }
  const std::string a = slurp(d / "a" / "trace.csv");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, slurp(d / "b" / "trace.csv"));
  const std::string header = a.substr(0, a.find('\n'));
  EXPECT_EQ(header.find("cycle_ms"), std::string::npos) << header;
  const std::string first = a.substr(header.size() + 1, a.find('\n', header.size() + 1) - header.size() - 1);
  EXPECT_EQ(first.rfind("1,0.06666666666666667,", 0), 0u) << first;  // frame 1 at t = 1/15 s
  const CliResult timed = lgl_cli("run --agent idm-mobil --seed 3 --out " + (d / "c").string());
  ASSERT_EQ(timed.status, 0) << timed.out;
  const std::string c = slurp(d / "c" / "trace.csv");
  EXPECT_NE(c.substr(0, c.find('\n')).find(",cycle_ms"), std::string::npos);
}

// The LGL-only options mean nothing to the other agents: refused, as for dqn (they were silently ignored).
TEST(RunCli, OtherAgentsRefuseTheLglOptions) {
  for (const char* agent : {"idm-mobil", "lattice"})
    for (const char* opt : {"--horizon 12", "--time-budget 3", "--w3 5", "--lane-scope nearby", "--no-commit", "--no-hold", "--rescue"}) {
      const CliResult r = lgl_cli(std::string("run --agent ") + agent + " " + opt);
      EXPECT_EQ(r.status, 2) << agent << " " << opt << ": " << r.out;
      const std::string option = std::string(opt).substr(0, std::string(opt).find(' '));
      EXPECT_NE(r.out.find(option + ": only for --agent lgl, not " + agent), std::string::npos) << r.out;
    }
}

// --rescue reaches the agent: seed 154 at density 2.0 has cycles planned in a goal-free next snapshot with it and
// none by default (LaneChange.AnEgoWhoseGoalCandidatesAllFailChangesLane has the behaviour).
TEST(RunCli, RescueReachesTheAgent) {
  const CliResult with = lgl_cli("run --agent lgl --density 2.0 --seed 154 --rescue");
  ASSERT_EQ(with.status, 0) << with.out;
  EXPECT_NE(with.out.find("cycles planned in a goal-free next snapshot"), std::string::npos) << with.out;
  const CliResult without = lgl_cli("run --agent lgl --density 2.0 --seed 154");
  ASSERT_EQ(without.status, 0) << without.out;
  EXPECT_EQ(without.out.find("goal-free"), std::string::npos) << without.out;
}

// The summary compares with the paper's Table I row of the agent and density run, or with none: it quoted
// LGL+Lattice at high density for every run.
TEST(RunCli, TheSummaryQuotesThePaperForTheAgentAndDensityRun) {
  const CliResult low = lgl_cli("run --agent idm-mobil --density 0.5 --seed 1");
  ASSERT_EQ(low.status, 0) << low.out;
  EXPECT_NE(low.out.find("(paper IDM+MOBIL, low density: 25.80)"), std::string::npos) << low.out;
  EXPECT_NE(low.out.find("(paper: 16.15)"), std::string::npos) << low.out;
  EXPECT_EQ(low.out.find("LGL+Lattice"), std::string::npos) << low.out;
  const CliResult other = lgl_cli("run --agent idm-mobil --density 0.7 --seed 1");
  ASSERT_EQ(other.status, 0) << other.out;
  EXPECT_EQ(other.out.find("paper"), std::string::npos) << other.out;  // the paper has no such row
}

// --ego-action's numbers are decimal, as every number on the command line (stod took hex floats and blanks).
TEST(SimCli, EgoActionTakesDecimalNumbersOnly) {
  for (const char* bad : {"0x1p-1,0", "' 1,0'", "'1, 0'", "inf,0", "1,nan", "1,", "1"}) {
    const CliResult r = lgl_cli("sim --init " + kInit + " --steps 2 --ego-action " + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("--ego-action: expected"), std::string::npos) << bad << ": " << r.out;
  }
  for (const char* good : {"1,0", "-0.5,1e-3", "+2.,.1"}) {
    const CliResult r = lgl_cli("sim --init " + kInit + " --steps 2 --ego-action " + good);
    EXPECT_EQ(r.status, 0) << good << ": " << r.out;
  }
}

// A dangling symbolic link as the trace: its target is written (relative to the link's folder) and the link
// stays; it was replaced by a regular file. A target whose folder is missing is bad input.
TEST(SimCli, ADanglingLinkGetsItsTargetWritten) {
  const fs::path d = fresh_dir("dangling");
  fs::create_directories(d / "tgt");
  fs::create_symlink("tgt/new.csv", d / "link.csv");
  const CliResult r = lgl_cli("sim --init " + kInit + " --steps 1 --trace " + (d / "link.csv").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::is_symlink(d / "link.csv"));
  EXPECT_EQ(slurp(d / "tgt" / "new.csv").rfind("frame,id,", 0), 0u);
  fs::create_symlink("missing/new.csv", d / "nowhere.csv");
  const CliResult bad = lgl_cli("sim --init " + kInit + " --steps 1 --trace " + (d / "nowhere.csv").string());
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("does not exist"), std::string::npos) << bad.out;
  EXPECT_TRUE(fs::is_symlink(d / "nowhere.csv"));
}

// A sim config with a second YAML document is refused (the first one ran, the second was dropped).
TEST(SimCli, AConfigOfTwoDocumentsIsRefused) {
  const fs::path d = fresh_dir("two_docs");
  std::ofstream(d / "two.yaml") << "lanes: 4\n---\nlanes: 3\n";
  const CliResult r = lgl_cli("sim --config " + (d / "two.yaml").string() + " --steps 1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find((d / "two.yaml").string() + ":2:1: a second YAML document"), std::string::npos) << r.out;
}

// `lgl sim --help` shows the defaults and does not present config/sim.yaml as one (--calibrate without
// --config runs NDE traffic for 60 s, with config/sim.yaml IDM traffic for 40 s).
TEST(SimCli, HelpShowsTheDefaults) {
  const CliResult r = lgl_cli("sim --help");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto line_of = [&](const std::string& option) {
    const std::size_t at = r.out.find(option);
    return at == std::string::npos ? std::string() : r.out.substr(at, r.out.find('\n', at) - at);
  };
  EXPECT_NE(line_of("--episodes").find("=20"), std::string::npos) << r.out;
  EXPECT_NE(line_of("--controller").find("=idle"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("(config/sim.yaml)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("NDE traffic, 60 s"), std::string::npos) << r.out;
}

// `lgl --version`: the project version and the commit the build was configured at.
TEST(Cli, VersionNamesTheBuild) {
  const CliResult r = lgl_cli("--version");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out, "lgl " + lgl::version_text() + "\n");
  const std::string v = lgl::version_text();
  EXPECT_TRUE(!v.empty() && v[0] >= '0' && v[0] <= '9') << v;  // CMake's project(VERSION), not "unknown"
  // the commit of the source tree the binary was built from (built after the last commit: run after a build)
  const std::string src = std::string(LGL_DATA_DIR) + "/..";
  const lgl::CommandResult top = lgl::run_command("git -C '" + src + "' rev-parse --show-toplevel 2>/dev/null");
  std::error_code ec;
  const bool own_checkout = top.status == 0 && fs::equivalent(fs::path(top.out.substr(0, top.out.find('\n'))), src, ec);
  const lgl::CommandResult git = lgl::run_command("git -C '" + src + "' rev-parse --short=12 HEAD 2>/dev/null");
  const std::string head = git.out.substr(0, git.out.find('\n'));
  if (own_checkout && git.status == 0 && head.size() == 12)
    EXPECT_NE(v.find(" (commit " + head), std::string::npos) << v << " against HEAD " << head;
  else
    EXPECT_NE(v.find(" (commit unknown)"), std::string::npos) << v;
}

// An input is read up to 64 MiB (lgl::kMaxInputBytes): /dev/zero as a file or as standard input is an input
// error naming it, exit 2; it ended in std::bad_alloc ("internal error", exit 1) or in the machine's memory.
TEST(Cli, AnInputLargerThanTheLimitIsAnInputErrorNamingIt) {
  const std::string limit = ": cannot read: larger than 64 MiB, the limit of an input";
  for (const auto& [args, name] : {std::pair<std::string, std::string>{"reason /dev/zero", "/dev/zero"},
                                   {"reason - < /dev/zero", "<stdin>"},
                                   {"formula check - < /dev/zero", "<stdin>"},
                                   {"experiment table1 --config /dev/zero", "/dev/zero"},
                                   {"sim --config /dev/zero --steps 1", "/dev/zero"}}) {
    // at most 4 GB of address space: without the limit the machine, not the test, would fail
    const lgl::CommandResult c = lgl::run_command("ulimit -v 4000000; " + std::string(LGL_CLI) + " " + args + " 2>&1");
    EXPECT_EQ(c.status, 2) << args << ": " << c.out;
    EXPECT_NE(c.out.find("lgl: error: " + name + limit), std::string::npos) << args << ": " << c.out;
  }
}

// `sim --calibrate --episodes` has an upper bound like every count (2147483647 was accepted, and its headway
// samples grow by ~0.4 MB per episode).
TEST(SimCli, CalibrationEpisodesAreBounded) {
  for (const char* n : {"0", "1001", "2147483647"}) {
    const CliResult r = lgl_cli(std::string("sim --calibrate --episodes ") + n);
    EXPECT_EQ(r.status, 2) << n << ": " << r.out;
    EXPECT_NE(r.out.find(std::string("lgl: error: --episodes: must be in 1..1000, got ") + n), std::string::npos)
        << n << ": " << r.out;
  }
}
