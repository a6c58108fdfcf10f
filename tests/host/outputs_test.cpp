// Nothing lost (README "Reliability"): `servosim run` as a child process,
// interrupted by SIGINT / SIGTERM, killed by SIGKILL, run twice into one
// directory, pointed at an unusable --out, writing to a full disk, diverging.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "read_file.hpp"
#include "servosim/output/run_log.hpp"
#include "servosim/output/summary.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("servosim_outputs_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// `servosim <args>` in a child process, its stdout and stderr in `log`.
struct Child {
  Child(const std::vector<std::string>& args, const fs::path& log) {
    std::vector<std::string> all = {SERVOSIM_CLI};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    if (posix_spawn(&pid, SERVOSIM_CLI, &actions, nullptr, argv.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid > 0 && !waited) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  // The wait status.
  int wait() {
    int status = 0;
    ::waitpid(pid, &status, 0);
    waited = true;
    return status;
  }
  pid_t pid = -1;
  bool waited = false;
};

int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status); }

// A scene that runs for a long time: the tracking task without an estimator
// never converges; many iterations.
fs::path long_scene(const fs::path& dir, long iterations = 10000000) {
  const fs::path scene = dir / "long.yaml";
  std::ofstream(scene) << "include: " << kScenes << "square_tracking.yaml\n"
                       << "name: long\n"
                       << "controller:\n  plugin: tracking\n  params: {estimator: none}\n  gain: 0.5\n"
                       << "stop: {error_norm: 1.0e-12, max_iterations: " << iterations << "}\n";
  return scene;
}

// Waits until `file` holds more than `rows` lines (the header included), at most `timeout`.
bool wait_for_rows(const fs::path& file, std::size_t rows, std::chrono::seconds timeout = 60s) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    std::error_code ec;
    if (fs::exists(file, ec)) {
      std::ifstream in(file);
      std::size_t lines = 0;
      std::string line;
      while (std::getline(in, line) && lines <= rows) ++lines;
      if (lines > rows) return true;
    }
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

class Interrupts : public ::testing::TestWithParam<int> {};

// The run stops at an iteration boundary and writes log, summary and plots;
// the exit code is 128 + the signal.
TEST_P(Interrupts, StopTheRunAndWriteEverything) {
  const int signo = GetParam();
  const fs::path dir = fresh_dir("signal" + std::to_string(signo));
  const fs::path out = dir / "out";
  Child run({"run", long_scene(dir).string(), "--out", out.string()}, dir / "stdout.txt");
  ASSERT_GT(run.pid, 0);
  ASSERT_TRUE(wait_for_rows(out / "log.csv", 200)) << servosim::test::read_file(dir / "stdout.txt");
  ::kill(run.pid, signo);
  const int status = run.wait();
  const std::string printed = servosim::test::read_file(dir / "stdout.txt");
  ASSERT_EQ(exit_code(status), 128 + signo) << printed;
  const servosim::output::Summary s = servosim::output::read_summary_json((out / "summary.json").string());
  EXPECT_EQ(s.reason, "interrupted");
  EXPECT_NE(s.message.find("interrupted by signal " + std::to_string(signo)), std::string::npos) << s.message;
  const servosim::output::RunLog log = servosim::output::read_csv((out / "log.csv").string(), {"iteration", "rank"});
  ASSERT_GT(log.num_rows(), 200u);
  EXPECT_EQ(static_cast<long>(log.num_rows()), s.iterations);  // every iteration's row, complete
  EXPECT_EQ(log.at(log.num_rows() - 1, "iteration"), static_cast<double>(s.iterations - 1));
  for (const char* plot : {"velocity.png", "error.png", "image_trajectories.png"})
    EXPECT_TRUE(fs::exists(out / plot)) << plot;
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Signals, Interrupts, ::testing::Values(SIGINT, SIGTERM));

// SIGKILL gives no chance to write anything more: every row written so far is
// readable, and no stale file of an earlier run stands beside them.
TEST(Outputs, AKilledRunLeavesItsRowsAndNothingStale) {
  const fs::path dir = fresh_dir("kill");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  for (const char* stale : {"summary.json", "velocity.png", "log.csv"}) std::ofstream(out / stale) << "stale";
  std::ofstream(out / "notes.txt") << "mine";  // not a run output: kept
  Child run({"run", long_scene(dir).string(), "--out", out.string()}, dir / "stdout.txt");
  ASSERT_TRUE(wait_for_rows(out / "log.csv", 1000));
  std::this_thread::sleep_for(1200ms);  // rows are written at least every second
  ::kill(run.pid, SIGKILL);
  run.wait();
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "velocity.png"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  const servosim::output::RunLog log = servosim::output::read_csv((out / "log.csv").string(), {"iteration", "rank"});
  ASSERT_GT(log.num_rows(), 1000u);
  for (std::size_t i = 0; i < log.num_rows(); ++i)
    ASSERT_EQ(log.at(i, "iteration"), static_cast<double>(i)) << "row " << i;
  fs::remove_all(dir);
}

