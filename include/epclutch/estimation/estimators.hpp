#pragma once
//! Every estimator kind, and what an estimator is: it gives a StateEstimate at the sample time
//! (from the measurement, or the plant's state for the reference run), then updates on the
//! measurement and the command decided at it, and records its trace columns. Adding a kind:
//! its header (parameters with kName and Kind<T>, the class), one alternative below, and its
//! schema in the io floor (docs/architecture.md).

#include <concepts>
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

}  // namespace epclutch::estimation
