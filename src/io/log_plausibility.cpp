// SPDX-License-Identifier: Apache-2.0
// Whether a log is plausible for the models (sample period, units of position, time and
// pressure, ranges): the checks `observe` and `identify` make before they run.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::io {

std::vector<LogProblem> log_problems(const sim::Log& log, const plant::PlantParams* model) {
  std::vector<LogProblem> out;
  auto add = [&out](const char* column, std::string why) { out.push_back({column, std::move(why)}); };
  // time: the models are made for 0.1 ms to 10 ms samples (the thesis logs at 1 ms)
  const double period = log.period;
  if (!(period >= kMinLogPeriod * (1 - 1e-9) && period <= kMaxLogPeriod * (1 + 1e-9))) {
    std::string why = fmt::format("the sample period {} s is outside the {} to {} s the model is made for", engineering(period),
                                  engineering(kMinLogPeriod), engineering(kMaxLogPeriod));
    if (period >= 1e3 * kMinLogPeriod && period <= 1e3 * kMaxLogPeriod) {
      why += "; t_s looks like milliseconds: give seconds (--scale t_s=1e-3, or a units row)";
    } else if (period >= 1e6 * kMinLogPeriod && period <= 1e6 * kMaxLogPeriod) {
      why += "; t_s looks like microseconds: give seconds (--scale t_s=1e-6, or a units row)";
    }
    add("t_s", why);
  }
  if (!log.t.empty() && log.t.back() - log.t.front() > kMaxLogDuration) {
    add("t_s", fmt::format("the log spans {} s, more than {} s: split it", engineering(log.t.back() - log.t.front()),
                           engineering(kMaxLogDuration)));
  }
  auto range = [](const std::vector<double>& v) {
    double lo = v.front(), hi = v.front();
    for (const double x : v) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    return std::pair{lo, hi};
  };
  if (model != nullptr && !log.y.empty()) {
    // the position within the stroke, with a tenth of it for the sensor's noise and offset; a few
    // glitches are the observer's to reject, more than 1 % are not a glitch
    const double s = model->stroke, lo = -0.1 * s, hi = 1.1 * s;
    std::size_t outside = 0;
    for (const double y : log.y) outside += (y < lo || y > hi) ? 1 : 0;
    if (outside > log.y.size() / 100) {
      const auto [ymin, ymax] = range(log.y);
      std::string why = fmt::format("{} of {} positions lie outside the stroke [0, {}] m of the model (the log spans {} to {} m)", outside,
                                    log.y.size(), engineering(s), engineering(ymin), engineering(ymax));
      if (ymin >= 1e3 * lo && ymax <= 1e3 * hi) why += "; the position looks like millimetres: give metres (--scale y_m=1e-3, or a units row)";
      add("y_m", why);
    }
  }
  if (model != nullptr && !log.p_a.empty()) {
    const double ps = model->flow.supply_pressure, p0 = model->chamber.ambient_pressure;
    const auto [pmin, pmax] = range(log.p_a);
    if (pmax > 1.2 * ps || pmin < 0.0 || pmin < 0.5 * p0) {
      std::string why = fmt::format("the pressure spans {} to {} Pa; absolute pressures in [{}, {}] Pa (ambient to 1.2 P_S) are expected",
                                    engineering(pmin), engineering(pmax), engineering(0.5 * p0), engineering(1.2 * ps));
      if (pmin >= 0.0 && pmax <= 1.2 * ps / 1e5 && pmax > 0.0) {
        why += "; p_a_pa looks like bar: give pascals (--scale p_a_pa=1e5, or a units row)";
      } else if (pmin >= 0.0 && pmax <= 1.2 * ps / 1e3 && pmax > 0.0) {
        why += "; p_a_pa looks like kPa: give pascals (--scale p_a_pa=1e3, or a units row)";
      } else if (pmin < 0.5 * p0 && pmax <= 1.2 * ps - p0 * 0.5) {
        why += fmt::format("; p_a_pa looks like gauge pressure: give absolute pressure (--gauge p_a_pa adds the atmosphere, "
                           "101325 Pa; a units row in bar(g) says so; or --offset p_a_pa={:g} for the model's ambient)", p0);
      }
      add("p_a_pa", why);
    }
  }
  if (!log.v.empty()) {
    const auto [vmin, vmax] = range(log.v);
    if (std::max(-vmin, vmax) > kMaxLogSpeed) {
      std::string why = fmt::format("the velocity reaches {} m/s, more than the {} m/s a clutch piston moves", engineering(std::max(-vmin, vmax)),
                                    engineering(kMaxLogSpeed));
      if (std::max(-vmin, vmax) <= 1e3 * kMaxLogSpeed) why += "; v_m_s looks like mm/s: give m/s (--scale v_m_s=1e-3, or a units row)";
      add("v_m_s", why);
    }
  }
  return out;
}

void check_log_plausible(const sim::Log& log, const std::string& file, const plant::PlantParams* model) {
  const auto problems = log_problems(log, model);
  if (problems.empty()) return;
  std::string msg = problems.size() == 1 ? "" : fmt::format("{} problems: ", problems.size());
  for (std::size_t i = 0; i < problems.size(); ++i) {
    msg += (i > 0 ? "; and " : "") + (i > 0 ? problems[i].column + ": " : std::string()) + problems[i].why;
  }
  throw InputError(file, 0, 0, problems.front().column, msg);
}

}  // namespace epclutch::io
