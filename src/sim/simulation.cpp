// SPDX-License-Identifier: Apache-2.0
#include "epclutch/sim/simulation.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>

#include "epclutch/sim/callback.hpp"
#include "epclutch/sim/loop.hpp"

namespace epclutch::sim {

const std::vector<double>* Trace::column(const std::string& name) const noexcept {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return &columns[i];
  }
  return nullptr;
}

int steps_per_sample(const SimulationConfig& c) noexcept {
  return static_cast<int>(std::lround(c.sensors.sample_period / c.integrator.step));
}

Supervision supervision_of(const SimulationConfig& c) noexcept {
  Supervision s;
  s.enabled = c.faults.enabled;
  s.safe_action = c.faults.safe_action;
  s.monitor.stroke = c.plant.stroke;
  s.monitor.sample_period = c.sensors.sample_period;
  s.monitor.noise_std = c.sensors.position_noise_std;
  s.monitor.ambient_pressure = c.plant.chamber.ambient_pressure;
  return s;
}

namespace {

template <class Estimator, class Controller>
SimulationResult run(const SimulationConfig& c, const typename Estimator::Params& ep, const typename Controller::Params& cp,
                     const ProgressFn& progress, Recording recording, long every = 0) {
  SimulationResult r;
  TraceRecorder rec(r.trace, recording == Recording::MetricsOnly, std::isfinite(c.metrics.openings_per_step));
  Loop<Estimator, Controller, TraceRecorder> loop(c, ep, cp, rec);
  const auto t0 = std::chrono::steady_clock::now();
  if (every <= 0) every = std::max(1L, 50000L / std::max(1, steps_per_sample(c)));  // about 50 000 plant steps apart
  while (loop.step()) {
    const long k = loop.sample() - 1;
    if (progress && (k % every) == 0) progress(static_cast<double>(k) / static_cast<double>(loop.samples()));
    if constexpr (std::is_same_v<Controller, CallbackController>) {
      if (loop.ecu().controller().stopped()) break;
    }
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  take_result(loop, r);
  return r;
}

}  // namespace

RunCost estimate_cost(const SimulationConfig& c) {
  RunCost r;
  r.samples = std::lround(c.duration / c.sensors.sample_period) + 1;
  r.plant_steps = static_cast<double>(r.samples - 1) * steps_per_sample(c);
  // the columns as the loop names them
  const char* names[kMaxTraceColumns] = {};
  const int n = std::visit(
      [&](const auto& ep, const auto& cp) {
        using E = KindOf<std::decay_t<decltype(ep)>>;
        using C = KindOf<std::decay_t<decltype(cp)>>;
        const auto ecu = std::make_unique<Ecu<E, C>>(ep, cp, supervision_of(c), c.plant.initial_position);
        return trace_columns(World(c, c.seed), ecu->controller().switched_input(), ecu->estimator(), names, nullptr);
      },
      c.estimator, c.controller);
  r.columns = n;
  for (int i = 0; i < n; ++i) r.metrics_columns += TraceRecorder::read_by_metrics(names[i], std::isfinite(c.metrics.openings_per_step)) ? 1 : 0;
  return r;
}

SimulationResult simulate(const SimulationConfig& c, const ProgressFn& progress, Recording recording) {
  // the configuration's kinds, visited once: the loop inside is static
  return std::visit(
      [&](const auto& ep, const auto& cp) {
        using E = KindOf<std::decay_t<decltype(ep)>>;
        using C = KindOf<std::decay_t<decltype(cp)>>;
        return run<E, C>(c, ep, cp, progress, recording);
      },
      c.estimator, c.controller);
}

SimulationResult simulate_with(const SimulationConfig& c, const CallbackControllerParams& controller, const ProgressFn& progress,
                               Recording recording) {
  const long every = std::max(1L, std::lround(c.duration / c.sensors.sample_period) / 50);
  return std::visit(
      [&](const auto& ep) { return run<KindOf<std::decay_t<decltype(ep)>>, CallbackController>(c, ep, controller, progress, recording, every); },
      c.estimator);
}

}  // namespace epclutch::sim