// A second run into a directory in use refuses at once, and leaves the first alone.
TEST(Outputs, ASecondRunIntoTheSameDirectoryRefuses) {
  const fs::path dir = fresh_dir("twice");
  const fs::path out = dir / "out";
  Child first({"run", long_scene(dir).string(), "--out", out.string()}, dir / "first.txt");
  ASSERT_TRUE(wait_for_rows(out / "log.csv", 10));
  const auto start = std::chrono::steady_clock::now();
  Child second({"run", (kScenes + "square_ibvs_mean.yaml"), "--out", out.string()}, dir / "second.txt");
  const int status = second.wait();
  const std::string printed = servosim::test::read_file(dir / "second.txt");
  EXPECT_EQ(exit_code(status), 2) << printed;
  EXPECT_LT(std::chrono::steady_clock::now() - start, 20s);
  EXPECT_NE(printed.find("another servosim run is writing into it (process " + std::to_string(first.pid) + ")"),
            std::string::npos)
      << printed;
  ::kill(first.pid, SIGINT);
  EXPECT_EQ(exit_code(first.wait()), 130);
  EXPECT_EQ(servosim::output::read_summary_json((out / "summary.json").string()).reason, "interrupted");
  fs::remove_all(dir);
}

int run_to(const std::string& out, std::string& printed, const std::string& scene = kScenes + "square_ibvs_mean.yaml") {
  const fs::path dir = fresh_dir("printed");
  Child run({"run", scene, "--out", out, "--no-plots"}, dir / "stdout.txt");
  const int status = run.wait();
  printed = servosim::test::read_file(dir / "stdout.txt");
  fs::remove_all(dir);
  return exit_code(status);
}

// --out that cannot be used is refused before the run starts, in our words.
TEST(Outputs, UnusableOutputDirectoriesAreRefusedFirst) {
  const fs::path dir = fresh_dir("refused");
  std::ofstream(dir / "a_file") << "x";
  struct Case {
    std::string out, message;
  };
  std::vector<Case> cases = {
      {"", "error: the output directory (--out) is an empty name"},
      {(dir / "a_file").string(), "cannot use the output directory '" + (dir / "a_file").string() +
                                      "': it exists and is not a directory"},
      {(dir / "a_file" / "sub").string(), "cannot create it: Not a directory"},
      {(dir / std::string(300, 'n')).string(), "the name is too long for this file system"},
  };
  if (::geteuid() != 0) {  // root writes anywhere: the permission case needs another user
    fs::create_directories(dir / "locked");
    ::chmod((dir / "locked").c_str(), 0555);
    cases.push_back({(dir / "locked").string(), "cannot write there: Permission denied"});
  } else {
    cases.push_back({"/proc/servosim_out", "cannot create it:"});
  }
  for (const Case& c : cases) {
    std::string printed;
    EXPECT_EQ(run_to(c.out, printed), 2) << c.out << "\n" << printed;
    EXPECT_NE(printed.find(c.message), std::string::npos) << printed;
    EXPECT_EQ(printed.find("servosim: running"), std::string::npos) << "the run started: " << printed;
  }
  ::chmod((dir / "locked").c_str(), 0755);
  fs::remove_all(dir);
}

// A write that fails (a full disk: /dev/full answers ENOSPC) is reported and
// makes the exit code say so; the other outputs are still written.
TEST(Outputs, AFailedWriteIsReportedWithItsOwnExitCode) {
  const fs::path dir = fresh_dir("full");
  const fs::path out = dir / "out";
  fs::create_directories(out);
  fs::create_symlink("/dev/full", out / "log.csv");
  std::string printed;
  EXPECT_EQ(run_to(out.string(), printed), 4) << printed;
  EXPECT_NE(printed.find("error: cannot write '" + (out / "log.csv").string() + "': No space left on device"),
            std::string::npos)
      << printed;
  EXPECT_EQ(servosim::output::read_summary_json((out / "summary.json").string()).reason, "converged");
  fs::remove_all(dir);
}

// A plot that cannot be written is a warning: the verdict stands.
TEST(Outputs, APlotThatCannotBeWrittenIsAWarning) {
  const fs::path dir = fresh_dir("plot");
  const fs::path out = dir / "out";
  fs::create_directories(out / "velocity.png");  // a directory where the plot goes
  const fs::path log = dir / "stdout.txt";
  Child run({"run", kScenes + "square_ibvs_mean.yaml", "--out", out.string()}, log);
  const int status = run.wait();
  const std::string printed = servosim::test::read_file(log);
  EXPECT_EQ(exit_code(status), 0) << printed;
  EXPECT_NE(printed.find("servosim: warning:"), std::string::npos) << printed;
  EXPECT_NE(printed.find("velocity"), std::string::npos) << printed;
  EXPECT_TRUE(fs::exists(out / "error.png"));
  fs::remove_all(dir);
}

// A twist so large that the pose cannot stay finite: 'diverged', exit 1,
// log and summary written.
TEST(Outputs, ADivergingRunStopsWithItsReason) {
  const fs::path dir = fresh_dir("diverged");
  const fs::path scene = dir / "huge.yaml";
  std::ofstream(scene) << "include: " << kScenes << "common/square_world.yaml\nname: huge\n"
                       << "plugin_path: [" << SERVOSIM_TEST_FIXTURE_DIR << "]\n"
                       << "sensors:\n  - {name: p, plugin: camera_points, camera: camera, params: {target: square}}\n"
                       << "controller: {plugin: faulty_controller, params: {fault: huge, after: 3}, gain: 0.5}\n";
  std::string printed;
  const fs::path out = dir / "out";
  EXPECT_EQ(run_to(out.string(), printed, scene.string()), 1) << printed;
  const servosim::output::Summary s = servosim::output::read_summary_json((out / "summary.json").string());
  EXPECT_EQ(s.reason, "diverged") << s.message;
  EXPECT_NE(s.message.find("the task diverged"), std::string::npos) << s.message;
  EXPECT_EQ(s.iterations, 3);
  EXPECT_TRUE(std::isfinite(s.final_translation_error_m));
  EXPECT_EQ(servosim::output::read_csv((out / "log.csv").string()).num_rows(), 4u);
  fs::remove_all(dir);
}

}  // namespace
