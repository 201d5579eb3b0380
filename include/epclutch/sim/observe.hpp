#pragma once
//! Running an observer over a recorded or generated log (`epclutch observe`, Chapter 5).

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

//! Metrics of an observer run: pressure errors |p_A_hat - p_A| (Table 5.3) over [t0, t1] when the
//! log has p_a_pa, velocity errors when it has v_m_s, final parameter estimates, rejections,
//! wall time and real-time factor.
Metrics observe_metrics(const ObserveResult& r, double t0, double t1);

}  // namespace epclutch::sim
