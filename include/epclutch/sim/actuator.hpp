#pragma once
//! The simulated actuator alone, sample by sample, for a controller outside the toolkit (a Python
//! controller through epclutch.Actuator): the plant of a configuration with its valves (their
//! delays) and sensors (their noise). sense() measures at t_k; actuate(u) commands the valves at
//! t_k and integrates the plant to t_{k+1} at its own step, exactly as the loop's actuate and
//! integrate stages (loop.hpp) do: the commands of a simulate run, replayed through it, give that
//! run's plant states bit for bit. Faults are not injected here. Allocation-free after construction.

#include <cstdint>

#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/sensors.hpp"
#include "epclutch/plant/valves.hpp"
#include <cmath>

#include "epclutch/signals.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::sim {

class Actuator {
 public:
  explicit Actuator(const SimulationConfig& c)
      : c_(c), plant_(c.plant, c.integrator), driver_(c.valves), sensors_(c.sensors, c.seed), steps_(steps_per_sample(c)) {}

  //! Back to t = 0 and the initial state, the noise from `seed`.
  void reset(std::uint64_t seed) noexcept {
    c_.seed = seed;
    plant_ = plant::Plant(c_.plant, c_.integrator);
    driver_ = plant::ValveDriver(c_.valves);
    sensors_ = plant::Sensors(c_.sensors, seed);
    k_ = 0;
    sensed_ = false;
  }

  //! The measurement of the current sample (the same one until actuate moves on).
  const Measurement& sense() noexcept {
    if (!sensed_) {
      const plant::PlantState& x = plant_.state();
      m_ = Measurement{};
      m_.t = time();
      m_.y = sensors_.position(x.y);
      if (c_.sensors.pressure) {
        m_.has_pressure = true;
        m_.p_a = sensors_.pressure(x.p_a);
      }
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
    const double tk = time(), dt = c_.integrator.step, tol = 0.5 * dt;
    if (const Status s = driver_.command(tk, u); s != Status::Ok) return s;
    for (int j = 0; j < steps_; ++j) {
      const double t = tk + static_cast<double>(j) * dt;
      if (const Status s = plant_.step(driver_.applied(t, tol)); s != Status::Ok) return s;
    }
    ++k_;
    sensed_ = false;
    return Status::Ok;
  }

  const plant::PlantState& state() const noexcept { return plant_.state(); }
  double time() const noexcept { return static_cast<double>(k_) * c_.sensors.sample_period; }
  long sample() const noexcept { return k_; }
  //! The samples of the configuration's duration (its last sample's index).
  long samples() const noexcept { return std::lround(c_.duration / c_.sensors.sample_period); }
  //! The reference at t_k (0 without one).
  double reference() const { return c_.reference ? c_.reference->value_at(time()) : 0.0; }
  bool has_reference() const noexcept { return c_.reference.has_value(); }
  const plant::ValveDriver& driver() const noexcept { return driver_; }
  const SimulationConfig& config() const noexcept { return c_; }

 private:
  SimulationConfig c_;
  plant::Plant plant_;
  plant::ValveDriver driver_;
  plant::Sensors sensors_;
  int steps_ = 10;
  long k_ = 0;
  bool sensed_ = false;
  Measurement m_{};
};

}  // namespace epclutch::sim
