// SPDX-License-Identifier: Apache-2.0
#pragma once
// The simulation inside the fits (load_fit.cpp, model_fit.cpp): the valve openings of a log, the
// load force for ceres::Jet, and the explicit-Euler run over the log for any scalar of the state
// and of the model's parameters. Internal to the identification floor.

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "epclutch/log.hpp"
#include "epclutch/physics/valve_flow.hpp"
#include "epclutch/plant/model.hpp"
#include "epclutch/plant/valves.hpp"

namespace epclutch::identification::detail {

//! The mean valve openings at every Euler step of the log: the duties held per row, through the
//! valves' transport delays and (3.19)/(3.20). They do not depend on theta: computed once.
//! Where a valve's delay is fitted (`shift_*`), its openings are those without the delay, and the
//! run shifts them by the delay (`shifted`).
struct Openings {
  std::vector<double> supply, exhaust;
  int per_row = 1;
  bool shift_supply = false, shift_exhaust = false;
  double before_supply = 0.0, before_exhaust = 0.0;  //!< the openings before the log (duty 0)
};

//! `free_supply` / `free_exhaust`: that valve's openings without its delay (the delay is fitted).
inline Openings openings(const plant::PlantParams& p, const plant::ValveSetParams& valves, const Log& log, double step, bool free_supply = false,
                         bool free_exhaust = false) {
  Openings o;
  o.per_row = std::max(1, static_cast<int>(std::lround(log.period / step)));
  plant::ValveSetParams v = valves;
  if (free_supply) v.supply_delay = 0.0;
  if (free_exhaust) v.exhaust_delay = 0.0;
  o.shift_supply = free_supply;
  o.shift_exhaust = free_exhaust;
  o.before_supply = physics::mean_valve_opening(0.0, p.flow.duty_start_supply, p.flow.duty_full_supply);
  o.before_exhaust = physics::mean_valve_opening(0.0, p.flow.duty_start_exhaust, p.flow.duty_full_exhaust);
  plant::ValveDriver driver(v);
  const std::size_t n = log.t.size() * static_cast<std::size_t>(o.per_row);
  o.supply.reserve(n);
  o.exhaust.reserve(n);
  const auto& f = p.flow;
  for (std::size_t k = 0; k < log.t.size(); ++k) {
    const double tk = static_cast<double>(k) * log.period;
    driver.command(tk, log.u[k]);
    for (int j = 0; j < o.per_row; ++j) {
      const auto d = driver.applied(tk + j * step, 0.5 * step);
      o.supply.push_back(physics::mean_valve_opening(d.supply, f.duty_start_supply, f.duty_full_supply));
      o.exhaust.push_back(physics::mean_valve_opening(d.exhaust, f.duty_start_exhaust, f.duty_full_exhaust));
    }
  }
  return o;
}

//! f_l(y) = phi(y)^T theta (A.14). For ceres::Jet the basis is evaluated once in doubles and
//! the derivative assembled by the chain rule, df = phi^T dtheta + (phi'^T theta) dy: the same
//! value and derivatives as the Jet polynomial, at a fraction of its cost.
inline double fit_load_force(const physics::LoadBasis& b, const double& y, const double* th) { return physics::load_force(b, y, th); }

template <int N>
ceres::Jet<double, N> fit_load_force(const physics::LoadBasis& b, const ceres::Jet<double, N>& y, const ceres::Jet<double, N>* th) {
  ceres::Jet<double, N> f(0.0);
  double slope = 0.0;
  for (int i = 0; i < b.size(); ++i) {
    const double phi = b.spline(i).value(y.a);
    f.a += th[i].a * phi;
    f.v += phi * th[i].v;
    slope += b.spline(i).slope(y.a) * th[i].a;
  }
  f.v += slope * y.v;
  return f;
}

inline double value_of(double x) { return x; }
template <int N>
double value_of(const ceres::Jet<double, N>& x) {
  return x.a;
}

//! A fitted delay's command: the delay-free openings `a` at step i - `steps`, linear between the
//! steps (`before` ahead of the log). On whole steps it is the plant's delay line (an event due
//! at t + d acts from the first step within half a step of it); between them it makes the
//! positions differentiable in the delay.
template <class T>
T shifted(const std::vector<double>& a, double before, std::size_t i, const T& steps) {
  const T pos = T(static_cast<double>(i)) - steps;
  const double whole = std::floor(value_of(pos));
  const T f = pos - T(whole);
  const auto at = [&](double j) { return j < 0.0 ? before : a[std::min(a.size() - 1, static_cast<std::size_t>(j))]; };
  return T(at(whole)) * (T(1.0) - f) + T(at(whole + 1.0)) * f;
}

//! The simulation inside the fit, for any scalar (double or ceres::Jet): explicit Euler at the
//! step, end stops, (A.24) start, re-initialisation of the position at each partition start.
//! y(t_k) and p_A(t_k) are written before row k's interval is integrated.
//! `offset` is the sensor's constant offset b (y_meas = y + b; 0 unless it is fitted): the start
//! and the re-initialisations take y_meas - b. `delay_steps`: the fitted delays of the supply and
//! the exhaust valve in steps, where `o` shifts them.
template <class T, class S>
void run(const plant::PlantParamsT<S>& p, const Openings& o, const Log& log, double step, int partitions, const T* theta,
         std::size_t rows, T* y_out, T* pa_out, const T& offset = T(0.0), const T* delay_steps = nullptr) {
  const auto& c = p.chamber;
  plant::PlantStateT<T> x{T(log.y[0]) - offset, T(0.0), T(c.ambient_pressure), T(c.ambient_pressure), T(0.0)};  // (A.24)
  const std::size_t part = std::max<std::size_t>(1, rows / static_cast<std::size_t>(std::max(1, partitions)));
  const T shift_supply = delay_steps != nullptr ? delay_steps[0] : T(0.0), shift_exhaust = delay_steps != nullptr ? delay_steps[1] : T(0.0);
  for (std::size_t k = 0; k < rows; ++k) {
    if (partitions > 1 && k > 0 && k % part == 0) x.y = T(log.y[k]) - offset;  // partitioned ballistic: measured position, the rest carried
    y_out[k] = x.y;
    if (pa_out != nullptr) pa_out[k] = x.p_a;
    for (int j = 0; j < o.per_row; ++j) {
      const std::size_t i = k * static_cast<std::size_t>(o.per_row) + static_cast<std::size_t>(j);
      const T us = o.shift_supply ? shifted(o.supply, o.before_supply, i, shift_supply) : T(o.supply[i]);
      const T ue = o.shift_exhaust ? shifted(o.exhaust, o.before_exhaust, i, shift_exhaust) : T(o.exhaust[i]);
      const auto d = plant::plant_derivative_with_force(p, x, us, ue, fit_load_force(p.load.basis, x.y, theta));
      x = x + step * d;
      plant::apply_end_stops(x, p.stroke);
    }
  }
}

}  // namespace epclutch::identification::detail
