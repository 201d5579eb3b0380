// SPDX-License-Identifier: Apache-2.0
#include "epclutch/sim/batch.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>

namespace epclutch::sim {

bool batch_compatible(const SimulationConfig& a, const SimulationConfig& b) noexcept {
  return a.estimator.index() == b.estimator.index() && a.controller.index() == b.controller.index() &&
         steps_per_sample(a) == steps_per_sample(b) && BatchPlant::compatible(a.plant, a.integrator, b.plant, b.integrator);
}

namespace {

template <class Estimator, class Controller>
void run_lanes(std::span<const SimulationConfig> cs, Recording recording, std::vector<SimulationResult>& out) {
  out.assign(cs.size(), SimulationResult{});
  std::vector<std::unique_ptr<TraceRecorder>> recs;
  std::vector<TraceRecorder*> rec_of;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    recs.push_back(std::make_unique<TraceRecorder>(out[i].trace, recording == Recording::MetricsOnly, std::isfinite(cs[i].metrics.openings_per_step)));
    rec_of.push_back(recs.back().get());
  }
  BatchLoop<Estimator, Controller, TraceRecorder> batch(cs, rec_of);
  const auto t0 = std::chrono::steady_clock::now();
  while (batch.step()) {
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int i = 0; i < batch.lanes(); ++i) {
    SimulationResult& r = out[static_cast<std::size_t>(i)];
    r.wall_time = wall / batch.lanes();
    take_result(batch.lane(i), r);
  }
}

}  // namespace

std::vector<SimulationResult> simulate_batch(std::span<const SimulationConfig> configs, Recording recording) {
  std::vector<SimulationResult> out;
  if (configs.empty()) return out;
  bool together = configs.size() <= static_cast<std::size_t>(BatchPlant::kMaxLanes);
  for (const auto& c : configs) together = together && batch_compatible(configs[0], c);
  if (!together) {
    for (const auto& c : configs) out.push_back(simulate(c, {}, recording));
    return out;
  }
  std::visit(
      [&](const auto& ep, const auto& cp) {
        using E = KindOf<std::decay_t<decltype(ep)>>;
        using C = KindOf<std::decay_t<decltype(cp)>>;
        run_lanes<E, C>(configs, recording, out);
      },
      configs[0].estimator, configs[0].controller);
  return out;
}

}  // namespace epclutch::sim
