// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Running an observer over a recorded or generated log (`epclutch observe`, Chapter 5).

#include <optional>
#include <vector>

#include "epclutch/estimation/estimators.hpp"
#include "epclutch/log.hpp"
#include "epclutch/sim/metrics.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::sim {

//! The log type lives on the ground floor (signals.hpp); the name sim::Log stays.
using Log = ::epclutch::Log;

struct ObserveResult {
  Trace trace;
  Status status = Status::Ok;
  double fail_time = 0.0;
  long rejected = 0;         //!< measurements rejected (NaN or outside the stops)
  double wall_time = 0.0;    //!< [s]
};

//! Runs the observer over every row of the log.
ObserveResult observe(const estimation::ObserverParams& p, const Log& log);

//! The metrics of an observer run (metrics.json of observe), in the order written; an optional
//! one is present only where it applies.
struct ObserveMetrics {
  double duration_s = 0.0;
  long samples = 0;
  std::optional<double> mean_abs_pressure_error_pa, max_abs_pressure_error_pa;      //!< the log has p_a_pa
  std::optional<double> mean_abs_velocity_error_m_s, max_abs_velocity_error_m_s;    //!< the log has v_m_s
  std::optional<std::vector<double>> error_window_s;                              //!< [t0, t1] within the log
  std::vector<double> theta_hat_final;
  std::optional<double> d_hat_final, f_hat_final;
  long rejected_measurements = 0;
  double wall_time_s = 0.0;
  double realtime_factor = 0.0;

  //! f(key, const MetricValue*) for each metric, in the order of metrics.json (nullptr: absent).
  template <class F>
  void walk(F&& f) const {
    using detail::metric;
    metric(f, "duration_s", duration_s);
    metric(f, "samples", samples);
    metric(f, "mean_abs_pressure_error_pa", mean_abs_pressure_error_pa);
    metric(f, "max_abs_pressure_error_pa", max_abs_pressure_error_pa);
    metric(f, "mean_abs_velocity_error_m_s", mean_abs_velocity_error_m_s);
    metric(f, "max_abs_velocity_error_m_s", max_abs_velocity_error_m_s);
    metric(f, "error_window_s", error_window_s);
    metric(f, "theta_hat_final", theta_hat_final);
    metric(f, "d_hat_final", d_hat_final);
    metric(f, "f_hat_final", f_hat_final);
    metric(f, "rejected_measurements", rejected_measurements);
    metric(f, "wall_time_s", wall_time_s);
    metric(f, "realtime_factor", realtime_factor);
  }
  Metrics record() const { return detail::record_of(*this); }
};

//! Metrics of an observer run: pressure errors |p_A_hat - p_A| (Table 5.3) over [t0, t1] when the
//! log has p_a_pa, velocity errors when it has v_m_s, final parameter estimates, rejections,
//! wall time and real-time factor.
ObserveMetrics observe_metrics(const ObserveResult& r, double t0, double t1);

}  // namespace epclutch::sim
