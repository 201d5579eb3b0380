// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Metrics of a run (CONTRACT.md metrics.json), computed once, here, from the trace.

#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "epclutch/sim/simulation.hpp"

namespace epclutch::sim {

using MetricValue = std::variant<double, long, std::vector<double>>;

//! An estimate this far from the position has lost the piston (metric longest_estimate_loss_s) [m].
inline constexpr double kLostEstimateDistance = 5e-3;
//! The metric is written only when such a stretch lasted this long (a start from far-off
//! estimates passes in a few tens of milliseconds) [s].
inline constexpr double kLostEstimateReport = 0.1;

//! The record of a run's metrics: an ordered, flat set of named values, what metrics.json, a
//! campaign's runs.csv row and Python's dict are written from (and what `compare` reads back).
//! A run's metrics are a struct (RunMetrics, ObserveMetrics) walked into it.
struct Metrics {
  std::vector<std::pair<std::string, MetricValue>> items;
  void set(const std::string& key, MetricValue v);
  const MetricValue* find(const std::string& key) const noexcept;
  double number(const std::string& key) const;  //!< a double or long metric as double; throws if absent
};

namespace detail {
//! A metric to the walk's f(key, value), value nullptr where it does not apply to the run.
template <class F, class T>
void metric(F& f, const char* key, const T& v) {
  const MetricValue x(v);
  f(key, &x);
}
template <class F, class T>
void metric(F& f, const char* key, const std::optional<T>& v) {
  if (v) {
    metric(f, key, *v);
  } else {
    f(key, static_cast<const MetricValue*>(nullptr));
  }
}
//! The record of a metrics struct: its walk, in order, the absent ones left out.
template <class M>
Metrics record_of(const M& m) {
  Metrics r;
  m.walk([&](const char* key, const MetricValue* v) {
    if (v != nullptr) r.items.emplace_back(key, *v);
  });
  return r;
}
}  // namespace detail

//! The metrics of a simulate or replay run (CONTRACT.md metrics.json), in the order written;
//! an optional one is present only where it applies (compute_metrics, run_metrics say when).
struct RunMetrics {
  double duration_s = 0.0;
  long samples = 0;
  std::optional<double> mean_abs_position_error_m, max_abs_position_error_m;  //!< |y - ref| (with a reference)
  std::optional<long> steps;                                                 //!< reference steps
  std::optional<double> reach_time_mean_s, reach_time_max_s;                  //!< over the reached steps
  std::optional<long> unreached_steps;
  std::optional<double> settle_time_mean_s;                                  //!< over the settled steps
  std::optional<long> unsettled_steps;
  std::optional<double> steady_state_error_mean_m;                           //!< engagement steps
  std::optional<double> engagement_steps_meeting_requirement;                //!< share meeting the requirement (2.2.1)
  std::optional<double> steps_meeting_requirement;                           //!< share of the judged steps
  std::optional<long> steps_failing_requirement;                             //!< judged steps that fail it
  std::optional<long> requirement_met;                                       //!< 1: every judged step and the openings per second
  long input_switches = 0;
  long valve_openings = 0;
  std::optional<double> valve_openings_per_s;
  std::optional<long> controller_switches;                                   //!< local/global changes
  std::optional<double> mean_abs_pressure_error_pa, max_abs_pressure_error_pa;  //!< an observer in the loop
  std::optional<std::vector<double>> theta_hat_final;
  std::optional<double> d_hat_final;
  std::optional<double> longest_estimate_loss_s;
  double wall_time_s = 0.0;
  double realtime_factor = 0.0;
  std::optional<double> floor_mean_abs_position_error_m, floor_ratio;        //!< run_metrics, with a reference
  std::optional<long> fault;                                                 //!< run_metrics, with [faults]
  std::optional<double> fault_time_s, fault_detection_delay_s;

