// The whole ideal-mode servo loop on the standard 4-point task: per
// iteration the host measures through the camera_points plugin, stacks,
// calls the regulator plugin (C = (1/2 L + 1/2 L*)+ [6.86]), computes the
// diagnostics (rank, condition number, [6.66] stability product), logs the
// row in memory and moves the camera by exp(v dt). Reports iterations/s.
// Where ViSP is installed (SERVOSIM_BENCH_VISP), the same task also runs as
// ViSP's tutorial loop in the same run, and the servosim / ViSP ratios are
// printed at the end (bench_ratios.hpp).
#include <benchmark/benchmark.h>

#if SERVOSIM_BENCH_VISP
#include <visp3/core/vpColVector.h>

#include "visp_square_task.hpp"
#endif

#include <string>
#include <vector>

#include "bench_ratios.hpp"
#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace {

using namespace servosim;

void run_loop(benchmark::State& state, const char* scene_file) {
  const scene::Scene scene = scene::load_scene(std::string(SERVOSIM_SOURCE_DIR) + "/scenes/" + scene_file);
  const loader::PluginRegistry registry = host::registry_for(scene);
  long iterations = 0;
  for (auto _ : state) {
    state.PauseTiming();  // set-up (plugin instances, s*, log reservation) is not the loop
    host::Simulation sim(scene, registry);
    state.ResumeTiming();
    while (sim.step()) {
    }
    iterations += static_cast<long>(sim.result().log.num_rows());
  }
  state.counters["iterations/s"] = benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kIsRate);
  state.counters["iterations/run"] = static_cast<double>(iterations) / static_cast<double>(state.iterations());
}

void BM_Loop4PointIbvsMean(benchmark::State& state) { run_loop(state, "square_ibvs_mean.yaml"); }
BENCHMARK(BM_Loop4PointIbvsMean)->Unit(benchmark::kMillisecond);

void BM_Loop4PointIbvsCurrent(benchmark::State& state) { run_loop(state, "square_ibvs_current.yaml"); }
BENCHMARK(BM_Loop4PointIbvsCurrent)->Unit(benchmark::kMillisecond);

#if SERVOSIM_BENCH_VISP
// The same task as ViSP's 4-point tutorial loop (as tests/host/
// visp_parity_test.cpp, which checks that it follows servosim's run
// iteration by iteration), counted as ours: set-up untimed, then every
// iteration up to and including the one that sees |e| < the scene's
// stop.error_norm, at most stop.max_iterations; gain and period from the
// scene too. Per iteration: robot.getPosition, cMo = wMc^-1 wMo, the 4
// points projected (vpPoint::track) into their features, computeControlLaw,
// robot.setVelocity (wMc <- wMc exp(v dt)). Not in it, and in ours: the
// plugin calls through the C ABI and the stacking of s, s*, L, the
// diagnostics (rank and condition number of the law's matrix; with mean,
// the [6.66] stability product), the log row, the stop rules beyond |e|.
void run_visp_loop(benchmark::State& state, const char* scene_file, vpServo::vpServoIteractionMatrixType type) {
  const scene::Scene scene = scene::load_scene(std::string(SERVOSIM_SOURCE_DIR) + "/scenes/" + scene_file);
  const double threshold = scene.stop.error_norm;
  long iterations = 0;
  for (auto _ : state) {
    state.PauseTiming();  // set-up (task, features, s*, simulated camera) is not the loop
    test::VispSquareTask visp(type, scene.timing.control_period);
    visp.task.setLambda(scene.controller.gain.constant);
    state.ResumeTiming();
    for (long k = 0; k < scene.stop.max_iterations; ++k) {
      visp.track();
      const vpColVector v = visp.task.computeControlLaw();
      ++iterations;
      if (visp.task.getError().sumSquare() < threshold * threshold) break;
      visp.robot.setVelocity(vpRobot::CAMERA_FRAME, v);
    }
  }
  state.counters["iterations/s"] = benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kIsRate);
  state.counters["iterations/run"] = static_cast<double>(iterations) / static_cast<double>(state.iterations());
}

void BM_Loop4PointIbvsMean_ViSP(benchmark::State& state) {
  run_visp_loop(state, "square_ibvs_mean.yaml", vpServo::MEAN);
}
BENCHMARK(BM_Loop4PointIbvsMean_ViSP)->Unit(benchmark::kMillisecond);

void BM_Loop4PointIbvsCurrent_ViSP(benchmark::State& state) {
  run_visp_loop(state, "square_ibvs_current.yaml", vpServo::CURRENT);
}
BENCHMARK(BM_Loop4PointIbvsCurrent_ViSP)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

int main(int argc, char** argv) {
  std::vector<servosim::bench::RatioPair> pairs;
#if SERVOSIM_BENCH_VISP
  pairs = {{"ViSP: whole loop, mean", "BM_Loop4PointIbvsMean", "BM_Loop4PointIbvsMean_ViSP",
            "iterations/s"},
           {"ViSP: whole loop, current", "BM_Loop4PointIbvsCurrent", "BM_Loop4PointIbvsCurrent_ViSP",
            "iterations/s"}};
#endif
  return servosim::bench::run_with_ratios(argc, argv, pairs);
}
