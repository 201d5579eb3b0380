// SPDX-License-Identifier: Apache-2.0
// What a campaign costs beyond its runs, measured side by side in one benchmark run:
//  - BM_ThesisClosedLoop/{trace,metrics_only,nothing}: the thesis design (full-order observer,
//    dual-mode controller, 6.1.1 plant) for 10 s; counter rtf (simulated s per wall s, one core).
//  - BM_CampaignOverhead/{noise,plant}: one campaign task of that 10 s run (sampling, reading
//    its scenario, the plant probe, the run metrics only, the metrics and the floor) against the
//    same run through sim::simulate alone, alternated in the loop (which goes first alternates
//    too): counter overhead_pct from the medians. "noise"
//    varies only the sensor noise (the floor found in the cache), "plant" the load weights (a
//    floor per clutch, shared by the configurations of a run).
//  - BM_CampaignThreads: 2 x 24 tasks on 1 thread and on 2; counter speedup = t(1) / t(2).
//  - BM_CampaignScaling/runs/duration/jobs: a campaign of the thesis design over the load weights
//    (a floor per clutch) with that many clutches, run length [s] and threads, a fresh runner
//    each time; counters runs_per_s and rtf (simulated seconds of all runs per wall second).
//  - BM_BatchedRuns: batched rollouts against scalar runs (below).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>
#include <string>

#include "epclutch/app/campaign.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/sim/batch.hpp"
#include "epclutch/sim/loop.hpp"

using namespace epclutch;

