// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The estimators that are not observers: the sensors themselves (kind "none": the last finite
//! position reading, the measured pressure and, for a controller that decides on the state, the
//! velocity filter of 4.1.1: full-state feedback of Chapter 4), and the plant's true state (kind
//! "true-state": the reference run the estimators are measured against, simulation only).

#include <cmath>
#include <string_view>

#include "epclutch/estimation/velocity_filter.hpp"
#include "epclutch/plant/model.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::estimation {

class SensorFeedback;
class TrueStateFeedback;

//! x3 = p_A V(y) with the control model's chamber V(y) = V_0 + A y (4.1.1).
struct ChamberVolume {
  double volume0 = 0.148e-3;  //!< V_0 [m^3]
  double area = 12.3e-3;      //!< A [m^2]
  double at(double y) const noexcept { return volume0 + area * y; }
};

struct SensorFeedbackParams {
  static constexpr std::string_view kName = "none";
  template <class T>
  using Kind = SensorFeedback;
  double initial_position = 0.0;   //!< held until the first finite reading [m]
  bool velocity = false;           //!< run the velocity filter (the controller decides on the state)
  double velocity_filter_pole = 40.0;  //!< [rad/s] (4.1.1)
  double sample_period = 1e-3;     //!< [s]
  ChamberVolume volume{};          //!< the controller's x3 convention
};

//! The sensors: y = the last finite reading (a NaN reading is held over), v from the velocity
//! filter, p_A measured, x3 = p_A V(y).
class SensorFeedback {
 public:
  using Params = SensorFeedbackParams;
  explicit SensorFeedback(const Params& p) noexcept
      : p_(p), filter_(p.velocity_filter_pole, p.sample_period), y_(p.initial_position) {}

  StateEstimate estimate(const Measurement& m, const plant::PlantState*) noexcept {
    if (std::isfinite(m.y)) y_ = m.y;
    e_.y = y_;
    if (p_.velocity) {
      e_.v = filter_.update(y_);
      e_.p_a = m.has_pressure ? m.p_a : 0.0;
      e_.x3 = e_.p_a * p_.volume.at(y_);
    }
    return e_;
  }
  Status update(const Measurement&, const ValveCommand&) noexcept { return Status::Ok; }
  //! With the velocity filter: v_hat_m_s.
  int columns(const char** names) const noexcept {
    if (!p_.velocity) return 0;
    names[0] = "v_hat_m_s";
    return 1;
  }
  void record(double* out) const noexcept {
    if (p_.velocity) out[0] = e_.v;
  }

 private:
  Params p_;
  VelocityFilter filter_;
  double y_ = 0.0;
  StateEstimate e_{};
};

struct TrueStateParams {
  static constexpr std::string_view kName = "true-state";
  template <class T>
  using Kind = TrueStateFeedback;
  ChamberVolume volume{};  //!< the controller's x3 convention
};

//! The plant's state as the estimate (simulation only: the loop passes it).
class TrueStateFeedback {
 public:
  using Params = TrueStateParams;
  explicit TrueStateFeedback(const Params& p) noexcept : p_(p) {}
  StateEstimate estimate(const Measurement&, const plant::PlantState* x) noexcept {
    if (x != nullptr) {
      e_.y = x->y;
      e_.v = x->v;
      e_.p_a = x->p_a;
      e_.p_b = x->p_b;
      e_.z = x->z;
      e_.x3 = x->p_a * p_.volume.at(x->y);
    }
    return e_;
  }
  Status update(const Measurement&, const ValveCommand&) noexcept { return Status::Ok; }
  int columns(const char** names) const noexcept {
    names[0] = "v_hat_m_s";
    return 1;
  }
  void record(double* out) const noexcept { out[0] = e_.v; }

 private:
  Params p_;
  StateEstimate e_{};
};

}  // namespace epclutch::estimation
