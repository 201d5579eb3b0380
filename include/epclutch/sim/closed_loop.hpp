#pragma once
//! One closed-loop sample at a time (Figure 6.1) without recording: the plant with its valves
//! and sensors, an observer and a controller in any scalar. The pieces the ECU runs (`ecu`) are
//! apart from the simulated world (`sense`, `actuate`), so that a benchmark can time them alone.
//! sim::simulate is the full loop (references, open-loop commands, faults, the trace); this is
//! what the allocation, float and worst-case checks drive. Allocation-free after construction.

#include "epclutch/control/pd_pwm.hpp"
#include "epclutch/control/switched.hpp"
#include "epclutch/estimation/observer.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/sensors.hpp"
#include "epclutch/plant/valves.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::sim {

//! The controller's decision at one sample: a switched controller on the observer's estimate
//! (Remark 6.1.1), the PD-PWM on the measured position.
template <class Observer, class T>
ControlDecision decide(const control::BasicSwitchedController<T>& c, const Observer& o, double, double ref) noexcept {
  return c.decide(o.estimate(), ref);
}
template <class Observer>
ControlDecision decide(control::PdPwmController& c, const Observer&, double y_meas, double ref) noexcept {
  return c.decide(y_meas, ref);
}

template <class Observer, class Controller>
class ClosedLoop {
 public:
  //! The plant, valves, sensors and observer of the configuration, and the given controller.
  ClosedLoop(const SimulationConfig& c, const Controller& controller) noexcept
      : c_(c), plant_(c.plant, c.integrator), driver_(c.valves), sensors_(c.sensors, c.seed), observer_(*c.observer),
        controller_(controller), steps_(steps_per_sample(c)) {}

  //! The measurement of sample k (the plant's position through the sensor).
  Measurement sense() noexcept {
    Measurement m;
    m.t = static_cast<double>(k_) * c_.sensors.sample_period;
    m.y = sensors_.position(plant_.state().y);
    return m;
  }
  //! The ECU's work at one sample: decide on the estimate, then move the observer to the next.
  ControlDecision ecu(const Measurement& m, double ref) noexcept {
    const ControlDecision d = decide(controller_, observer_, m.y, ref);
    last_ = observer_.update(m, d.duties);
    return d;
  }
  //! The command to the valves and the plant over the sample period.
  Status actuate(const ControlDecision& d) noexcept {
    const double tk = static_cast<double>(k_) * c_.sensors.sample_period, dt = c_.integrator.step;
    Status s = driver_.command(tk, d.duties);
    for (int j = 0; j < steps_ && s == Status::Ok; ++j) s = plant_.step(driver_.applied(tk + j * dt, 0.5 * dt));
    ++k_;
    return s != Status::Ok ? s : last_;
  }
  //! The three in a row, at the reference of this sample.
  Status sample(double ref, ControlDecision* decision = nullptr) noexcept {
    const ControlDecision d = ecu(sense(), ref);
    if (decision != nullptr) *decision = d;
    return actuate(d);
  }

  double time() const noexcept { return static_cast<double>(k_) * c_.sensors.sample_period; }
  const plant::Plant& plant() const noexcept { return plant_; }
  const Observer& observer() const noexcept { return observer_; }

 private:
  const SimulationConfig& c_;
  plant::Plant plant_;
  plant::ValveDriver driver_;
  plant::Sensors sensors_;
  Observer observer_;
  Controller controller_;
  int steps_ = 10;
  long k_ = 0;
  Status last_ = Status::Ok;
};

}  // namespace epclutch::sim
