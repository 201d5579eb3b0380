// SPDX-License-Identifier: Apache-2.0
#include "epclutch/sim/bound.hpp"

#include <cmath>

namespace epclutch::sim {

plant::PlantState rest_state(const plant::PlantParams& p, double y) {
  const auto& c = p.chamber;
  const double pa = (p.load.force(y) + (c.area_b + c.area_rod) * c.ambient_pressure) / c.area_a;
  return {y, 0.0, std::max(pa, c.ambient_pressure), c.ambient_pressure, 0.0};
}

namespace {
//! One step: integrate with the valve towards `to` fully open from t = 0 until within tolerance.
void bound_step(const SimulationConfig& c, StepBound& st) {
  plant::Plant plant(c.plant, c.integrator);
  plant.reset(rest_state(c.plant, st.from));
  plant::ValveDriver driver(c.valves);
  const ValveCommand open = st.to > st.from ? ValveCommand{1.0, 0.0} : ValveCommand{0.0, 1.0};
  driver.command(0.0, open);
  const double dt = c.integrator.step;
  const long n = std::lround(st.hold / dt);
  double integral = 0.0;
  double e_prev = std::abs(st.from - st.to);
  if (e_prev <= st.tolerance) {
    st.reached = true;
    return;
  }
  for (long j = 0; j < n; ++j) {
    const double t = static_cast<double>(j) * dt;
    if (plant.step(driver.applied(t, 0.5 * dt)) != Status::Ok) break;
    const double e = std::abs(plant.state().y - st.to);
    if (e <= st.tolerance) {
      // the crossing inside the step, linearly: the error integral and the time up to it
      const double frac = (e_prev - st.tolerance) / std::max(e_prev - e, 1e-300);
      integral += 0.5 * (e_prev + st.tolerance) * frac * dt;
      st.reached = true;
      st.reach_time = t + frac * dt;
      st.error_integral = integral;
      return;
    }
    integral += 0.5 * (e_prev + e) * dt;  // trapezoid
    e_prev = e;
  }
  st.reach_time = st.hold;
  st.error_integral = integral;
}
}  // namespace

Bound physical_floor(const SimulationConfig& c) {
  Bound b;
  b.duration = c.duration;
  if (!c.reference) return b;
  const auto& r = *c.reference;
  // the changes of one cycle, each computed once (the cycles repeat exactly)
  std::vector<StepBound> cycle;
  const std::size_t m = r.times.size();
  for (std::size_t i = 0; i < m; ++i) {
    const double prev = i == 0 ? r.values.back() : r.values[i - 1];
    if (r.values[i] == prev) continue;
    StepBound st;
    st.t_start = r.times[i];
    st.from = prev;
    st.to = r.values[i];
    st.hold = (i + 1 < m ? r.times[i + 1] : r.length) - r.times[i];
    st.tolerance = c.metrics.tolerance(st.to);
    bound_step(c, st);
    cycle.push_back(st);
  }
  // the very first cycle starts from the plant's initial position, not from the last set point;
  // a cycle that starts on the set point it ends with has no step at t = 0, but its first cycle
  // has one where that set point is not the initial position
  const double y0 = c.plant.initial_position;
  double total = 0.0;
  if (m > 0 && r.times[0] == 0.0 && r.values[0] == r.values.back() && r.values[0] != y0) {
    StepBound st;
    st.from = y0;
    st.to = r.values[0];
    st.hold = m > 1 ? r.times[1] : r.length;
    st.tolerance = c.metrics.tolerance(st.to);
    bound_step(c, st);
    total += st.error_integral;
    b.steps.push_back(st);
  }
  for (int k = 0; k < r.repeat; ++k) {
    for (std::size_t i = 0; i < cycle.size(); ++i) {
      StepBound st = cycle[i];
      if (k == 0 && st.t_start == 0.0) {
        if (st.to == y0) continue;  // starts on its set point
        st.from = y0;
        bound_step(c, st);
      }
      st.t_start += k * r.length;
      if (st.t_start >= c.duration) break;
      total += st.error_integral;
      b.steps.push_back(st);
    }
  }
  b.floor_mean_abs_error = c.duration > 0.0 ? total / c.duration : 0.0;
  return b;
}

}  // namespace epclutch::sim
