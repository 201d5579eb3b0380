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

}  // namespace epclutch::app::identify_parts
