// SPDX-License-Identifier: Apache-2.0
// Identification of any of the actuator's parameters from logs (model_fit.hpp).
#include "epclutch/identification/model_fit.hpp"

// GCC 12 at -O3 reports null dereferences inside Eigen's dynamic-size reductions: false
// positives, silenced for this file only (as in load_fit.cpp).
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>

#include "model_parts.hpp"

namespace epclutch::identification {

using namespace model_parts;

namespace {

constexpr double kMaxOffset = 1e-3;  //!< the sensor offset's default box [m]

const std::vector<FitKey> kKeys = {
    {"plant.theta_1", "-", "load weight 1 (A.14) / (3.25)"},
    {"plant.theta_2", "-", "load weight 2"},
    {"plant.theta_3", "-", "load weight 3 (the three-spline basis of Appendix A)"},
    {"sensor.offset_m", "m", "constant position-sensor offset b (y_meas = y + b)"},
    {"plant.coulomb_friction_n", "N", "F of LuGre"},
    {"plant.viscous_damping", "N s/m", "D"},
    {"plant.asperity_stiffness", "N/m", "K_z of LuGre"},
    {"plant.deflection_damping", "N s/m", "D_z of LuGre (from a start above 0)"},
    {"plant.conductance_supply", "m^4 s/kg", "C of the supply valve"},
    {"plant.conductance_exhaust", "m^4 s/kg", "C of the exhaust valve"},
    {"plant.conductance_restriction", "m^4 s/kg", "C of the restriction of chamber B"},
    {"plant.supply_pressure_pa", "Pa", "P_S"},
    {"plant.temperature_k", "K", "T_0 of the isothermal chambers"},
    {"plant.mass_kg", "kg", "piston mass M"},
    {"plant.volume_a0_m3", "m^3", "dead volume of chamber A"},
    {"plant.volume_b0_m3", "m^3", "volume of chamber B at y = 0"},
    {"valves.supply_delay_s", "s", "transport delay of the supply valve (the command interpolated between steps)"},
    {"valves.exhaust_delay_s", "s", "transport delay of the exhaust valve"},
};

constexpr double kMaxDelay = 0.1;  //!< a delay's largest value (the scenario's range) [s]

}  // namespace

void model_parts::solve_within(ceres::Problem& problem, double* x, const std::vector<FitParameter>& params, const std::vector<Slot>& slots, int iterations,
                  double function_tolerance, int threads, const std::function<bool(int, double)>& progress, ceres::Solver::Summary& sum) {
  for (std::size_t i = 0; i < params.size(); ++i) {
    problem.SetParameterLowerBound(x, static_cast<int>(i), params[i].lower / slots[i].scale);
    problem.SetParameterUpperBound(x, static_cast<int>(i), params[i].upper / slots[i].scale);
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = iterations;
  opt.function_tolerance = function_tolerance;
  opt.gradient_tolerance = 0.0;
  opt.parameter_tolerance = 1e-10;
  opt.num_threads = std::max(1, threads);
  opt.line_search_interpolation_type = ceres::QUADRATIC;  // as the load fit: costs only on the projected line search
  opt.max_num_line_search_step_size_iterations = 1;
  opt.logging_type = ceres::SILENT;
  struct Progress : ceres::IterationCallback {
    const std::function<bool(int, double)>* f = nullptr;
    ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
      if ((it.iteration == 0 || it.step_is_successful) && !(*f)(it.iteration, it.cost)) return ceres::SOLVER_ABORT;
      return ceres::SOLVER_CONTINUE;
    }
  } callback;
  callback.f = &progress;
  if (progress) opt.callbacks.push_back(&callback);
  ceres::Solve(opt, &problem, &sum);
}

Eigen::MatrixXd model_parts::jacobian(ceres::Problem& problem, std::vector<double>& residuals) {
  ceres::CRSMatrix crs;
  double cost = 0.0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &residuals, nullptr, &crs);
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int at = crs.rows[static_cast<std::size_t>(row)]; at < crs.rows[static_cast<std::size_t>(row) + 1]; ++at) {
      jac(row, crs.cols[static_cast<std::size_t>(at)]) = crs.values[static_cast<std::size_t>(at)];
    }
  }
  return jac;
}

double model_parts::scale_of(const FitParameter& p) {
  const double scale = p.start != 0.0 ? std::abs(p.start) : std::max(std::abs(p.lower), std::abs(p.upper));
  return scale > 0.0 ? scale : 1.0;
}


const std::vector<FitKey>& fit_keys() { return kKeys; }

std::optional<FitKey> fit_key(std::string_view key) {
  for (const auto& k : kKeys) {
    if (k.key == key) return k;
  }
  return std::nullopt;
}

double model_value(const plant::PlantParams& p, const plant::ValveSetParams& v, std::string_view key) {
  if (key == "valves.supply_delay_s") return v.supply_delay;
  if (key == "valves.exhaust_delay_s") return v.exhaust_delay;
  return model_value(p, key);
}

