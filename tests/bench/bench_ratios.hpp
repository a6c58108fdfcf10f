// The benches' main(): runs the benchmarks as BENCHMARK_MAIN() does, then
// prints one servosim / reference line (the reference: ViSP, raw Bullet, a bare EGL program) per
// pair of benchmarks that both ran, from
// the median of the repetitions (the single run without repetitions). The
// ratio is of CPU time per unit of work (an evaluation; a loop iteration,
// 1 / the iterations/s rate): below 1, servosim is faster. With a
// --benchmark_format other than console the benchmarks run as usual and no
// ratio is printed (it would not be valid JSON or CSV).
#pragma once

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace servosim::bench {

// A pair of benchmarks doing the same work. `rate`: the counter giving units
// of work per second (e.g. "iterations/s"); empty: one unit per benchmark
// iteration, timed by the CPU time.
struct RatioPair {
  std::string what;
  std::string ours;
  std::string reference;  // the same work done by the reference (ViSP, raw Bullet, bare EGL)
  std::string rate;
};

namespace detail {

// Console output as BENCHMARK_MAIN() gives it, each run's seconds per unit
// of work kept by benchmark name.
class CollectingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CollectingReporter(const std::vector<RatioPair>& pairs)
      : benchmark::ConsoleReporter(isatty(STDOUT_FILENO) != 0 ? OO_Color : OO_None), pairs_(pairs) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      if (run.run_type == Run::RT_Aggregate && !median) continue;
      const std::string name = run.run_name.str();
      for (const RatioPair& p : pairs_) {
        if (name != p.ours && name != p.reference) continue;
        double seconds = 0.0;
        if (p.rate.empty()) {
          seconds = run.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
        } else {
          const auto c = run.counters.find(p.rate);
          if (c == run.counters.end() || !(c->second.value > 0.0)) continue;
          seconds = 1.0 / c->second.value;
        }
        (median ? medians_ : single_)[name].push_back(seconds);
      }
    }
    benchmark::ConsoleReporter::ReportRuns(runs);
  }

  void print_ratios() const {
    bool header = false;
    for (const RatioPair& p : pairs_) {
      double ours = 0.0, reference = 0.0;
      if (!seconds_of(p.ours, ours) || !seconds_of(p.reference, reference)) continue;
      if (!header) {
        std::printf("\nservosim / the reference (ViSP, raw Bullet, bare EGL), median time per unit of work "
                    "(CPU time, or 1 / the rate the benchmark counts) "
                    "(below 1: servosim faster):\n");
        header = true;
      }
      std::printf("  %-44s %10s / %-10s = %.3gx\n", p.what.c_str(), format(ours).c_str(), format(reference).c_str(),
                  ours / reference);
    }
    std::fflush(stdout);
  }

 private:
  // The median aggregate if there is one, else the median of the single runs.
  bool seconds_of(const std::string& name, double& seconds) const {
    auto m = medians_.find(name);
    if (m != medians_.end()) {
      seconds = m->second.back();
      return true;
    }
    auto s = single_.find(name);
    if (s == single_.end()) return false;
    std::vector<double> v = s->second;
    std::sort(v.begin(), v.end());
    seconds = v[v.size() / 2];
    return true;
  }

  static std::string format(double seconds) {
    char buf[32];
    if (seconds < 1e-6)
      std::snprintf(buf, sizeof buf, "%.0f ns", seconds * 1e9);
    else if (seconds < 1e-3)
      std::snprintf(buf, sizeof buf, "%.2f us", seconds * 1e6);
    else
      std::snprintf(buf, sizeof buf, "%.2f ms", seconds * 1e3);
    return buf;
  }

  std::vector<RatioPair> pairs_;
  std::map<std::string, std::vector<double>> medians_, single_;
};

}  // namespace detail

inline int run_with_ratios(int argc, char** argv, const std::vector<RatioPair>& pairs) {
  bool console = true;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::string flag = "--benchmark_format=";
    if (arg.compare(0, flag.size(), flag) == 0 && arg.substr(flag.size()) != "console") console = false;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (!console || pairs.empty()) {
    benchmark::RunSpecifiedBenchmarks();
  } else {
    detail::CollectingReporter reporter(pairs);
    benchmark::RunSpecifiedBenchmarks(&reporter);
    reporter.print_ratios();
  }
  benchmark::Shutdown();
  return 0;
}

}  // namespace servosim::bench
