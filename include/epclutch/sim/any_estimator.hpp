// SPDX-License-Identifier: Apache-2.0
#pragma once
//! One estimator of any kind, chosen at run time from `estimation::EstimatorParams`: the step API
//! of Python's `epclutch.Estimator` (and of `simulate(controller=fn)`, which runs the scenario's
//! estimator beside a Python controller). The same types the loop runs, in double.

#include <memory>
#include <variant>

#include "epclutch/estimation/estimators.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/plant/model.hpp"

namespace epclutch::sim {

class AnyEstimator {
 public:
  explicit AnyEstimator(const estimation::EstimatorParams& p) {
    std::visit([&](const auto& q) { e_ = std::make_unique<Kinds>(std::in_place_type<KindOf<std::decay_t<decltype(q)>>>, q); }, p);
  }
  //! The estimate at t_k (truth: the plant's state, which the true-state kind returns).
  StateEstimate estimate(const Measurement& m, const plant::PlantState* truth) noexcept {
    return std::visit([&](auto& e) { return e.estimate(m, truth); }, *e_);
  }
  //! The update with sample k and the command decided at it (to t_k+1).
  Status update(const Measurement& m, const ValveCommand& u) noexcept {
    return std::visit([&](auto& e) { return e.update(m, u); }, *e_);
  }
  //! Its trace columns' names (at most estimation::kMaxEstimatorColumns), and their values now.
  int columns(const char** names) const noexcept {
    return std::visit([&](const auto& e) { return e.columns(names); }, *e_);
  }
  void record(double* out) const noexcept {
    std::visit([&](const auto& e) { e.record(out); }, *e_);
  }

 private:
  using Kinds = KindsVariant<estimation::EstimatorParams>;
  std::unique_ptr<Kinds> e_;
};

}  // namespace epclutch::sim