void set_model_value(plant::PlantParams& p, plant::ValveSetParams& v, std::string_view key, double value) {
  if (key == "valves.supply_delay_s") {
    v.supply_delay = value;
  } else if (key == "valves.exhaust_delay_s") {
    v.exhaust_delay = value;
  } else {
    set_model_value(p, key, value);
  }
}

FitParameter default_parameter(const plant::PlantParams& p, const plant::ValveSetParams& v, std::string_view key) {
  if (delay_index(key) < 0) return default_parameter(p, key);
  FitParameter f;
  f.key = std::string(key);
  f.start = model_value(p, v, key);
  f.lower = 0.0;
  f.upper = std::min(kMaxDelay, std::max(4.0 * f.start, 0.01));
  return f;
}

double model_value(const plant::PlantParams& p, std::string_view key) {
  if (const int k = theta_index(key); k >= 0) return p.load.theta[static_cast<std::size_t>(k)];
  if (key == "sensor.offset_m") return 0.0;
  const double* m = member(p, key);
  if (m == nullptr) throw std::invalid_argument(std::string(key) + (delay_index(key) >= 0 ? ": a valve's key: give the valves too" : ": not a key the fit can move"));
  return *m;
}

void set_model_value(plant::PlantParams& p, std::string_view key, double value) {
  if (const int k = theta_index(key); k >= 0) {
    p.load.theta[static_cast<std::size_t>(k)] = value;
    return;
  }
  if (key == "sensor.offset_m") return;
  double* m = member(p, key);
  if (m == nullptr) throw std::invalid_argument(std::string(key) + (delay_index(key) >= 0 ? ": a valve's key: give the valves too" : ": not a key the fit can move"));
  *m = value;
}

FitParameter default_parameter(const plant::PlantParams& p, std::string_view key) {
  FitParameter f;
  f.key = std::string(key);
  f.start = model_value(p, key);
  if (key == "sensor.offset_m") {
    f.lower = -kMaxOffset;
    f.upper = kMaxOffset;
  } else if (theta_index(key) >= 0) {
    double scale = 0.0;
    for (int i = 0; i < p.load.basis.size(); ++i) scale = std::max(scale, std::abs(p.load.theta[static_cast<std::size_t>(i)]));
    f.lower = p.load.basis.kind() == physics::LoadBasisKind::AppendixA && key != "plant.theta_1" ? -10.0 * scale : 0.0;
    f.upper = 10.0 * std::max(scale, 1e-12);
  } else {
    const double v = std::abs(f.start);
    const bool from_zero = key == "plant.coulomb_friction_n" || key == "plant.viscous_damping" || key == "plant.deflection_damping";
    f.lower = from_zero ? 0.0 : 0.25 * v;
    f.upper = 4.0 * v;
  }
  return f;
}

