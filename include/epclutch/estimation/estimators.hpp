// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Every estimator kind, and what an estimator is: it gives a StateEstimate at the sample time
//! (from the measurement, or the plant's state for the reference run), then updates on the
//! measurement and the command decided at it, and records its trace columns. Adding a kind:
//! its header (parameters with kName and Kind<T>, the class), one alternative below, and its
//! schema in the io floor (docs/architecture.md).

#include <concepts>
#include <optional>
#include <type_traits>
#include <variant>

#include "epclutch/estimation/kalman.hpp"
#include "epclutch/estimation/observer.hpp"
#include "epclutch/estimation/sensor_feedback.hpp"
#include "epclutch/kinds.hpp"

namespace epclutch::estimation {

//! Most trace columns one estimator records.
inline constexpr int kMaxEstimatorColumns = 16;

template <class E>
concept Estimator = requires(E e, const E& ce, const Measurement& m, const ValveCommand& u, const plant::PlantState* x,
                             const char** names, double* out) {
  { e.estimate(m, x) } noexcept -> std::same_as<StateEstimate>;
  { e.update(m, u) } noexcept -> std::same_as<Status>;
  { ce.columns(names) } noexcept -> std::same_as<int>;
  { ce.record(out) } noexcept;
};

using EstimatorParams = std::variant<SensorFeedbackParams, TrueStateParams, ReducedOrderObserverParams,
                                     AdaptiveReducedOrderObserverParams, FullOrderObserverParams, GradientObserverParams,
                                     FilteredFullOrderObserverParams, ExtendedKalmanFilterParams, UnscentedKalmanFilterParams>;
//! The observers of Chapter 5 and the Kalman filters: what runs on a log alone (epclutch observe).
using ObserverParams = std::variant<ReducedOrderObserverParams, AdaptiveReducedOrderObserverParams, FullOrderObserverParams,
                                    GradientObserverParams, FilteredFullOrderObserverParams, ExtendedKalmanFilterParams,
                                    UnscentedKalmanFilterParams>;

//! An observer's parameters as an estimator's.
inline EstimatorParams as_estimator(const ObserverParams& p) {
  return std::visit([](const auto& q) { return EstimatorParams(q); }, p);
}

//! An estimator's parameters as an observer's (what `observe` runs over a log), or nothing for
//! a kind that needs the simulated plant (the sensors, the true state).
inline std::optional<ObserverParams> as_observer(const EstimatorParams& p) {
  return std::visit(
      [](const auto& q) -> std::optional<ObserverParams> {
        if constexpr (std::is_constructible_v<ObserverParams, decltype(q)>) {
          return ObserverParams(q);
        } else {
          return std::nullopt;
        }
      },
      p);
}

//! The observer-design model, its valve delays and timing of a kind that has one (the observers
//! of Chapter 5, the Kalman filters); nullptr for the sensors and the true state.
inline const ObserverModel* observer_model(const EstimatorParams& p) noexcept {
  return std::visit(
      [](const auto& q) -> const ObserverModel* {
        if constexpr (requires { q.base; }) {
          return &q.base;
        } else {
          return nullptr;
        }
      },
      p);
}

//! Whether the kind adapts the load weights (theta_hat from theta0): its design model's load
//! basis is then the one a controller reading theta_hat must use.
inline bool adapts_load(const EstimatorParams& p) noexcept {
  return std::visit([](const auto& q) { return requires { q.theta0; }; }, p);
}

}  // namespace epclutch::estimation
