// SPDX-License-Identifier: Apache-2.0
// The predictive on/off controller's decision and the main job with it.
//  - BM_PredictiveDecision: the main job with the predictive controller
//    (scenarios/epclutch-predictive-observer.toml, 150 s, full-order observer) in closed loop;
//    every 1 ms the decision alone is timed with steady_clock (about 20 ns of clock overhead
//    included). Counters: mean_ns, p999_ns, max_ns over the 150 001 decisions; step_worst_ns,
//    each decision's minimum over the identical runs, then the largest (the worst computation,
//    with the interruptions of a shared machine filtered out); model_steps_mean and
//    model_steps_max, the prediction model's steps per decision (the budget bounds them);
//    share_predicted, the decisions that predicted at all (not at rest in the band), and
//    share_searched, those that searched for an opening.
//    Targets: mean <= 20 us, worst <= 100 us.
//  - BM_MainJob150s/<controller>: the whole 150 s run (sim::simulate, trace recorded), the
//    thesis's dual-mode controller, the predictive one and the design recommended for a fleet
//    (scenarios/epclutch-recommended.toml: EKF with the flow capacities, 1 ms prediction,
//    sub-sample closing, learned landing) in the same binary; counter realtime_factor (target
//    for the predictive and the recommended: >= 300).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/loop.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {

const std::string kPredictive = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/epclutch-predictive-observer.toml";
const std::string kDualMode = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml";
const std::string kRecommended = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/epclutch-recommended.toml";

using PredictiveLoop = sim::Loop<estimation::FullOrderObserver, control::PredictiveController>;

void BM_PredictiveDecision(benchmark::State& state) {
  const auto sc = app::load_scenario(kPredictive);
  const auto& c = sc.config;
  const long n = std::lround(c.duration / c.sensors.sample_period) + 1;
  std::vector<double> ns(static_cast<std::size_t>(n)), step_min(static_cast<std::size_t>(n), 1e300);
  double mean = 0.0, p999 = 0.0, worst = 0.0, steps_sum = 0.0;
  int steps_max = 0;
  long predicted = 0, searched = 0;
  const int horizon_steps = static_cast<int>(std::lround(std::get<control::PredictiveControllerParams>(c.controller).settings.horizon /
                                                         std::get<control::PredictiveControllerParams>(c.controller).settings.step));
  for (auto _ : state) {
    sim::NoRecorder none;
    PredictiveLoop loop(c, std::get<estimation::FullOrderObserverParams>(c.estimator),
                        std::get<control::PredictiveControllerParams>(c.controller), none);
    steps_sum = 0.0;
    predicted = searched = 0;
    for (long k = 0; k < n; ++k) {
      const Measurement m = loop.sense();
      const ControlInput in = loop.estimate(m);
      const auto t0 = std::chrono::steady_clock::now();
      ControlDecision d = loop.decide(in);
      const auto t1 = std::chrono::steady_clock::now();
      const auto i = static_cast<std::size_t>(k);
      ns[i] = std::chrono::duration<double, std::nano>(t1 - t0).count();
      step_min[i] = std::min(step_min[i], ns[i]);
      const int steps = loop.ecu().controller().last_decision().model_steps;
      steps_sum += steps;
      steps_max = std::max(steps_max, steps);
      predicted += steps > 0;
      searched += steps > horizon_steps;
      loop.supervise(m, in, d);
      loop.observe(m, d);
      loop.actuate(d);
      loop.integrate();
    }
    ns.erase(ns.begin());  // the first decision binds libm lazily and fills the caches
    double sum = 0.0;
    for (double v : ns) sum += v;
    mean = sum / static_cast<double>(ns.size());
    std::sort(ns.begin(), ns.end());
    p999 = ns[static_cast<std::size_t>(0.999 * static_cast<double>(ns.size() - 1))];
    worst = ns.back();
    ns.resize(static_cast<std::size_t>(n));
  }
  state.counters["mean_ns"] = mean;
  state.counters["p999_ns"] = p999;
  state.counters["max_ns"] = worst;
  state.counters["step_worst_ns"] = *std::max_element(step_min.begin() + 1, step_min.end());
  state.counters["model_steps_mean"] = steps_sum / static_cast<double>(n);
  state.counters["model_steps_max"] = steps_max;
  state.counters["share_predicted"] = static_cast<double>(predicted) / static_cast<double>(n);
  state.counters["share_searched"] = static_cast<double>(searched) / static_cast<double>(n);
}
BENCHMARK(BM_PredictiveDecision)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_MainJob150s(benchmark::State& state) {
  const auto sc = app::load_scenario(state.range(0) == 0 ? kDualMode : state.range(0) == 1 ? kPredictive : kRecommended);
  for (auto _ : state) {
    const auto r = sim::simulate(sc.config);
    benchmark::DoNotOptimize(r.trace.rows());
    state.counters["realtime_factor"] = sc.config.duration / r.wall_time;
  }
}
BENCHMARK(BM_MainJob150s)->Arg(0)->Arg(1)->Arg(2)->ArgName("controller(0=dual-mode,1=predictive,2=recommended)")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
