// Malformed variants of the shipped scenes (scene_mutator.hpp) through the
// real `servosim check`, each in a child process with a time limit: whatever
// the file holds, the command exits 0, 1 or 2, never by a signal, never
// hangs, prints no library text, and an exit 2 that names a file of the
// variant starts "error: FILE:LINE:COL: ".
//
// SERVOSIM_FUZZ_SEED and SERVOSIM_FUZZ_VARIANTS override the run's seed and
// size; SERVOSIM_FUZZ_KEEP=1 keeps the variants' directory (its path is printed).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fuzz_checks.hpp"
#include "scene_mutator.hpp"

namespace servosim::fuzz {
namespace {

namespace fs = std::filesystem;

constexpr std::chrono::seconds kTimeLimit{10};
constexpr int kParallel = 2;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

std::uint64_t env_number(const char* name, std::uint64_t fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? std::strtoull(value, nullptr, 10) : fallback;
}

struct Outcome {
  bool timed_out = false;
  bool signaled = false;
  int signal = 0;
  int code = -1;
  std::string output;  // stdout and stderr
};

// A running `servosim check SCENE` in `dir`, its output going to `log`.
struct Child {
  pid_t pid = -1;
  std::chrono::steady_clock::time_point started;
  fs::path log;
  std::size_t variant = 0;
};

Child spawn_check(const fs::path& dir, const std::string& scene, const fs::path& log, std::size_t variant) {
  Child c;
  c.log = log;
  c.variant = variant;
  c.started = std::chrono::steady_clock::now();
  c.pid = ::fork();
  if (c.pid == 0) {
    // The child: only async-signal-safe calls until exec.
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int in = ::open("/dev/null", O_RDONLY);
    if (out < 0 || in < 0 || ::chdir(dir.c_str()) != 0) ::_exit(126);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(out, 2);
    if (!kSanitized) {  // a runaway allocation fails instead of swapping (ASan reserves far more)
      struct rlimit limit {};
      limit.rlim_cur = limit.rlim_max = rlim_t{4} << 30;
      ::setrlimit(RLIMIT_AS, &limit);
    }
    const char* argv[] = {"servosim", "check", scene.c_str(), nullptr};
    ::execv(SERVOSIM_CLI, const_cast<char* const*>(argv));
    ::_exit(127);
  }
  return c;
}

// Waits for one of `running` to end (killing any past the time limit).
std::pair<std::size_t, Outcome> wait_any(std::vector<Child>& running) {
  while (true) {
    for (std::size_t i = 0; i < running.size(); ++i) {
      Child& c = running[i];
      int status = 0;
      const pid_t done = ::waitpid(c.pid, &status, WNOHANG);
      Outcome o;
      if (done == 0) {
        if (std::chrono::steady_clock::now() - c.started < kTimeLimit) continue;
        ::kill(c.pid, SIGKILL);
        ::waitpid(c.pid, &status, 0);
        o.timed_out = true;
      } else if (WIFSIGNALED(status)) {
        o.signaled = true;
        o.signal = WTERMSIG(status);
      } else if (WIFEXITED(status)) {
        o.code = WEXITSTATUS(status);
      }
      std::ifstream in(c.log, std::ios::binary);
      std::ostringstream s;
      s << in.rdbuf();
      o.output = s.str();
      const std::size_t variant = c.variant;
      running.erase(running.begin() + static_cast<long>(i));
      return {variant, o};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// Findings outside engine/scene, reported to their owners and not failed on
// here: the output is still checked for signals, hangs, exit codes and
// library text, not for its mark. Each names the module that owns the fix.
struct KnownOutside {
  const char* pattern;  // in the output's first line
  const char* owner;
};
const KnownOutside kKnownOutside[] = {
    // A mesh the loader accepted (a regular file within the size limit) whose
    // contents assimp refuses: the host wraps the world's message with the
    // scene file only, no line (scene::Shape::mesh_mark has it), and passes
    // assimp's own words on ("OBJ-file is too small.").
    {"cannot load mesh '", "engine/host (model.cpp) and engine/world (world_model.cpp)"},
    {"' has no triangles", "engine/host (model.cpp) and engine/world (world_model.cpp)"},
};

const KnownOutside* known_outside(const std::string& output) {
  const std::string line = output.substr(0, output.find('\n'));
  for (const KnownOutside& k : kKnownOutside)
    if (line.find(k.pattern) != std::string::npos) return &k;
  return nullptr;
}

class TempRoot {
 public:
  TempRoot() {
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = fs::temp_directory_path() / ("servosim_fuzz_" + std::to_string(::getpid()) + "_" + std::to_string(stamp));
    fs::create_directories(path_);
  }
  ~TempRoot() {
    if (env_number("SERVOSIM_FUZZ_KEEP", 0) != 0) {
      std::cout << "variants kept in " << path_ << "\n";
      return;
    }
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(SceneFuzz, ServosimCheckExitsCleanlyOnEveryVariant) {
  const std::vector<SeedScene> seeds = load_seed_scenes(SERVOSIM_SOURCE_DIR);
  ASSERT_GE(seeds.size(), 10u);
  const std::uint64_t seed = env_number("SERVOSIM_FUZZ_SEED", 20240611);
  const std::size_t count = env_number("SERVOSIM_FUZZ_VARIANTS", kSanitized ? 100 : 300);
  TempRoot root;

  // The shipped scenes themselves pass, in the variants' tree layout.
  {
    Variant plain = make_variant(seeds, seed, 0);
    plain.files.clear();
    for (const SeedScene& s : seeds) plain.files[s.path] = s.text;
    write_variant(plain, root.path() / "plain");
    for (const SeedScene& s : seeds) {
      if (!s.top_level) continue;
      std::vector<Child> one{spawn_check(root.path() / "plain", s.path, root.path() / "plain.log", 0)};
      const Outcome o = wait_any(one).second;
      EXPECT_EQ(o.code, 0) << s.path << ":\n" << o.output;
    }
  }

  std::vector<Variant> variants;
  variants.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    variants.push_back(make_variant(seeds, seed, i));
    write_variant(variants.back(), root.path() / ("v" + std::to_string(i)));
  }

  std::vector<Child> running;
  std::size_t next = 0, finished = 0;
  int exit_counts[3] = {0, 0, 0};
  int known = 0;
  while (finished < count) {
    while (next < count && running.size() < static_cast<std::size_t>(kParallel)) {
      const fs::path dir = root.path() / ("v" + std::to_string(next));
      running.push_back(spawn_check(dir, variants[next].scene, root.path() / ("v" + std::to_string(next) + ".log"), next));
      ++next;
    }
    const auto [index, o] = wait_any(running);
    ++finished;
    const Variant& v = variants[index];
    SCOPED_TRACE(v.description + "\n--- scene (" + v.scene + "):\n" + excerpt(v.files.at(v.scene)) +
                 "\n--- output:\n" + excerpt(o.output, 2000));
    ASSERT_FALSE(o.timed_out) << "no exit within " << kTimeLimit.count() << " s";
    ASSERT_FALSE(o.signaled) << "killed by signal " << o.signal;
    ASSERT_TRUE(o.code == 0 || o.code == 1 || o.code == 2) << "exit code " << o.code;
    ++exit_counts[o.code];
    const KnownOutside* outside = o.code == 2 ? known_outside(o.output) : nullptr;
    const std::vector<std::string> problems = output_problems(
        o.output, o.code,
        outside != nullptr ? std::vector<std::string>{}
                           : std::vector<std::string>{v.scene, (root.path() / ("v" + std::to_string(index))).string()});
    for (const std::string& p : problems) ADD_FAILURE() << p;
    if (outside != nullptr) {
      ++known;
      std::cout << "known, for " << outside->owner << ": " << excerpt(first_line(o.output), 300) << "\n";
    }
  }
  std::cout << "variants: " << count << ", exit 0: " << exit_counts[0] << ", exit 1: " << exit_counts[1]
            << ", exit 2: " << exit_counts[2] << " (" << known << " known outside engine/scene)\n";
  EXPECT_GT(exit_counts[2], static_cast<int>(count / 2));  // the mutations do break scenes, mostly
}

}  // namespace
}  // namespace servosim::fuzz
