// SPDX-License-Identifier: Apache-2.0
// What a tuning costs beyond its fleet runs, measured in one benchmark run:
//  - BM_TuneThreads: a Nelder-Mead tuning of the PD + PWM baseline's kp on 16 clutches (5 s each,
//    8 candidates and the three fleet runs of the best and the default) with its runs on 1 thread
//    and on 2, alternated; counters speedup = t(1) / t(2) and optimizer_pct (the share of the
//    wall time outside the fleet runs).

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "epclutch/app/tune.hpp"
#include "epclutch/io/tune.hpp"

using namespace epclutch;

namespace {
io::TuneSpec bench_spec() {
  const auto d = std::filesystem::temp_directory_path() / ("epclutch-bench-tune-" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  std::ofstream(d / "fleet.toml") << "base = \"" << EPCLUTCH_SOURCE_DIR << "/scenarios/thesis-ch4-pd-pwm.toml\"\nruns = 16\nseed = 3\n[vary]\n"
                                  << "\"plant.supply_pressure_pa\" = { dist = \"uniform\", low = 7e5, high = 9.5e5 }\n"
                                  << "[[compare]]\nname = \"pd\"\nset = [\"simulation.duration_s=5.0\"]\n";
  return io::read_tune_text("campaign = \"fleet.toml\"\nobjective = \"mean(mean_abs_position_error_m)\"\nbudget = 8\nmethod = \"nelder-mead\"\n"
                            "[parameters]\n\"controller.kp\" = { low = 100.0, high = 20000.0, scale = \"log\" }\n",
                            (d / "tune.toml").string());
}

void BM_TuneThreads(benchmark::State& state) {
  if (!app::tune_method_available("nelder-mead")) {
    state.SkipWithError("this build has no NLopt (libnlopt-cxx-dev)");
    return;
  }
  const io::TuneSpec spec = bench_spec();
  double one = 0.0, two = 0.0, outside = 0.0, wall = 0.0;
  long k = 0;
  for (auto _ : state) {
    auto timed = [&](int jobs) {
      app::TuneOptions o;
      o.jobs = jobs;
      const auto r = app::tune(spec, o);
      outside += r.wall_time - r.evaluation_time;
      wall += r.wall_time;
      return r.wall_time;
    };
    if (k++ % 2 == 0) {
      one += timed(1);
      two += timed(2);
    } else {
      two += timed(2);
      one += timed(1);
    }
  }
  state.counters["speedup"] = one / two;
  state.counters["optimizer_pct"] = 100.0 * outside / wall;
}
BENCHMARK(BM_TuneThreads)->Unit(benchmark::kMillisecond)->MinTime(3.0);
}  // namespace