ModelFitResult fit_model(const plant::PlantParams& model, const plant::ValveSetParams& valves, const std::vector<Log>& logs,
                         const ModelFitSettings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(s.parameters.size());
  if (n == 0) throw std::invalid_argument("nothing to fit: give the keys to fit");
  if (n > kMaxParameters) throw std::invalid_argument("at most " + std::to_string(kMaxParameters) + " parameters are fitted at once");
  if (logs.empty()) throw std::invalid_argument("no log to fit");
  std::vector<Slot> slots;
  double x[kMaxParameters] = {};
  for (int i = 0; i < n; ++i) {
    const auto& p = s.parameters[static_cast<std::size_t>(i)];
    if (!fit_key(p.key)) throw std::invalid_argument(p.key + ": not a key the fit can move");
    if (const int k = theta_index(p.key); k >= model.load.basis.size()) {
      throw std::invalid_argument(p.key + ": the load basis " + std::string(model.load.basis.name()) + " has " + std::to_string(model.load.basis.size()) + " weights");
    }
    for (int j = 0; j < i; ++j) {
      if (s.parameters[static_cast<std::size_t>(j)].key == p.key) throw std::invalid_argument(p.key + ": given twice");
    }
    if (!(p.lower < p.upper)) throw std::invalid_argument(p.key + ": the box [" + std::to_string(p.lower) + ", " + std::to_string(p.upper) + "] is empty");
    if (!(p.start >= p.lower && p.start <= p.upper)) throw std::invalid_argument(p.key + ": the start lies outside its box");
    slots.push_back({p.key, scale_of(p)});
    // a start on a bound moves inside by 1e-3 of the range (Ceres' projected step can vanish there)
    const double margin = 1e-3 * (p.upper - p.lower);
    x[i] = std::clamp(p.start, p.lower + margin, p.upper - margin) / slots.back().scale;
  }
  const auto o = openings_of(model, valves, logs, s.step, s.parameters);
  // two stages from the same box: the logs re-initialised from the measured position every
  // second (the drift of a wrong start cut short: the basin of the truth is wide), then ballistic
  // (each log from its start only: the fit of the thesis's method)
  auto solve = [&](ceres::Problem& problem, int iterations, ceres::Solver::Summary& sum) {
    solve_within(problem, x, s.parameters, slots, iterations, s.function_tolerance, s.threads, s.progress, sum);
  };
  ModelFitResult r;
  if (s.max_iterations > 0) {
    ceres::Problem coarse;
    add_blocks_n(n, coarse, model, o, logs, s.step, slots, x, 1.0);
    ceres::Solver::Summary first;
    solve(coarse, s.max_iterations, first);
    r.iterations = static_cast<int>(first.iterations.size());
    r.stopped = first.termination_type == ceres::USER_FAILURE;
  }
  ceres::Problem problem;
  add_blocks_n(n, problem, model, o, logs, s.step, slots, x);
  ceres::Solver::Summary sum;
  if (!r.stopped) solve(problem, s.max_iterations, sum);
  r.report = sum.BriefReport();
  r.cost = sum.final_cost;
  r.converged = sum.termination_type == ceres::CONVERGENCE;
  r.stopped = r.stopped || sum.termination_type == ceres::USER_FAILURE;
  r.iterations += static_cast<int>(sum.iterations.size());
  if (s.max_iterations == 0) {
    // no iteration: the cost at the start
    double c = 0.0;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &c, nullptr, nullptr, nullptr);
    r.cost = c;
  }

  // the Jacobian at the solution: standard errors, correlations, the condition
  std::vector<double> residuals;
  const Eigen::MatrixXd jac = jacobian(problem, residuals);
  double se = 0.0;
  for (double v : residuals) se += v * v;  // mm^2
  const double sigma2 = se / static_cast<double>(std::max<long>(1, static_cast<long>(residuals.size()) - n));
  Eigen::VectorXd norms = jac.colwise().norm().transpose();
  Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(n, n, std::nan(""));
  if (norms.minCoeff() > 0.0) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac * norms.cwiseInverse().asDiagonal());
    r.condition = svd.singularValues()[n - 1] / svd.singularValues()[0];
    if (r.condition > 1e-12) cov = sigma2 * (jac.transpose() * jac).inverse();
  }
  r.correlation.assign(static_cast<std::size_t>(n), std::vector<double>(static_cast<std::size_t>(n), std::nan("")));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) r.correlation[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = cov(i, j) / std::sqrt(cov(i, i) * cov(j, j));
  }
  plant::PlantParams fitted = model;
  double offset = 0.0;
  double delay_steps[2] = {0.0, 0.0};
  for (int i = 0; i < n; ++i) {
    const auto& p = s.parameters[static_cast<std::size_t>(i)];
    const double scale = slots[static_cast<std::size_t>(i)].scale;
    FittedParameter f;
    f.key = p.key;
    f.value = scale * x[i];
    f.start = p.start;
    f.lower = p.lower;
    f.upper = p.upper;
    f.std_error = scale * std::sqrt(std::max(0.0, cov(i, i)));
    f.at_bound = std::min(f.value - p.lower, p.upper - f.value) <= 1e-6 * (p.upper - p.lower);
    r.parameters.push_back(f);
    if (p.key == "sensor.offset_m") offset = f.value;
    if (const int d = delay_index(p.key); d >= 0) {
      delay_steps[d] = f.value / s.step;
    } else {
      set_model_value(fitted, p.key, f.value);
    }
  }
  // the fitted simulations and the residuals' diagnosis against the sensor noise
  std::vector<double> all;
  std::vector<std::size_t> starts;
  double noise_ss = 0.0;
  std::size_t noise_rows = 0;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const auto& log = logs[l];
    std::vector<double> y(log.t.size()), pa(log.t.size());
    detail::run(fitted, o[l], log, s.step, 1, fitted.load.theta.data(), log.t.size(), y.data(), pa.data(), offset, delay_steps);
    starts.push_back(all.size());
    double ss = 0.0;
    for (std::size_t k = 0; k < y.size(); ++k) {
      const double e = y[k] - (log.y[k] - offset);
      all.push_back(e);
      ss += e * e;
    }
    r.position_rms.push_back(std::sqrt(ss / static_cast<double>(std::max<std::size_t>(1, y.size()))));
    const double sn = sensor_noise_of(log.y);
    noise_ss += sn * sn * static_cast<double>(log.t.size());
    noise_rows += log.t.size();
    r.y_sim.push_back(std::move(y));
    r.p_a_sim.push_back(std::move(pa));
  }
  const bool estimated = !(s.sensor_noise > 0.0);
  const double noise = estimated ? std::sqrt(noise_ss / static_cast<double>(std::max<std::size_t>(1, noise_rows))) : s.sensor_noise;
  r.residuals = diagnose_residuals(all, starts, noise, estimated);
  if (!(r.condition > 1e-8)) r.converged = false;
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace epclutch::identification
