// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Batched rollouts: several configurations of one estimator kind and one controller kind run in
//! lockstep, their plants stepped together by BatchPlant (a SIMD lane per clutch), their worlds'
//! valves and sensors and their ECUs (estimator, controller, supervision) per lane as in
//! simulate(). Each lane's result is simulate()'s for its configuration, to the last bit (test
//! Batch.*): the batch changes the speed, never the numbers. Campaigns and tune group the runs of
//! one configuration so with --batch N (app::CampaignRunOptions::batch).

#include <algorithm>
#include <array>
#include <memory>
#include <span>
#include <vector>

#include "epclutch/sim/batch_plant.hpp"
#include "epclutch/sim/loop.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::sim {

//! Up to BatchPlant::kMaxLanes loops of one estimator and controller kind (configurations
//! batch_compatible with each other), each recording into its own recorder, their plants one
//! BatchPlant. Construction allocates; step() does not.
template <class Estimator, class Controller, class Recorder>
class BatchLoop {
 public:
  using Lane = Loop<Estimator, Controller, Recorder>;
  static constexpr int kMax = BatchPlant::kMaxLanes;

  BatchLoop(std::span<const SimulationConfig> cs, std::span<Recorder* const> recorders)
      : n_(static_cast<int>(cs.size())), plant_(plants(cs), cs[0].integrator) {
    for (int i = 0; i < n_; ++i) {
      const SimulationConfig& c = cs[static_cast<std::size_t>(i)];
      loops_.push_back(std::make_unique<Lane>(c, std::get<typename Estimator::Params>(c.estimator),
                                              std::get<typename Controller::Params>(c.controller), *recorders[static_cast<std::size_t>(i)]));
      plant_.set_state(i, loops_.back()->world().state());
      active_[static_cast<std::size_t>(i)] = true;
    }
    steps_ = loops_[0]->world().steps();
  }

  //! One sample of every lane still running (recorded); false once every lane's run is over.
  bool step() noexcept {
    bool any = false;
    for (int i = 0; i < n_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      stepping_[k] = active_[k] = active_[k] && loops_[k]->decide_sample();
      if (!active_[k]) continue;
      any = true;
      plant_.set_supply_pressure(i, loops_[k]->plant().params().flow.supply_pressure);  // a supply fault reaches the plant at sense
    }
    if (!any) return false;
    for (int j = 0; j < steps_; ++j) {
      for (int i = 0; i < n_; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (stepping_[k] && loops_[k]->batch_duties(j, duties_[k]) != Status::Ok) stepping_[k] = active_[k] = false;
        if (!stepping_[k]) duties_[k] = {};
      }
      plant_.step(duties_.data(), status_.data());
      for (int i = 0; i < n_; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (!stepping_[k] || status_[k] == Status::Ok) continue;
        loops_[k]->batch_failed(status_[k], j, plant_.state(i));
        stepping_[k] = active_[k] = false;
      }
    }
    for (int i = 0; i < n_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (stepping_[k]) loops_[k]->batch_integrated(plant_.state(i));
    }
    return true;
  }

  int lanes() const noexcept { return n_; }
  const Lane& lane(int i) const noexcept { return *loops_[static_cast<std::size_t>(i)]; }

 private:
  static std::vector<plant::PlantParams> plants(std::span<const SimulationConfig> cs) {
    std::vector<plant::PlantParams> p;
    for (const auto& c : cs) p.push_back(c.plant);
    return p;
  }
  int n_ = 0;
  int steps_ = 10;
  std::vector<std::unique_ptr<Lane>> loops_;
  BatchPlant plant_;
  std::array<bool, kMax> active_{}, stepping_{};
  std::array<ValveCommand, kMax> duties_{};
  std::array<Status, kMax> status_{};
};

//! Whether two configurations can share a batch: the same estimator and controller kinds, the
//! same plant step and samples' steps, plants BatchPlant::compatible.
bool batch_compatible(const SimulationConfig& a, const SimulationConfig& b) noexcept;

//! simulate(c, {}, recording) of each configuration, in order; at most BatchPlant::kMaxLanes,
//! every one batch_compatible with the first (else each runs alone). A lane's wall_time is its
//! share of the batch's.
std::vector<SimulationResult> simulate_batch(std::span<const SimulationConfig> configs, Recording recording = Recording::MetricsOnly);

}  // namespace epclutch::sim
