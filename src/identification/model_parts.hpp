// SPDX-License-Identifier: Apache-2.0
#pragma once
// The machinery of the identification of any parameter (model_fit.cpp: the fit; model_check.cpp:
// the residuals' check, the ranking of what is missing, the bootstrap): the keys' members in a
// model of any scalar, the residuals of a log, the problem's blocks, the solver within the boxes.
// Internal to the identification floor.

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <functional>
#include <string>
#include <thread>
#include <string_view>
#include <vector>

#include "epclutch/identification/model_fit.hpp"
#include "epclutch/parallel.hpp"
#include "fit_simulation.hpp"

namespace epclutch::identification::model_parts {

constexpr int kMaxParameters = 8;

//! The member of a key in a model of any scalar, const or not (nullptr for the weights and the
//! offset).
template <class P>
auto member(P& p, std::string_view key) -> decltype(&p.mass) {
  if (key == "plant.coulomb_friction_n") return &p.friction.coulomb;
  if (key == "plant.viscous_damping") return &p.friction.viscous;
  if (key == "plant.asperity_stiffness") return &p.friction.stiffness;
  if (key == "plant.deflection_damping") return &p.friction.deflection_damping;
  if (key == "plant.conductance_supply") return &p.flow.conductance_supply;
  if (key == "plant.conductance_exhaust") return &p.flow.conductance_exhaust;
  if (key == "plant.conductance_restriction") return &p.flow.conductance_restriction;
  if (key == "plant.supply_pressure_pa") return &p.flow.supply_pressure;
  if (key == "plant.temperature_k") return &p.chamber.temperature;
  if (key == "plant.mass_kg") return &p.mass;
  if (key == "plant.volume_a0_m3") return &p.chamber.volume_a0;
  if (key == "plant.volume_b0_m3") return &p.chamber.volume_b0;
  return nullptr;
}

//! theta_i's index (0-based), or -1.
inline int theta_index(std::string_view key) {
  if (key.size() == 13 && key.substr(0, 12) == "plant.theta_" && key[12] >= '1' && key[12] <= '3') return key[12] - '1';
  return -1;
}

//! A valve delay's index (0 the supply valve, 1 the exhaust valve), or -1.
inline int delay_index(std::string_view key) {
  if (key == "valves.supply_delay_s") return 0;
  if (key == "valves.exhaust_delay_s") return 1;
  return -1;
}

//! The openings of every log, those of a valve whose delay is among the slots without it.
template <class Keyed>
std::vector<detail::Openings> openings_of(const plant::PlantParams& model, const plant::ValveSetParams& valves, const std::vector<Log>& logs, double step,
                                          const std::vector<Keyed>& keyed) {
  bool free[2] = {false, false};
  for (const auto& k : keyed) {
    if (const int d = delay_index(k.key); d >= 0) free[d] = true;
  }
  std::vector<detail::Openings> o;
  for (const auto& log : logs) o.push_back(detail::openings(model, valves, log, step, free[0], free[1]));
  return o;
}

//! f(i) for every i in [0, n) on up to `threads` threads (i, i + threads, ... on each): each
//! result in its own place, the same on any number.
template <class F>
void on_threads(int n, int threads, F&& f) {
  threads = std::max(1, std::min(threads, n));
  run_shares(threads, [&](int t) {
    for (int i = t; i < n; i += threads) f(i);
  });
}

//! The model with every constant of scalar T.
template <class T>
plant::PlantParamsT<T> with_scalar(const plant::PlantParams& p) {
  plant::PlantParamsT<T> q;
  q.mass = T(p.mass);
  const auto& c = p.chamber;
  q.chamber = {T(c.area_a), T(c.area_b), T(c.area_rod), T(c.volume_a0), T(c.volume_b0), T(c.ambient_pressure), T(c.gas_constant), T(c.temperature)};
  const auto& f = p.flow;
  q.flow.density = T(f.density);
  q.flow.supply_pressure = T(f.supply_pressure);
  q.flow.conductance_supply = T(f.conductance_supply);
  q.flow.conductance_exhaust = T(f.conductance_exhaust);
  q.flow.conductance_restriction = T(f.conductance_restriction);
  q.flow.b_supply = f.b_supply;
  q.flow.b_exhaust = f.b_exhaust;
  q.flow.b_in = f.b_in;
  q.flow.b_out = f.b_out;
  q.flow.critical_ratio = f.critical_ratio;
  q.flow.duty_start_supply = f.duty_start_supply;
  q.flow.duty_full_supply = f.duty_full_supply;
  q.flow.duty_start_exhaust = f.duty_start_exhaust;
  q.flow.duty_full_exhaust = f.duty_full_exhaust;
  const auto& r = p.friction;
  q.friction = {T(r.viscous), T(r.coulomb), T(r.stiffness), T(r.deflection_damping)};
  q.load = p.load;
  q.stroke = p.stroke;
  q.initial_position = p.initial_position;
  return q;
}

//! How the optimiser's x maps to the model: value = scale * x.
struct Slot {
  std::string key;
  double scale = 1.0;
};

//! The residuals of one log, (y_sim - (y_meas - b)) in mm per row.
template <int N>
struct LogResiduals {
  const plant::PlantParams& base;
  const detail::Openings& o;
  const Log& log;
  double step;
  const std::vector<Slot>& slots;
  int partitions = 1;  //!< > 1: the position re-initialised from the log at each partition's start
  const std::vector<double>* weights = nullptr;  //!< each row's residual times this (a bootstrap's resample); none: 1

