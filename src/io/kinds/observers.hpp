// SPDX-License-Identifier: Apache-2.0
#pragma once
// The schema of every [observer] kind (estimation::EstimatorParams): the blocks of keys each
// has (observer_blocks.hpp), in the order they are read and written. A new estimator kind made
// of these blocks is one line here; one with keys of its own adds its block.
#include "epclutch/estimation/estimators.hpp"
#include "observer_blocks.hpp"

namespace epclutch::io::schema {

namespace est = estimation;

template <>
struct KindSchema<est::SensorFeedbackParams> : NoKeysSchema<est::SensorFeedbackParams> {};
template <>
struct KindSchema<est::TrueStateParams> : NoKeysSchema<est::TrueStateParams> {};
template <>
struct KindSchema<est::ReducedOrderObserverParams> : ObserverKindSchema<est::ReducedOrderObserverParams, ModelBlock, InjectionBlock> {};
template <>
struct KindSchema<est::AdaptiveReducedOrderObserverParams>
    : ObserverKindSchema<est::AdaptiveReducedOrderObserverParams, ModelBlock, InjectionBlock, AdaptationBlock, FreezeBlock, ProjectionBlock> {};
template <>
struct KindSchema<est::FullOrderObserverParams>
    : ObserverKindSchema<est::FullOrderObserverParams, ModelBlock, InjectionBlock, PositionFilterBlock, AdaptationBlock, FreezeBlock,
                         ProjectionBlock> {};
template <>
struct KindSchema<est::GradientObserverParams>
    : ObserverKindSchema<est::GradientObserverParams, ModelBlock, InjectionBlock, FreezeBlock, ProjectionBlock, GradientBlock> {};
template <>
struct KindSchema<est::FilteredFullOrderObserverParams>
    : ObserverKindSchema<est::FilteredFullOrderObserverParams, ModelBlock, InjectionBlock, PositionFilterBlock, AdaptationBlock,
                         FreezeBlock, ProjectionBlock, RobustBlock> {};
template <>
struct KindSchema<est::ExtendedKalmanFilterParams>
    : ObserverKindSchema<est::ExtendedKalmanFilterParams, ModelBlock, FreezeBlock, ProjectionBlock, KalmanBlock> {};
template <>
struct KindSchema<est::UnscentedKalmanFilterParams>
    : ObserverKindSchema<est::UnscentedKalmanFilterParams, ModelBlock, FreezeBlock, ProjectionBlock, KalmanBlock> {};

}  // namespace epclutch::io::schema
