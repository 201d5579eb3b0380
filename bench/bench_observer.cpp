// SPDX-License-Identifier: Apache-2.0
// Observer benchmarks.
//  - BM_ObserverUpdate/<kind>: one 1 ms observer update (10 internal Euler steps of 0.1 ms,
//    the valve delay copy, the freeze test) of each kind, on a moving measurement; the Kalman
//    filters (prediction over the Euler steps with the covariance, the correction) in double and
//    float; kind 9 the extended Kalman filter with the valves' flow capacities as states (the
//    recommended design's, 12 states).
//  - BM_Observe150s/<kind>: `epclutch observe` over the 150 s truck-log stand-in without file I/O;
//    counter realtime_factor.

#include <benchmark/benchmark.h>

#include <cmath>

#include "epclutch/app/commands.hpp"
#include "epclutch/estimation/estimators.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/plant/presets.hpp"
#include "epclutch/sim/observe.hpp"

using namespace epclutch;

namespace {

template <class Observer>
void updates(benchmark::State& state, double flow_scale0_std = 0.0) {
  typename Observer::Params p;
  if constexpr (requires { p.noise.flow_scale0_std; }) {
    p.noise.flow_scale0_std = flow_scale0_std;
  } else if (flow_scale0_std > 0.0) {
    state.SkipWithError("no flow capacities in this estimator");
    return;
  }
  p.base.model = *plant::plant_preset("thesis-ch5");
  if constexpr (requires { p.theta0; }) {
    p.theta0 = {10, 10, 0, 0};
    p.d0 = 50;
  } else {
    p.theta = {10, 10, 0, 0};
    p.d = 50;
  }
  Observer obs(p);
  long k = 0;
  for (auto _ : state) {
    Measurement m;
    m.y = 5e-3 + 4e-3 * std::sin(1e-2 * static_cast<double>(k));  // keeps moving: adaptation active
    const int u = static_cast<int>((k / 20) % 3) - 1;
    benchmark::DoNotOptimize(obs.update(m, ValveCommand::from_switched(u)));
    ++k;
  }
  benchmark::DoNotOptimize(obs.state().v_hat);
}

void BM_ObserverUpdate(benchmark::State& state) {
  switch (state.range(0)) {
    case 0: updates<estimation::ReducedOrderObserver>(state); break;
    case 1: updates<estimation::AdaptiveReducedOrderObserver>(state); break;
    case 2: updates<estimation::FullOrderObserver>(state); break;
    case 3: updates<estimation::GradientObserver>(state); break;
    case 4: updates<estimation::FilteredFullOrderObserver>(state); break;
    case 5: updates<estimation::ExtendedKalmanFilter>(state); break;
    case 6: updates<estimation::UnscentedKalmanFilter>(state); break;
    case 7: updates<estimation::ExtendedKalmanFilterF>(state); break;
    case 9: updates<estimation::ExtendedKalmanFilter>(state, 0.15); break;
    default: updates<estimation::UnscentedKalmanFilterF>(state); break;
  }
}
BENCHMARK(BM_ObserverUpdate)->DenseRange(0, 9)->ArgName("kind(0=reduced,1=adaptive,2=full,3=gradient,4=filtered,5=ekf,6=ukf,7=ekf-float,8=ukf-float,9=ekf-flow)");

void BM_Observe150s(benchmark::State& state) {
  // the log: the truck-log scenario's plant and PD-PWM driver, simulated once
  auto s = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch5-truck-log.toml");
  const auto run = sim::simulate(s.config);
  sim::Log log;
  log.period = s.config.sensors.sample_period;
  log.t = *run.trace.column("t_s");
  log.y = *run.trace.column("y_meas_m");
  log.p_a = *run.trace.column("p_a_pa");
  const auto& us = *run.trace.column("u_supply");
  const auto& ue = *run.trace.column("u_exhaust");
  for (std::size_t i = 0; i < us.size(); ++i) log.u.push_back({us[i], ue[i]});
  static const char* kinds[] = {"full-order", "full-order-filtered", "ekf", "ukf"};
  const auto p = io::observer_settings(kinds[state.range(0)], {"observer.theta0=[10,10]", "observer.d0=50"}, log.period);
  for (auto _ : state) {
    const auto r = sim::observe(p, log);
    benchmark::DoNotOptimize(r.trace.rows());
    state.counters["realtime_factor"] = (log.t.back() - log.t.front()) / r.wall_time;
  }
}
BENCHMARK(BM_Observe150s)->DenseRange(0, 3)->ArgName("kind(0=full,1=filtered,2=ekf,3=ukf)")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