namespace {
const std::string kSrc = EPCLUTCH_SOURCE_DIR;
const std::string kFile = kSrc + "/scenarios/campaigns/bench.toml";

std::string campaign_text(const std::string& vary, long runs, double duration = 10.0) {
  return "base = \"../thesis-ch6-observer-dual-mode.toml\"\nruns = " + std::to_string(runs) + "\n[vary]\n" + vary +
         "[[compare]]\nname = \"thesis\"\nset = [\"simulation.duration_s=" + std::to_string(duration) +
         "\", \"controller.epsilon=1.2250641504019348e-06\"]\n";
}
const char* kNoise = "\"sensors.position_noise_std_m\" = { dist = \"uniform\", low = 0.9e-4, high = 1.1e-4 }\n";
const char* kPlant = "\"plant.theta\" = { dist = \"uniform\", low = [2.4, 5.0], high = [4.0, 7.5] }\n";

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_ThesisClosedLoop(benchmark::State& state) {
  const auto s = app::load_scenario(kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml", {"simulation.duration_s=10.0"});
  const auto mode = state.range(0);
  double wall = 0.0;
  for (auto _ : state) {
    if (mode == 2) {
      // nothing recorded: the loop alone
      const auto t0 = std::chrono::steady_clock::now();
      sim::NoRecorder none;
      sim::Loop<estimation::FullOrderObserver, control::DualModeController> loop(
          s.config, std::get<estimation::FullOrderObserverParams>(s.config.estimator),
          std::get<control::DualModeControllerParams>(s.config.controller), none);
      while (loop.step()) {
      }
      benchmark::DoNotOptimize(loop);
      wall += seconds_since(t0);
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      auto r = sim::simulate(s.config, {}, mode == 0 ? sim::Recording::Trace : sim::Recording::MetricsOnly);
      benchmark::DoNotOptimize(r);
      wall += seconds_since(t0);
    }
  }
  state.counters["rtf"] = 10.0 * static_cast<double>(state.iterations()) / wall;
}
BENCHMARK(BM_ThesisClosedLoop)->ArgName("trace_metrics_nothing")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_CampaignOverhead(benchmark::State& state) {
  const app::CampaignRunner r(io::read_campaign_text(campaign_text(state.range(0) == 0 ? kNoise : kPlant, 1000), kFile));
  std::vector<double> bare, task;
  long t = 0;
  for (auto _ : state) {
    // the same run as the task, already read and completed: only the loop. Which goes first
    // alternates: the second of two runs in a row is a few % slower here (caches, clock)
    const io::Scenario s = r.scenario(t);
    auto loop_only = [&] {
      const auto t0 = std::chrono::steady_clock::now();
      auto res = sim::simulate(s.config, {}, sim::Recording::MetricsOnly);
      benchmark::DoNotOptimize(res);
      bare.push_back(seconds_since(t0));
    };
    auto whole_task = [&] {
      const auto t0 = std::chrono::steady_clock::now();
      auto row = r.run(t);
      benchmark::DoNotOptimize(row);
      task.push_back(seconds_since(t0));
    };
    if (t % 2 == 0) {
      loop_only();
      whole_task();
    } else {
      whole_task();
      loop_only();
    }
    t = (t + 1) % r.tasks();
  }
  // medians: a shared machine's interruptions (a few % of a 10 ms run) would swamp the difference
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  state.counters["overhead_pct"] = 100.0 * (median(task) / median(bare) - 1.0);
  state.counters["task_ms"] = 1e3 * median(task);
  state.counters["loop_ms"] = 1e3 * median(bare);
}
BENCHMARK(BM_CampaignOverhead)->ArgName("noise0_plant1")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_CampaignThreads(benchmark::State& state) {
  const io::Campaign c = io::read_campaign_text(campaign_text(kPlant, 48), kFile);
  double one = 0.0, two = 0.0;
  long k = 0;
  for (auto _ : state) {
    // fresh runners: neither finds the other's floors in its cache; which goes first alternates
    const app::CampaignRunner r1(c), r2(c);
    auto timed = [](const app::CampaignRunner& r, int jobs) {
      app::CampaignRunOptions o;
      o.jobs = jobs;
      const auto t0 = std::chrono::steady_clock::now();
      auto rows = app::run_campaign(r, {}, o);
      benchmark::DoNotOptimize(rows);
      return seconds_since(t0);
    };
    if (k++ % 2 == 0) {
      one += timed(r1, 1);
      two += timed(r2, 2);
    } else {
      two += timed(r2, 2);
      one += timed(r1, 1);
    }
  }
  state.counters["speedup"] = one / two;
  state.counters["runs_per_s_1"] = 48.0 * static_cast<double>(state.iterations()) / one;
  state.counters["runs_per_s_2"] = 48.0 * static_cast<double>(state.iterations()) / two;
}
BENCHMARK(BM_CampaignThreads)->Unit(benchmark::kMillisecond)->MinTime(5.0);

void BM_CampaignScaling(benchmark::State& state) {
  const long runs = state.range(0);
  const auto duration = static_cast<double>(state.range(1));
  const int jobs = static_cast<int>(state.range(2));
  const io::Campaign c = io::read_campaign_text(campaign_text(kPlant, runs, duration), kFile);
  double wall = 0.0;
  for (auto _ : state) {
    const app::CampaignRunner r(c);
    app::CampaignRunOptions o;
    o.jobs = jobs;
    const auto t0 = std::chrono::steady_clock::now();
    auto rows = app::run_campaign(r, {}, o);
    benchmark::DoNotOptimize(rows);
    wall += seconds_since(t0);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["runs_per_s"] = static_cast<double>(runs) * n / wall;
  state.counters["rtf"] = static_cast<double>(runs) * duration * n / wall;
}
BENCHMARK(BM_CampaignScaling)
    ->ArgNames({"runs", "duration_s", "jobs"})
    ->ArgsProduct({{8, 32}, {2, 10}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

// Batched rollouts against scalar runs on the example fleet (scenarios/campaigns/worn-cold-low-supply.toml):
// 8 clutches of one configuration, 5 s each, through sim::simulate one by one and through
// sim::simulate_batch as one batch, metrics only, alternated in the loop; counter speedup =
// t(scalar) / t(batched) (runs per second per core, batched against scalar). Configuration 0 is
// the thesis design (dual-mode with the full-order observer), 3 the recommended design.
void BM_BatchedRuns(benchmark::State& state) {
  const io::Campaign c = io::read_campaign(kSrc + "/scenarios/campaigns/worn-cold-low-supply.toml");
  const app::CampaignRunner runner(c, false);
  const auto config = state.range(0);
  const auto nc = static_cast<long>(c.configurations.size());
  std::vector<sim::SimulationConfig> cs;
  for (long run = 0; run < sim::BatchPlant::kMaxLanes; ++run) {
    io::Scenario s = runner.scenario(run * nc + config);
    s.config.duration = 5.0;
    cs.push_back(s.config);
  }
  double scalar = 0.0, batched = 0.0;
  long k = 0;
  auto one_by_one = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& x : cs) benchmark::DoNotOptimize(sim::simulate(x, {}, sim::Recording::MetricsOnly));
    scalar += seconds_since(t0);
  };
  auto together = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(sim::simulate_batch(cs, sim::Recording::MetricsOnly));
    batched += seconds_since(t0);
  };
  for (auto _ : state) {
    if (k++ % 2 == 0) {
      one_by_one();
      together();
    } else {
      together();
      one_by_one();
    }
  }
  state.counters["speedup"] = scalar / batched;
  state.counters["runs_per_s_scalar"] = static_cast<double>(cs.size() * state.iterations()) / scalar;
  state.counters["runs_per_s_batched"] = static_cast<double>(cs.size() * state.iterations()) / batched;
  state.counters["simd_width"] = sim::BatchPlant::simd_width();
}
BENCHMARK(BM_BatchedRuns)->ArgName("config(0=thesis,3=recommended)")->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond)->MinTime(4.0);

// A campaign through run_campaign, batch 8 against batch 1 (CampaignRunOptions::batch): the
// example fleet (worn-cold-low-supply.toml), 16 clutches x its configurations, 5 s each, one
// thread, alternated in the loop; speedup = t(batch 1) / t(batch 8), what `--batch 8` buys a
// campaign or a tuning on this machine.
void BM_CampaignBatch(benchmark::State& state) {
  const io::Campaign c = io::read_campaign(kSrc + "/scenarios/campaigns/worn-cold-low-supply.toml", {"runs=16", "simulation.duration_s=5"});
  const app::CampaignRunner runner(c, false);
  (void)app::run_campaign(runner, {}, {});  // the calibrations and floors, shared by both
  double t1 = 0.0, t8 = 0.0;
  long k = 0;
  auto campaign = [&](int batch, double& t) {
    app::CampaignRunOptions o;
    o.batch = batch;
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(app::run_campaign(runner, {}, o));
    t += seconds_since(t0);
  };
  for (auto _ : state) {
    campaign(k % 2 == 0 ? 1 : 8, k % 2 == 0 ? t1 : t8);
    campaign(k % 2 == 0 ? 8 : 1, k % 2 == 0 ? t8 : t1);
    ++k;
  }
  state.counters["speedup"] = t1 / t8;
  state.counters["runs_per_s_batch1"] = static_cast<double>(runner.tasks() * state.iterations()) / t1;
  state.counters["runs_per_s_batch8"] = static_cast<double>(runner.tasks() * state.iterations()) / t8;
}
BENCHMARK(BM_CampaignBatch)->Unit(benchmark::kMillisecond)->MinTime(4.0);