  //! f(key, const MetricValue*) for each metric, in the order of metrics.json (nullptr: absent).
  template <class F>
  void walk(F&& f) const {
    using detail::metric;
    metric(f, "duration_s", duration_s);
    metric(f, "samples", samples);
    metric(f, "mean_abs_position_error_m", mean_abs_position_error_m);
    metric(f, "max_abs_position_error_m", max_abs_position_error_m);
    metric(f, "steps", steps);
    metric(f, "reach_time_mean_s", reach_time_mean_s);
    metric(f, "reach_time_max_s", reach_time_max_s);
    metric(f, "unreached_steps", unreached_steps);
    metric(f, "settle_time_mean_s", settle_time_mean_s);
    metric(f, "unsettled_steps", unsettled_steps);
    metric(f, "steady_state_error_mean_m", steady_state_error_mean_m);
    metric(f, "engagement_steps_meeting_requirement", engagement_steps_meeting_requirement);
    metric(f, "steps_meeting_requirement", steps_meeting_requirement);
    metric(f, "steps_failing_requirement", steps_failing_requirement);
    metric(f, "requirement_met", requirement_met);
    metric(f, "input_switches", input_switches);
    metric(f, "valve_openings", valve_openings);
    metric(f, "valve_openings_per_s", valve_openings_per_s);
    metric(f, "controller_switches", controller_switches);
    metric(f, "mean_abs_pressure_error_pa", mean_abs_pressure_error_pa);
    metric(f, "max_abs_pressure_error_pa", max_abs_pressure_error_pa);
    metric(f, "theta_hat_final", theta_hat_final);
    metric(f, "d_hat_final", d_hat_final);
    metric(f, "longest_estimate_loss_s", longest_estimate_loss_s);
    metric(f, "wall_time_s", wall_time_s);
    metric(f, "realtime_factor", realtime_factor);
    metric(f, "floor_mean_abs_position_error_m", floor_mean_abs_position_error_m);
    metric(f, "floor_ratio", floor_ratio);
    metric(f, "fault", fault);
    metric(f, "fault_time_s", fault_time_s);
    metric(f, "fault_detection_delay_s", fault_detection_delay_s);
  }
  Metrics record() const { return detail::record_of(*this); }
};

//! Per reference step (every change of the reference; the initial hold is not a step).
struct StepResponse {
  double t_start = 0.0;      //!< time of the reference change [s]
  double t_end = 0.0;        //!< end of the hold (next change or end of run) [s]
  double from = 0.0;         //!< the set point before (the position, for a first step) [m]
  double ref = 0.0;          //!< set point [m]
  double tolerance = 0.0;    //!< tolerance band: engage or other [m]
  bool in_zone = false;      //!< set point inside the engagement zone
  bool reached = false;      //!< |y - ref| fell within tolerance during the hold
  double reach_time = 0.0;   //!< first time within tolerance, from t_start [s]
  bool settled = false;      //!< within tolerance at the end of the hold
  double settle_time = 0.0;  //!< from t_start until it stays within tolerance to the end [s]
  double steady_error = 0.0; //!< mean |y - ref| over the last 100 ms of the hold [m]
  double overshoot = 0.0;    //!< largest excursion past the set point, away from `from` [m]
  long openings = -1;        //!< valve openings during the hold (-1: the trace has no duties)
  double pressure_error = -1.0;  //!< largest |p_a_hat - p_a| during the hold [Pa] (-1: no estimate)
  // the requirement (MetricsSettings)
  bool judged = false;           //!< the requirement judges this step
  double required_reach_time = 0.0;  //!< [s]
  const char* failed = nullptr;  //!< the first criterion it fails (nullptr: it meets the requirement)
  bool meets() const noexcept { return failed == nullptr; }
};

//! The step responses of a trace with columns t_s, ref_m, y_m (true position), each judged
//! against the requirement: reached within its required reach time, a steady-state error under
//! its band, and, where the trace has them, overshoot, valve openings (u_supply, u_exhaust) and
//! pressure error (p_a_pa, p_a_hat_pa) within their bounds. `failed` names the first one missed:
//! "reach", "steady-state", "overshoot", "openings", "pressure".
std::vector<StepResponse> step_responses(const MetricsSettings& s, const Trace& t);

//! Metrics of a simulate/replay run: duration, samples; with a reference the position errors,
//! reach and settle times, unsettled steps, steady-state error in the engagement zone and the
//! share of engagement steps meeting 2.2.1 (reach within 0.1 s, steady-state error under the
//! engagement tolerance); input switches, valve openings, controller switches (local/global
//! changes, ignoring deadband samples); wall time and real-time factor.
//! With an observer in the loop also its pressure-estimate errors and final parameters.
RunMetrics compute_metrics(const MetricsSettings& s, const SimulationResult& r);

//! compute_metrics plus, with a reference, the physical floor of the same scenario
//! (floor_mean_abs_position_error_m) and floor_ratio = achieved / floor.
RunMetrics run_metrics(const SimulationConfig& c, const SimulationResult& r);
//! The same with the floor given (a campaign computes it once per distinct plant and reference).
RunMetrics run_metrics(const SimulationConfig& c, const SimulationResult& r, double floor_mean_abs_error);

}  // namespace epclutch::sim
