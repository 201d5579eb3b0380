// SPDX-License-Identifier: Apache-2.0
#pragma once
//! One controller of any kind, chosen at run time from `control::ControllerParams`: the step API
//! of Python's `epclutch.Controller`, so the toolkit's controller can sit on an estimator of
//! one's own (and a controller of one's own on the toolkit's estimator, `epclutch.Estimator`).
//! The same types the loop runs, in double.

#include <memory>
#include <variant>

#include "epclutch/control/controllers.hpp"
#include "epclutch/kinds.hpp"

namespace epclutch::sim {

class AnyController {
 public:
  explicit AnyController(const control::ControllerParams& p) {
    std::visit([&](const auto& q) { c_ = std::make_unique<Kinds>(std::in_place_type<KindOf<std::decay_t<decltype(q)>>>, q); }, p);
  }
  //! The decision at a sample (the loop's decide stage).
  ControlDecision decide(const ControlInput& in) noexcept {
    return std::visit([&](auto& c) { return c.decide(in); }, *c_);
  }
  //! Whether its command is the switched input u in {-1, 0, 1} (the trace's `u` column).
  bool switched_input() const noexcept {
    return std::visit([](const auto& c) { return c.switched_input(); }, *c_);
  }
  //! Whether it decides on the state estimate (else on the measured position).
  bool uses_state() const noexcept {
    return std::visit([](const auto& c) { return std::decay_t<decltype(c)>::kUsesState; }, *c_);
  }

 private:
  using Kinds = KindsVariant<control::ControllerParams>;
  std::unique_ptr<Kinds> c_;
};

}  // namespace epclutch::sim
