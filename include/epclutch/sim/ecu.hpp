// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The ECU's stages of one sample (Figure 6.1): estimate -> decide -> supervise -> observe.
//! One estimator kind and one controller kind, fixed at compile time; the fault monitor and
//! the safe action when supervision is on. What the ECU example runs on the target, and what
//! the simulated loop (loop.hpp) runs between its sense and actuate stages. Allocation-free,
//! exception-free.

#include <cmath>
#include <limits>

#include "epclutch/control/controllers.hpp"
#include "epclutch/estimation/estimators.hpp"
#include "epclutch/estimation/fault_monitor.hpp"
#include "epclutch/sim/faults.hpp"

namespace epclutch::sim {

//! The fault monitor's settings and the safe action (supervision on when `enabled`).
struct Supervision {
  bool enabled = false;
  estimation::FaultMonitorParams monitor{};
  SafeAction safe_action = SafeAction::Hold;
};

//! `Supervised = false` compiles the fault monitor out (an ECU build without it: the flash
//! figure of the observer and the controller alone); the simulated loop always has it, switched
//! on by the scenario's [faults].
template <class Estimator, class Controller, bool Supervised = true>
  requires estimation::Estimator<Estimator> && control::Controller<Controller>
class Ecu {
 public:
  Ecu(const typename Estimator::Params& e, const typename Controller::Params& c, const Supervision& s, double initial_position) noexcept
      : estimator_(e), controller_(c), supervision_(s), monitor_(s.monitor), y_held_(initial_position) {}

  //! estimate: the estimator's state at t_k (before its update) and the controller's input.
  //! `truth` is the plant's state in a simulation (the true-state reference run), else nullptr.
  ControlInput estimate(const Measurement& m, const plant::PlantState* truth, double reference, const double* preview = nullptr,
                        int preview_count = 0) noexcept {
    ControlInput in;
    if (std::isfinite(m.y)) y_held_ = m.y;  // a controller without an observer holds the last finite reading
    in.t = m.t;
    in.y_measured = y_held_;
    in.reference = reference;
    in.preview = preview;
    in.preview_count = preview_count;
    in.measurement = &m;
    in.estimate = estimator_.estimate(m, truth);
    return in;
  }
  //! decide: the controller's command.
  ControlDecision decide(const ControlInput& in) noexcept { return controller_.decide(in); }
  //! supervise: the monitor sees the raw reading and the command; once it has latched a fault,
  //! the safe action replaces the command. `p_a_fallback` is the pressure the monitor reads when
  //! the estimate has none (no observer, no pressure sensor). Returns the latched code (0: none).
  int supervise(const Measurement& m, const ControlInput& in, double p_a_fallback, ControlDecision& d) noexcept {
    if constexpr (!Supervised) return 0;
    if (!supervision_.enabled) return 0;
    const StateEstimate& e = in.estimate;
    const double pa_hat = e.observed ? e.p_a : (m.has_pressure ? m.p_a : p_a_fallback);
    const double y_hat = e.observed ? e.y : std::numeric_limits<double>::quiet_NaN();
    const int fault = static_cast<int>(monitor_.update(m.y, d.duties, pa_hat, y_hat, e.filter_resets));
    if (fault != 0) {
      d.u = 0;
      d.duties = supervision_.safe_action == SafeAction::Vent ? ValveCommand{0.0, 1.0} : ValveCommand{0.0, 0.0};
      d.mode = ControlMode::Off;
    }
    return fault;
  }
  //! observe: the measurement of this sample and the command decided at it move the estimator
  //! to t_{k+1}.
  Status observe(const Measurement& m, const ControlDecision& d) noexcept { return estimator_.update(m, d.duties); }

  //! The four in a row (the ECU's step on the target).
  ControlDecision step(const Measurement& m, double reference, Status* status = nullptr) noexcept {
    const ControlInput in = estimate(m, nullptr, reference);
    ControlDecision d = decide(in);
    supervise(m, in, std::numeric_limits<double>::quiet_NaN(), d);
    const Status s = observe(m, d);
    if (status != nullptr) *status = s;
    return d;
  }

  Estimator& estimator() noexcept { return estimator_; }
  const Estimator& estimator() const noexcept { return estimator_; }
  Controller& controller() noexcept { return controller_; }
  const Controller& controller() const noexcept { return controller_; }

 private:
  Estimator estimator_;
  Controller controller_;
  Supervision supervision_;
  estimation::FaultMonitor monitor_;
  double y_held_ = 0.0;
};

}  // namespace epclutch::sim
