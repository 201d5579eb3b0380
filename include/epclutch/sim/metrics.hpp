#pragma once
//! Metrics of a run (CONTRACT.md metrics.json), computed once, here, from the trace.

#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "epclutch/sim/simulation.hpp"

namespace epclutch::sim {

using MetricValue = std::variant<double, long, std::vector<double>>;

//! An ordered, flat set of named values.
//! An estimate this far from the position has lost the piston (metric longest_estimate_loss_s) [m].
inline constexpr double kLostEstimateDistance = 5e-3;
//! The metric is written only when such a stretch lasted this long (a start from far-off
//! estimates passes in a few tens of milliseconds) [s].
inline constexpr double kLostEstimateReport = 0.1;

struct Metrics {
  std::vector<std::pair<std::string, MetricValue>> items;
  void set(const std::string& key, MetricValue v);
  const MetricValue* find(const std::string& key) const noexcept;
  double number(const std::string& key) const;  //!< a double or long metric as double; throws if absent
};

//! Per reference step (every change of the reference; the initial hold is not a step).
struct StepResponse {
  double t_start = 0.0;      //!< time of the reference change [s]
  double t_end = 0.0;        //!< end of the hold (next change or end of run) [s]
  double ref = 0.0;          //!< set point [m]
  double tolerance = 0.0;    //!< tolerance band: engage or other [m]
  bool in_zone = false;      //!< set point inside the engagement zone
  bool reached = false;      //!< |y - ref| fell within tolerance during the hold
  double reach_time = 0.0;   //!< first time within tolerance, from t_start [s]
  bool settled = false;      //!< within tolerance at the end of the hold
  double settle_time = 0.0;  //!< from t_start until it stays within tolerance to the end [s]
  double steady_error = 0.0; //!< mean |y - ref| over the last 100 ms of the hold [m]
};

//! The step responses of a trace with columns t_s, ref_m, y_m (true position).
std::vector<StepResponse> step_responses(const MetricsSettings& s, const Trace& t);

//! Metrics of a simulate/replay run: duration, samples; with a reference the position errors,
//! reach and settle times, unsettled steps, steady-state error in the engagement zone and the
//! share of engagement steps meeting 2.2.1 (reach within 0.1 s, steady-state error under the
//! engagement tolerance); input switches, valve openings, controller switches (local/global
//! changes, ignoring deadband samples); wall time and real-time factor.
//! With an observer in the loop also its pressure-estimate errors and final parameters.
Metrics compute_metrics(const MetricsSettings& s, const SimulationResult& r);

//! compute_metrics plus, with a reference, the physical floor of the same scenario
//! (floor_mean_abs_position_error_m) and floor_ratio = achieved / floor.
Metrics run_metrics(const SimulationConfig& c, const SimulationResult& r);
//! The same with the floor given (a campaign computes it once per distinct plant and reference).
Metrics run_metrics(const SimulationConfig& c, const SimulationResult& r, double floor_mean_abs_error);

}  // namespace epclutch::sim
