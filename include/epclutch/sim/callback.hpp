// SPDX-License-Identifier: Apache-2.0
#pragma once
//! A controller outside the toolkit (a Python function, a test's lambda) as a kind the one loop
//! runs (loop.hpp): the scenario's world (plant, valves, sensors, faults) and estimator, the
//! same trace columns, recording instants, supervision and metrics as simulate, the callback
//! deciding the valve duties from the controller's input at each sample (the estimate, the
//! time, the reference with its preview, the raw readings). Not a scenario kind: Python's
//! `simulate(controller=fn)` runs it (sim::simulate_with).

#include <array>
#include <functional>
#include <string_view>

#include "epclutch/kinds.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::sim {

class CallbackController;

struct CallbackControllerParams {
  static constexpr std::string_view kName = "callback";
  //! its own code in the trace's mode column while a valve is commanded
  static constexpr std::array<ModeName, 2> kModes = {kModeOff, ModeName{ControlMode{7}, "callback"}};
  template <class T>
  using Kind = CallbackController;
  //! The duties at a sample from the controller's input; false stops the run (the callback keeps
  //! why, for its caller). It must not throw.
  std::function<bool(const ControlInput&, ValveCommand&)> decide;
};

class CallbackController {
 public:
  using Params = CallbackControllerParams;
  static constexpr bool kUsesState = true;  // the estimator runs: its estimate is handed over
  explicit CallbackController(const Params& p) : p_(p) {}
  ControlDecision decide(const ControlInput& in) noexcept {
    ControlDecision d;
    if (!stopped_ && !p_.decide(in, d.duties)) stopped_ = true;
    if (stopped_) d.duties = {};
    d.mode = d.duties.supply > 0.0 || d.duties.exhaust > 0.0 ? Params::kModes[1].code : ControlMode::Off;
    return d;
  }
  bool switched_input() const noexcept { return false; }
  //! Whether the callback stopped the run.
  bool stopped() const noexcept { return stopped_; }

 private:
  Params p_;
  bool stopped_ = false;
};

}  // namespace epclutch::sim