  template <class T>
  bool operator()(const T* const x, T* residual) const {
    plant::PlantParamsT<T> p = with_scalar<T>(base);
    T theta[4] = {T(base.load.theta[0]), T(base.load.theta[1]), T(base.load.theta[2]), T(base.load.theta[3])};
    T offset(0.0);
    T delay[2] = {T(0.0), T(0.0)};  // in steps
    for (int i = 0; i < N; ++i) {
      const T v = T(slots[static_cast<std::size_t>(i)].scale) * x[i];
      const auto& key = slots[static_cast<std::size_t>(i)].key;
      if (const int k = theta_index(key); k >= 0) {
        theta[k] = v;
      } else if (key == "sensor.offset_m") {
        offset = v;
      } else if (const int d = delay_index(key); d >= 0) {
        delay[d] = v / T(step);
      } else {
        *member(p, key) = v;
      }
    }
    const std::size_t rows = log.t.size();
    std::vector<T> y(rows);
    detail::run(p, o, log, step, partitions, theta, rows, y.data(), static_cast<T*>(nullptr), offset, delay);
    for (std::size_t k = 0; k < rows; ++k) {
      residual[k] = (y[k] - (T(log.y[k]) - offset)) * T(weights != nullptr ? 1e3 * (*weights)[k] : 1e3);
      // a trial point where the model breaks down (a pressure driven out of range): not a cost
      // Ceres should log, a step it refuses
      using ceres::isfinite;
      using std::isfinite;
      if (!isfinite(residual[k])) return false;
    }
    return true;
  }
};

using Weights = std::vector<std::vector<double>>;

template <int N>
void add_blocks(ceres::Problem& problem, const plant::PlantParams& model, const std::vector<detail::Openings>& o, const std::vector<Log>& logs,
                double step, const std::vector<Slot>& slots, double* x, double partition_s, const Weights* weights) {
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const int parts = partition_s > 0.0 ? std::max(1, static_cast<int>(static_cast<double>(logs[l].t.size()) * logs[l].period / partition_s)) : 1;
    auto* f = new LogResiduals<N>{model, o[l], logs[l], step, slots, parts, weights != nullptr ? &(*weights)[l] : nullptr};
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LogResiduals<N>, ceres::DYNAMIC, N>(f, static_cast<int>(logs[l].t.size())), nullptr, x);
  }
}

//! The residual blocks of every log for n parameters (`partition_s` > 0: re-initialised every
//! that many seconds; 0: ballistic).
template <int N = 1>
void add_blocks_n(int n, ceres::Problem& problem, const plant::PlantParams& model, const std::vector<detail::Openings>& o, const std::vector<Log>& logs,
                  double step, const std::vector<Slot>& slots, double* x, double partition_s = 0.0, const Weights* weights = nullptr) {
  if constexpr (N <= kMaxParameters) {
    if (n == N) return add_blocks<N>(problem, model, o, logs, step, slots, x, partition_s, weights);
    add_blocks_n<N + 1>(n, problem, model, o, logs, step, slots, x, partition_s, weights);
  }
}

//! Levenberg-Marquardt within the parameters' boxes (in x = value / scale).
void solve_within(ceres::Problem& problem, double* x, const std::vector<FitParameter>& params, const std::vector<Slot>& slots, int iterations,
                  double function_tolerance, int threads, const std::function<bool(int, double)>& progress, ceres::Solver::Summary& sum);
//! The residuals (mm) and their Jacobian by x at x, over every log.
Eigen::MatrixXd jacobian(ceres::Problem& problem, std::vector<double>& residuals);
//! x's scale of a parameter: its start's size, else its box's.
double scale_of(const FitParameter& p);

}  // namespace epclutch::identification::model_parts
