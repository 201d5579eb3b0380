// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The simulated actuator alone, sample by sample, for a controller outside the toolkit (Python's
//! epclutch.Actuator): the world of a configuration (world.hpp: the plant with its valves and
//! their delays, the sensors and their noise) with its faults off. sense() measures at t_k;
//! actuate(u) commands the valves at t_k and integrates the plant to t_{k+1}, the loop's own
//! stages: the commands of a simulate run, replayed through it, give that run's plant states bit
//! for bit. Allocation-free after construction.

#include <cmath>
#include <cstdint>

#include "epclutch/signals.hpp"
#include "epclutch/sim/simulation.hpp"
#include "epclutch/sim/world.hpp"

namespace epclutch::sim {

class Actuator {
 public:
  explicit Actuator(const SimulationConfig& c) : c_(without_faults(c)), world_(c_, c_.seed) {}

  //! Back to t = 0 and the initial state, the noise from `seed`.
  void reset(std::uint64_t seed) {
    c_.seed = seed;
    world_ = World(c_, seed);
    k_ = 0;
    sensed_ = false;
  }

  //! The measurement of the current sample (the same one until actuate moves on).
  const Measurement& sense() noexcept {
    if (!sensed_) {
      m_ = world_.sense(k_, time());
      sensed_ = true;
    }
    return m_;
  }

  //! Whether a command is one the valves take: both duties finite and in [0, 1].
  static bool valid(const ValveCommand& u) noexcept {
    return u.supply >= 0.0 && u.supply <= 1.0 && u.exhaust >= 0.0 && u.exhaust <= 1.0;
  }

  //! Commands the valves at t_k (duties in [0, 1]: valid(u), the caller's to check) and integrates
  //! to t_{k+1}. The sample is sensed first if it was not (the noise streams stay those of the
  //! loop). Not Ok: the plant's state check failed (state() holds the offending state).
  Status actuate(const ValveCommand& u) noexcept {
    (void)sense();
    if (const Status s = world_.command(time(), u); s != Status::Ok) return s;
    double fail_time = 0.0;
    if (const Status s = world_.integrate(time(), fail_time); s != Status::Ok) return s;
    ++k_;
    sensed_ = false;
    return Status::Ok;
  }

  const plant::PlantState& state() const noexcept { return world_.state(); }
  double time() const noexcept { return static_cast<double>(k_) * c_.sensors.sample_period; }
  long sample() const noexcept { return k_; }
  //! The samples of the configuration's duration (its last sample's index).
  long samples() const noexcept { return std::lround(c_.duration / c_.sensors.sample_period); }
  //! The reference at t_k (0 without one).
  double reference() const { return c_.reference ? c_.reference->value_at(time()) : 0.0; }
  bool has_reference() const noexcept { return c_.reference.has_value(); }
  const plant::ValveDriver& driver() const noexcept { return world_.driver(); }
  const SimulationConfig& config() const noexcept { return c_; }

 private:
  static SimulationConfig without_faults(SimulationConfig c) {
    c.faults.enabled = false;
    return c;
  }
  SimulationConfig c_;
  World world_;
  long k_ = 0;
  bool sensed_ = false;
  Measurement m_{};
};

}  // namespace epclutch::sim
