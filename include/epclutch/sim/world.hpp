// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The simulated world around the ECU (Figure 6.1): the plant with its valves (their delays) and
//! sensors (their noise), the injected faults, the commands a controller gives between two
//! samples. The one loop's sense, actuate and integrate stages run it (loop.hpp), and so does the
//! step-wise actuator of Python (actuator.hpp: a World with its faults off), so the two are one
//! world bit for bit. Owns copies of what it needs; allocation-free after construction.

#include <cmath>
#include <cstdint>
#include <optional>

#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/sensors.hpp"
#include "epclutch/plant/valves.hpp"
#include "epclutch/signals.hpp"
#include "epclutch/sim/faults.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::sim {

class World {
 public:
  //! Not a log-driven world (log_world.hpp): the loop records the controller's mode.
  static constexpr bool kLogDriven = false;

  //! The configuration's world, its noise from `seed` (the run's), its faults as configured.
  World(const SimulationConfig& c, std::uint64_t seed)
      : plant_(c.plant, c.integrator),
        driver_(c.valves),
        sensors_(c.sensors, seed),
        faults_(c.faults, seed, c.sensors.position_noise_std, c.sensors.position_noise_correlation, c.sensors.sample_period),
        reference_(c.reference),
        pressure_(c.sensors.pressure),
        faults_enabled_(c.faults.enabled),
        step_(c.integrator.step),
        period_(c.sensors.sample_period),
        steps_(steps_per_sample(c)),
        samples_(std::lround(c.duration / c.sensors.sample_period)) {}

  //! The measurement of sample k at t_k: the plant's position (and pressure) through the sensors
  //! and the injected sensor faults; a supply-pressure fault reaches the plant here.
  Measurement sense(long k, double tk) noexcept {
    const plant::PlantState& x = plant_.state();
    Measurement m;
    m.t = tk;
    m.y = faults_.position(k, tk, sensors_.position(x.y));
    if (pressure_) {
      m.has_pressure = true;
      m.p_a = sensors_.pressure(x.p_a);
    }
    if (const double ps = faults_.supply_pressure(tk); ps > 0.0) plant_.set_supply_pressure(ps);
    return m;
  }
  //! The command to the valve driver at time t (their delays apply).
  Status command(double t, const ValveCommand& duties) noexcept { return driver_.command(t, duties); }
  //! The plant from t_k over one sample period at its own step, the valves' delays and faults
  //! applied; `between(t, u)` gives a command at a plant step within the sample (a controller
  //! with recorded commands faster than the sample period), taking effect at that step. Not Ok:
  //! `fail_time` and state() say when and where.
  template <class Between>
  Status integrate(double tk, Between&& between, double& fail_time) noexcept {
    for (int j = 0; j < steps_; ++j) {
      ValveCommand applied;
      if (const Status s = duties_at(tk, j, between, applied, fail_time); s != Status::Ok) return s;
      if (const Status s = plant_.step(applied); s != Status::Ok) {
        fail_time = tk + static_cast<double>(j) * step_ + step_;
        return s;
      }
    }
    return Status::Ok;
  }
  //! The duties acting on the plant at its step j of the sample from t_k (a command `between`
  //! gives taking effect there, the valves' delays and faults applied): what integrate() steps
  //! the plant with, for a batch of worlds that step their plants together (batch.hpp).
  template <class Between>
  Status duties_at(double tk, int j, Between&& between, ValveCommand& applied, double& fail_time) noexcept {
    const double dt = step_, tol = 0.5 * dt;
    const double t = tk + static_cast<double>(j) * dt;
    ValveCommand u;
    if (j > 0 && between(t, u)) {
      if (const Status s = driver_.command(t, u); s != Status::Ok) {
        fail_time = t;
        return s;
      }
    }
    applied = driver_.applied(t, tol);
    faults_.valves(t, applied);
    return Status::Ok;
  }
  //! Plant steps per sample.
  int steps() const noexcept { return steps_; }
  //! The plant's state set from outside (a batch that stepped it).
  void set_state(const plant::PlantState& x) noexcept { plant_.reset(x); }
  Status integrate(double tk, double& fail_time) noexcept {
    return integrate(tk, [](double, ValveCommand&) noexcept { return false; }, fail_time);
  }

  //! t_k of sample k.
  double time(long k) const noexcept { return static_cast<double>(k) * period_; }
  //! The index of the run's last sample (the loop records samples 0 .. samples()).
  long samples() const noexcept { return samples_; }
  bool has_reference() const noexcept { return reference_.has_value(); }
  //! The reference at sample k (0 without one).
  double reference(long k) const noexcept { return reference_ ? reference_->value_at(time(k)) : 0.0; }
  bool faults_enabled() const noexcept { return faults_enabled_; }
  //! The plant's state: what the true-state run reads and the trace records as the truth.
  const plant::PlantState* truth() const noexcept { return &plant_.state(); }
  //! The duties last commanded to the valve driver.
  const ValveCommand& commanded() const noexcept { return driver_.commanded(); }

  //! The world's columns of the trace (CONTRACT.md): the plant's state, the readings.
  int columns(const char** names) const noexcept {
    int n = 0;
    for (const char* name : {"y_m", "v_m_s", "p_a_pa", "p_b_pa", "z", "y_meas_m"}) names[n++] = name;
    if (pressure_) names[n++] = "p_a_meas_pa";
    return n;
  }
  //! Their values at sample k (before it is integrated): the state at t_k and its measurement m;
  //! returns how many.
  int record(long, const Measurement& m, double* r) const noexcept {
    const plant::PlantState& x = plant_.state();
    int n = 0;
    for (double v : {x.y, x.v, x.p_a, x.p_b, x.z, m.y}) r[n++] = v;
    if (pressure_) r[n++] = m.p_a;
    return n;
  }

  const plant::PlantState& state() const noexcept { return plant_.state(); }
  const plant::Plant& plant() const noexcept { return plant_; }
  const plant::ValveDriver& driver() const noexcept { return driver_; }
  plant::ValveDriver& driver() noexcept { return driver_; }

 private:
  plant::Plant plant_;
  plant::ValveDriver driver_;
  plant::Sensors sensors_;
  FaultInjector faults_;
  std::optional<ReferenceProfile> reference_;
  bool pressure_ = false;
  bool faults_enabled_ = false;
  double step_ = 1e-4;
  double period_ = 1e-3;
  int steps_ = 10;
  long samples_ = 0;
};

}  // namespace epclutch::sim
