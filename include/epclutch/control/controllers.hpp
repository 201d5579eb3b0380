// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Every controller kind, and what a controller is. A controller decides on a ControlInput
//! (the estimate, time, reference with its preview, the valve commands in flight) and says
//! whether it reads the state estimate and whether its command is the switched input u.
//! Adding a kind: its header (parameters with kName and Kind<T>, the class), one alternative
//! below, and its schema in the io floor (docs/architecture.md).

#include <concepts>
#include <variant>

#include "epclutch/control/open_loop.hpp"
#include "epclutch/control/pd_pwm.hpp"
#include "epclutch/control/predictive.hpp"
#include "epclutch/control/switched.hpp"
#include "epclutch/kinds.hpp"

namespace epclutch::control {

template <class C>
concept Controller = requires(C c, const C& cc, const ControlInput& in) {
  { c.decide(in) } noexcept -> std::same_as<ControlDecision>;
  { cc.switched_input() } noexcept -> std::same_as<bool>;
  { C::kUsesState } -> std::convertible_to<bool>;
};

//! A controller that also commands between two samples (recorded commands faster than the
//! sample period).
template <class C>
concept CommandsBetweenSamples = requires(C c, double t, ValveCommand& u) {
  { c.between_samples(t, u) } noexcept -> std::same_as<bool>;
};

//! A controller that reads the valve commands in flight (ControlInput::in_flight): the loop
//! copies them out of the valve driver only for such a kind.
template <class C>
concept UsesValvesInFlight = requires { requires C::kUsesValvesInFlight; };

using ControllerParams = std::variant<NoControllerParams, OpenLoopParams, LocalControllerParams, GlobalControllerParams,
                                      DualModeControllerParams, PdPwmParams, PredictiveControllerParams>;

static_assert(modes_consistent<ControllerParams>(), "two controller kinds give one mode code two names (or one name two codes)");

//! Whether the kind decides on the state estimate (it needs an estimator beyond the sensors).
inline bool uses_state(const ControllerParams& p) noexcept {
  return std::visit([](const auto& q) { return KindOf<std::decay_t<decltype(q)>>::kUsesState; }, p);
}

//! The control-design model of a kind that has one (the switched ones); nullptr for the others.
inline const ControlModelParams* control_model(const ControllerParams& p) noexcept {
  return std::visit(
      [](const auto& q) -> const ControlModelParams* {
        if constexpr (requires { q.model; }) {
          return &q.model;
        } else {
          return nullptr;
        }
      },
      p);
}

}  // namespace epclutch::control
