// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the two fits of `epclutch identify` share (identify.cpp: the load of Appendix A;
// identify_model.cpp: any keys from several logs): internal to the application floor.
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"

namespace epclutch::app::identify_parts {

//! The fit's Euler step: > 0, at most the log's period and dividing it (InputError naming --step).
void check_step(double step, const Log& log);

//! The diagnosis of the residuals of a fit (the rows of every log, `starts` where each begins)
//! against the logs' sensor noise (`given` > 0, else estimated from the logs), and where the
//! model does not explain them, the candidates not fitted ranked at the fitted model and the
//! warning naming the --fit that would add the best.
ModelCheck check_model(const std::vector<double>& residuals, const std::vector<std::size_t>& starts, const std::vector<Log>& logs, double given,
                       const plant::PlantParams& fitted, const plant::ValveSetParams& valves, const std::vector<std::string>& fitted_keys,
                       double offset, double step, const std::string& fit_option);

//! fit.json's fields of the check: residual_rms_m, sensor_noise_m, ..., model_explains_log,
//! warning, suggested_keys.
void add_check(Record& j, const ModelCheck& c);

//! Whose 95 % interval fit.json gives for each key of a --fit, and why: the bootstrap's where it
//! is run and trusted; else a profile's where it does not agree with the Jacobian's (the cost
//! not quadratic over the interval); else the Jacobian's.
struct Trust {
  std::vector<std::string> source;  //!< per parameter: "jacobian", "bootstrap" or "profile"
  std::string why;
};
Trust trust(const ModelIdentifyOutput& r);

//! fit.json's parameters (each with its intervals and their source), intervals, intervals_why,
//! the bootstrap's and the profile's summaries, correlated, correlation, poorly_determined.
//! Fills r.intervals and r.intervals_why.
void add_parameters(Record& j, ModelIdentifyOutput& r);

//! profile.csv: key, value, cost, cost_rise, threshold, ok per point of each profile.
std::string profile_csv(const std::vector<identification::CostProfile>& profiles);

//! load.csv: the fitted load over the stroke with its 95 % band from the weights' covariance and
//! the start's load; "" where no weight is fitted or the load is the exponential.
std::string load_band_csv(const plant::PlantParams& start, const plant::PlantParams& fitted, const ModelIdentifyOutput& r);

}  // namespace epclutch::app::identify_parts
