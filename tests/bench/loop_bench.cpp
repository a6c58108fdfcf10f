// The whole ideal-mode servo loop on the standard 4-point task: per
// iteration the host measures through the camera_points plugin, stacks,
// calls the regulator plugin (C = (1/2 L + 1/2 L*)+ [6.86]), computes the
// diagnostics (rank, condition number, [6.66] stability product), logs the
// row in memory and moves the camera by exp(v dt). Reports iterations/s.
#include <benchmark/benchmark.h>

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

}  // namespace

BENCHMARK_MAIN();
