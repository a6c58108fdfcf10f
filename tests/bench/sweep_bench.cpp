// Sweep throughput (README "Performance"): `servosim sweep` on the 4-point
// scene with 1 and 2 workers, and under `mpirun -n 2` (2 ranks of 1 worker),
// each run 5 times, interleaved; prints the median samples per second as the command
// reports it (its samples run and gathered, after the scenes are loaded and
// MPI started) and the wall-clock time of the whole command, then the
// speed-ups over 1 worker. Usage: sweep_bench [samples] (default 2000).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

struct Timing {
  double samples_per_s = 0, wall_s = 0;
};

// Runs `command`, returns the rate it printed ("... samples/s") and its wall time; exits on failure.
Timing run(const std::string& command) {
  const auto start = std::chrono::steady_clock::now();
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  std::size_t n;
  while (pipe != nullptr && (n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pipe != nullptr ? pclose(pipe) : -1;
  Timing t;
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto at = out.find(" samples/s");
  const auto colon = out.rfind(": ", at);
  if (status != 0 || at == std::string::npos || colon == std::string::npos) {
    std::fprintf(stderr, "sweep_bench: '%s' failed:\n%s\n", command.c_str(), out.c_str());
    std::exit(1);
  }
  t.samples_per_s = std::atof(out.c_str() + colon + 2);
  return t;
}

// The median rate and wall time of `runs`.
Timing median(std::vector<Timing> runs) {
  std::sort(runs.begin(), runs.end(), [](const Timing& a, const Timing& b) { return a.samples_per_s < b.samples_per_s; });
  Timing m = runs[runs.size() / 2];
  std::vector<double> walls;
  for (const auto& r : runs) walls.push_back(r.wall_s);
  std::sort(walls.begin(), walls.end());
  m.wall_s = walls[walls.size() / 2];
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  const long samples = argc > 1 ? std::atol(argv[1]) : 2000;
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("servosim_sweep_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path sweep = dir / "bench.yaml";
  // The standard 4-point task (C = (L/2 + L*/2)+), its start moved by a few centimetres at random.
  std::ofstream(sweep) << "name: bench\nseed: 1\nscenes: [" << SERVOSIM_SOURCE_DIR << "/scenes/square_ibvs_mean.yaml]\n"
                       << "samples: " << samples << "\ninitial_pose:\n  axis: random\n  angle_deg: {uniform: [0, 30]}\n"
                       << "  translation: [{uniform: [-0.05, 0.05]}, {uniform: [-0.05, 0.05]}, {uniform: [-0.1, 0]}]\n";
  const std::string cli = SERVOSIM_CLI, base = cli + " sweep " + sweep.string() + " -o " + (dir / "out").string() + " --no-plots";
  std::printf("sweep of %ld samples of square_ibvs_mean (each a whole run, ~600 iterations), medians of 5 interleaved\n", samples);
  // The configurations interleaved, round after round, so that a drift of
  // the machine's speed (other tenants, clocks) acts on all of them alike.
  std::vector<std::string> commands = {base + " -j 1", base + " -j 2"};
#ifdef SERVOSIM_MPIEXEC
  commands.push_back(std::string(SERVOSIM_MPIEXEC) + " -n 2 --oversubscribe --allow-run-as-root " + base + " -j 1");
#endif
  constexpr int kRounds = 5;
  std::vector<std::vector<Timing>> runs(commands.size());
  for (int round = 0; round < kRounds; ++round)
    for (std::size_t c = 0; c < commands.size(); ++c) runs[c].push_back(run(commands[c]));
  const Timing one = median(runs[0]), two = median(runs[1]);
  std::printf("  1 worker:    %8.1f samples/s  (whole command %.2f s)\n", one.samples_per_s, one.wall_s);
  std::printf("  2 workers:   %8.1f samples/s  (whole command %.2f s)  speed-up %.2fx (wall %.2fx)\n", two.samples_per_s,
              two.wall_s, two.samples_per_s / one.samples_per_s, one.wall_s / two.wall_s);
#ifdef SERVOSIM_MPIEXEC
  const Timing mpi = median(runs[2]);
  std::printf("  mpirun -n 2: %8.1f samples/s  (whole command %.2f s)  speed-up %.2fx (wall %.2fx)\n", mpi.samples_per_s,
              mpi.wall_s, mpi.samples_per_s / one.samples_per_s, one.wall_s / mpi.wall_s);
#else
  std::printf("  mpirun -n 2: not measured (MPI was not found when this was built)\n");
#endif
  fs::remove_all(dir);
  return 0;
}
