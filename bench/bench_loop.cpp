// SPDX-License-Identifier: Apache-2.0
// The ECU's 1 ms step and its worst case.
//  - BM_EcuStepWorstCase: the main scenario (thesis-ch6-observer-dual-mode, 150 s) in closed loop;
//    every 1 ms the ECU's work, a full-order observer update and a dual-mode decision, is timed
//    on its own with steady_clock (about 20 ns of clock overhead included). Counters: mean_ns,
//    p999_ns (99.9th percentile), max_ns over the 150 001 steps; cpu_max_ns, the largest step in
//    the thread's own CPU time (CLOCK_THREAD_CPUTIME_ID: without the time the OS takes the core
//    away, which dominates the wall-clock maximum on a shared machine). Targets: mean < 1 us,
//    worst < 5 us. The first step (lazy symbol binding, cold caches) is reported apart as first_ns.
//    step_worst_ns: over the five identical runs, each step's minimum, then the largest of those.
//  - BM_ClosedLoopSample: one whole simulated sample (sense, observe, decide, actuate, ten plant
//    Euler steps), mean over the 150 s run.
// The machine-independent figure, instructions per ECU step, comes from callgrind on
// bench/ecu_step_count.cpp (docs/performance.md).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <time.h>

#include <chrono>
#include <vector>

#include <optional>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/loop.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {

//! The main job's loop: the full-order observer and the dual-mode controller, nothing recorded.
using MainLoop = sim::Loop<estimation::FullOrderObserver, control::DualModeController>;

double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

void BM_EcuStepWorstCase(benchmark::State& state) {
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml");
  const auto& c = sc.config;
  const long n = std::lround(c.duration / c.sensors.sample_period) + 1;
  std::vector<double> ns(static_cast<std::size_t>(n)), cpu(static_cast<std::size_t>(n));
  // the run is deterministic (same seed): the minimum of each step over the iterations is the
  // step's own time, with the interruptions of a shared machine (random, up to 0.1-0.3 ms
  // here) filtered out; its maximum over the steps is the worst case of the computation
  std::vector<double> step_min(static_cast<std::size_t>(n), 1e300);
  double mean = 0.0, p999 = 0.0, worst = 0.0, cpu_worst = 0.0, cpu_p999 = 0.0, first = 0.0;
  for (auto _ : state) {
    ns.assign(static_cast<std::size_t>(n), 0.0);
    cpu.assign(static_cast<std::size_t>(n), 0.0);
    sim::NoRecorder none;
    MainLoop loop(c, std::get<estimation::FullOrderObserverParams>(c.estimator), std::get<control::DualModeControllerParams>(c.controller),
                  none);
    for (long k = 0; k < n; ++k) {
      const Measurement m = loop.sense();
      const double c0 = thread_cpu_ns();
      const auto t0 = std::chrono::steady_clock::now();
      // the ECU's stages: estimate, decide on it, supervise, move the observer to the next sample
      const ControlInput in = loop.estimate(m);
      ControlDecision d = loop.decide(in);
      loop.supervise(m, in, d);
      loop.observe(m, d);
      const auto t1 = std::chrono::steady_clock::now();
      cpu[static_cast<std::size_t>(k)] = thread_cpu_ns() - c0;
      ns[static_cast<std::size_t>(k)] = std::chrono::duration<double, std::nano>(t1 - t0).count();
      step_min[static_cast<std::size_t>(k)] = std::min(step_min[static_cast<std::size_t>(k)], ns[static_cast<std::size_t>(k)]);
      loop.actuate(d);
      loop.integrate();
    }
    // the first step resolves the libm symbols through the dynamic linker (lazy binding) and
    // fills the caches: reported apart as first_ns, left out of the statistics
    first = ns[0];
    ns.erase(ns.begin());
    cpu.erase(cpu.begin());
    double sum = 0.0;
    for (double v : ns) sum += v;
    mean = sum / static_cast<double>(ns.size());
    std::vector<double> sorted = ns;
    std::sort(sorted.begin(), sorted.end());
    p999 = sorted[static_cast<std::size_t>(0.999 * static_cast<double>(ns.size() - 1))];
    worst = sorted.back();
    std::sort(cpu.begin(), cpu.end());
    cpu_p999 = cpu[static_cast<std::size_t>(0.999 * static_cast<double>(ns.size() - 1))];
    cpu_worst = cpu.back();
  }
  state.counters["mean_ns"] = mean;
  state.counters["p999_ns"] = p999;
  state.counters["max_ns"] = worst;
  state.counters["cpu_p999_ns"] = cpu_p999;
  state.counters["cpu_max_ns"] = cpu_worst;
  state.counters["first_ns"] = first;
  state.counters["step_worst_ns"] = *std::max_element(step_min.begin() + 1, step_min.end());
}
BENCHMARK(BM_EcuStepWorstCase)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_ClosedLoopSample(benchmark::State& state) {
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml");
  const auto& c = sc.config;
  sim::NoRecorder none;
  std::optional<MainLoop> loop;
  auto start = [&] {
    loop.emplace(c, std::get<estimation::FullOrderObserverParams>(c.estimator), std::get<control::DualModeControllerParams>(c.controller),
                 none);
  };
  start();
  for (auto _ : state) {
    if (!loop->step()) {  // the 150 s are over: a new run
      state.PauseTiming();
      start();
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_ClosedLoopSample);

}  // namespace
