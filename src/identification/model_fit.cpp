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

#include "fit_simulation.hpp"

namespace epclutch::identification {

namespace {

constexpr int kMaxParameters = 8;
constexpr double kMaxOffset = 1e-3;  //!< the sensor offset's default box [m]
//! The residual's rms over the sensor noise beyond which autocorrelated residuals are a model
//! error: a correct model leaves the noise (1.00 on the logs of docs/identification.md), the noise
//! estimate is good to a few per cent.
constexpr double kExcessNoise = 1.1;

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
};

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
int theta_index(std::string_view key) {
  if (key.size() == 13 && key.substr(0, 12) == "plant.theta_" && key[12] >= '1' && key[12] <= '3') return key[12] - '1';
  return -1;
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
    for (int i = 0; i < N; ++i) {
      const T v = T(slots[static_cast<std::size_t>(i)].scale) * x[i];
      const auto& key = slots[static_cast<std::size_t>(i)].key;
      if (const int k = theta_index(key); k >= 0) {
        theta[k] = v;
      } else if (key == "sensor.offset_m") {
        offset = v;
      } else {
        *member(p, key) = v;
      }
    }
    const std::size_t rows = log.t.size();
    std::vector<T> y(rows);
    detail::run(p, o, log, step, partitions, theta, rows, y.data(), static_cast<T*>(nullptr), offset);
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

//! The residuals (mm) and their Jacobian by x at x, over every log.
Eigen::MatrixXd jacobian(ceres::Problem& problem, std::vector<double>& residuals) {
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

//! "the bootstrap's spread of KEY is 1.30 times its Jacobian standard error" (the largest ratio).
std::string fmt_ratio(const std::string& key, double ratio, const char* tail) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", ratio);
  return "the bootstrap's spread is at most " + std::string(buf) + " times the Jacobian's standard error (" + key + "); " + tail;
}

//! x's scale of a parameter: its start's size, else its box's.
double scale_of(const FitParameter& p) {
  const double scale = p.start != 0.0 ? std::abs(p.start) : std::max(std::abs(p.lower), std::abs(p.upper));
  return scale > 0.0 ? scale : 1.0;
}

}  // namespace

const std::vector<FitKey>& fit_keys() { return kKeys; }

std::optional<FitKey> fit_key(std::string_view key) {
  for (const auto& k : kKeys) {
    if (k.key == key) return k;
  }
  return std::nullopt;
}

double model_value(const plant::PlantParams& p, std::string_view key) {
  if (const int k = theta_index(key); k >= 0) return p.load.theta[static_cast<std::size_t>(k)];
  if (key == "sensor.offset_m") return 0.0;
  const double* m = member(p, key);
  if (m == nullptr) throw std::invalid_argument(std::string(key) + ": not a key the fit can move");
  return *m;
}

void set_model_value(plant::PlantParams& p, std::string_view key, double value) {
  if (const int k = theta_index(key); k >= 0) {
    p.load.theta[static_cast<std::size_t>(k)] = value;
    return;
  }
  if (key == "sensor.offset_m") return;
  double* m = member(p, key);
  if (m == nullptr) throw std::invalid_argument(std::string(key) + ": not a key the fit can move");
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

double sensor_noise_of(const std::vector<double>& y) {
  if (y.size() < 3) return 0.0;
  std::vector<double> d(y.size() - 2);
  for (std::size_t k = 0; k + 2 < y.size(); ++k) d[k] = std::abs(y[k + 2] - 2.0 * y[k + 1] + y[k]);
  const auto mid = d.begin() + static_cast<long>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid / 0.6744897501960817 / std::sqrt(6.0);
}

ResidualDiagnosis diagnose_residuals(const std::vector<double>& r, const std::vector<std::size_t>& starts, double noise, bool estimated) {
  ResidualDiagnosis d;
  d.noise = noise;
  d.noise_estimated = estimated;
  const std::size_t n = r.size();
  if (n < 3) return d;
  double sum = 0.0, ss = 0.0;
  for (double v : r) {
    sum += v;
    ss += v * v;
  }
  d.rms = std::sqrt(ss / static_cast<double>(n));
  d.ratio = noise > 0.0 ? d.rms / noise : 0.0;
  // autocorrelations of the centred residuals within each log
  const double mean = sum / static_cast<double>(n);
  double var = 0.0;
  for (double v : r) var += (v - mean) * (v - mean);
  std::vector<std::size_t> bounds = starts;
  if (bounds.empty() || bounds.front() != 0) bounds.insert(bounds.begin(), 0);
  bounds.push_back(n);
  d.lags = static_cast<int>(std::min<std::size_t>(20, n / 10));
  double q = 0.0;
  for (int lag = 1; lag <= d.lags; ++lag) {
    double c = 0.0;
    for (std::size_t b = 0; b + 1 < bounds.size(); ++b) {
      for (std::size_t k = bounds[b] + static_cast<std::size_t>(lag); k < bounds[b + 1]; ++k) c += (r[k] - mean) * (r[k - static_cast<std::size_t>(lag)] - mean);
    }
    const double rk = var > 0.0 ? c / var : 0.0;
    if (lag == 1) d.lag1 = rk;
    q += rk * rk / static_cast<double>(n - static_cast<std::size_t>(lag));
  }
  d.ljung_box = static_cast<double>(n) * static_cast<double>(n + 2) * q;
  if (d.lags > 0) {
    const boost::math::chi_squared chi(d.lags);
    d.p_value = boost::math::cdf(boost::math::complement(chi, d.ljung_box));
  }
  const bool autocorrelated = d.p_value < 1e-3;
  d.explained = !(autocorrelated && (noise <= 0.0 || d.ratio > kExcessNoise));
  return d;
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
  std::vector<detail::Openings> o;
  for (const auto& log : logs) o.push_back(detail::openings(model, valves, log, s.step));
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
    set_model_value(fitted, p.key, f.value);
  }
  // the fitted simulations and the residuals' diagnosis against the sensor noise
  std::vector<double> all;
  std::vector<std::size_t> starts;
  double noise_ss = 0.0;
  std::size_t noise_rows = 0;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const auto& log = logs[l];
    std::vector<double> y(log.t.size()), pa(log.t.size());
    detail::run(fitted, o[l], log, s.step, 1, fitted.load.theta.data(), log.t.size(), y.data(), pa.data(), offset);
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

namespace epclutch::identification {

std::vector<MissingParameter> rank_missing(const plant::PlantParams& fitted, const plant::ValveSetParams& valves, const std::vector<Log>& logs,
                                           const std::vector<std::string>& fitted_keys, double offset, const std::vector<std::string>& candidates,
                                           double step) {
  std::vector<std::string> cand;
  for (const auto& c : candidates) {
    if (std::find(fitted_keys.begin(), fitted_keys.end(), c) == fitted_keys.end() && fit_key(c)) cand.push_back(c);
  }
  const std::size_t room = static_cast<std::size_t>(kMaxParameters) - std::min<std::size_t>(fitted_keys.size(), kMaxParameters);
  if (cand.size() > room) cand.resize(room);
  std::vector<MissingParameter> out;
  if (cand.empty()) return out;
  // the Jacobian of the residuals by the fitted keys and the candidates, at the fitted model
  std::vector<Slot> slots;
  double x[kMaxParameters] = {};
  std::size_t i = 0;
  for (const std::vector<std::string>* keys : {&fitted_keys, static_cast<const std::vector<std::string>*>(&cand)}) {
    for (const auto& k : *keys) {
      if (i >= static_cast<std::size_t>(kMaxParameters)) break;
      FitParameter p;
      p.key = k;
      p.start = k == "sensor.offset_m" ? offset : model_value(fitted, k);
      p.lower = -1.0;
      p.upper = 1.0;
      slots.push_back({k, scale_of(p)});
      x[i++] = p.start / slots.back().scale;
    }
  }
  std::vector<detail::Openings> o;
  for (const auto& log : logs) o.push_back(detail::openings(fitted, valves, log, step));
  ceres::Problem problem;
  add_blocks_n(static_cast<int>(slots.size()), problem, fitted, o, logs, step, slots, x);
  std::vector<double> residuals;
  const Eigen::MatrixXd jac = jacobian(problem, residuals);
  const Eigen::Map<const Eigen::VectorXd> r(residuals.data(), static_cast<Eigen::Index>(residuals.size()));
  const auto f = static_cast<Eigen::Index>(std::min(fitted_keys.size(), slots.size()));
  const double rr = r.squaredNorm();
  if (!(rr > 0.0)) return out;
  // each candidate's column made orthogonal to the fitted ones: the share of the residuals' sum of
  // squares one Gauss-Newton step with it added would remove (a score test of the linearised fit)
  Eigen::MatrixXd q;
  if (f > 0) q = Eigen::HouseholderQR<Eigen::MatrixXd>(jac.leftCols(f)).householderQ() * Eigen::MatrixXd::Identity(jac.rows(), f);
  for (Eigen::Index c = f; c < static_cast<Eigen::Index>(slots.size()); ++c) {
    Eigen::VectorXd col = jac.col(c);
    if (f > 0) col -= q * (q.transpose() * col);
    const double cc = col.squaredNorm();
    const double share = cc > 0.0 ? std::pow(col.dot(r), 2) / cc / rr : 0.0;
    out.push_back({slots[static_cast<std::size_t>(c)].key, share});
  }
  std::sort(out.begin(), out.end(), [](const MissingParameter& a, const MissingParameter& b) { return a.share > b.share; });
  return out;
}

}  // namespace epclutch::identification

namespace epclutch::identification {

BootstrapResult bootstrap(const plant::PlantParams& model, const plant::ValveSetParams& valves, const std::vector<Log>& logs,
                          const ModelFitSettings& s, const ModelFitResult& fit, const BootstrapSettings& b) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(s.parameters.size());
  if (static_cast<int>(fit.parameters.size()) != n || n == 0) throw std::invalid_argument("bootstrap: the fit's parameters are not the settings'");
  if (b.resamples < 2) throw std::invalid_argument("bootstrap: at least 2 resamples");
  if (!(b.block_s > 0.0)) throw std::invalid_argument("bootstrap: the block must be longer than 0 s");
  std::vector<Slot> slots;
  for (const auto& p : s.parameters) slots.push_back({p.key, scale_of(p)});
  std::vector<detail::Openings> o;
  for (const auto& log : logs) o.push_back(detail::openings(model, valves, log, s.step));
  // the blocks: every log cut into pieces of block_s seconds (one clutch sequence by default)
  std::vector<std::pair<std::size_t, std::size_t>> blocks;  // (log, first row)
  std::vector<std::size_t> block_rows;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const auto per = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(b.block_s / logs[l].period)));
    for (std::size_t k = 0; k < logs[l].t.size(); k += per) {
      blocks.emplace_back(l, k);
      block_rows.push_back(std::min(per, logs[l].t.size() - k));
    }
  }
  BootstrapResult r;
  r.resamples = b.resamples;
  r.blocks = static_cast<int>(blocks.size());
  std::vector<std::vector<double>> values(static_cast<std::size_t>(b.resamples));
  std::vector<char> ok(static_cast<std::size_t>(b.resamples), 0);
  auto resample = [&](int i) {
    // each block drawn as often as a multinomial draw of as many blocks says: its rows weighted
    // by the square root of that count (the cost counts them that often); seeded per resample
    std::mt19937_64 rng(b.seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(i));
    std::uniform_int_distribution<std::size_t> pick(0, blocks.size() - 1);
    std::vector<int> count(blocks.size(), 0);
    for (std::size_t k = 0; k < blocks.size(); ++k) ++count[pick(rng)];
    Weights w(logs.size());
    for (std::size_t l = 0; l < logs.size(); ++l) w[l].assign(logs[l].t.size(), 0.0);
    for (std::size_t k = 0; k < blocks.size(); ++k) {
      const auto [l, first] = blocks[k];
      for (std::size_t j = 0; j < block_rows[k]; ++j) w[l][first + j] = std::sqrt(static_cast<double>(count[k]));
    }
    double x[kMaxParameters] = {};
    for (int q = 0; q < n; ++q) x[q] = fit.parameters[static_cast<std::size_t>(q)].value / slots[static_cast<std::size_t>(q)].scale;
    ceres::Problem problem;
    add_blocks_n(n, problem, model, o, logs, s.step, slots, x, 0.0, &w);
    ceres::Solver::Summary sum;
    solve_within(problem, x, s.parameters, slots, b.max_iterations, s.function_tolerance, 1, {}, sum);
    if (sum.termination_type == ceres::FAILURE || !std::isfinite(sum.final_cost)) return;
    auto& v = values[static_cast<std::size_t>(i)];
    for (int q = 0; q < n; ++q) v.push_back(slots[static_cast<std::size_t>(q)].scale * x[q]);
    ok[static_cast<std::size_t>(i)] = 1;
  };
  const int threads = std::max(1, std::min(b.threads, b.resamples));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      for (int i = t; i < b.resamples; i += threads) resample(i);
    });
  }
  for (auto& th : pool) th.join();
  for (int i = 0; i < b.resamples; ++i) r.failed += ok[static_cast<std::size_t>(i)] ? 0 : 1;
  // per key: the percentile interval and the standard deviation of the resamples
  double largest_ratio = 0.0;
  std::string widest;
  for (int q = 0; q < n; ++q) {
    std::vector<double> v;
    for (int i = 0; i < b.resamples; ++i) {
      if (ok[static_cast<std::size_t>(i)]) v.push_back(values[static_cast<std::size_t>(i)][static_cast<std::size_t>(q)]);
    }
    BootstrapInterval iv;
    iv.key = s.parameters[static_cast<std::size_t>(q)].key;
    if (v.size() >= 2) {
      std::sort(v.begin(), v.end());
      auto at = [&](double p) {
        const double pos = p * static_cast<double>(v.size() - 1);
        const auto lo = static_cast<std::size_t>(std::floor(pos));
        const auto hi = std::min(v.size() - 1, lo + 1);
        return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
      };
      iv.low = at(0.025);
      iv.high = at(0.975);
      double mean = 0.0;
      for (double x : v) mean += x;
      mean /= static_cast<double>(v.size());
      double ss = 0.0;
      for (double x : v) ss += (x - mean) * (x - mean);
      iv.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
      const double jac = fit.parameters[static_cast<std::size_t>(q)].std_error;
      if (jac > 0.0) {
        const double ratio = iv.std / jac;
        if (ratio > largest_ratio) {
          largest_ratio = ratio;
          widest = iv.key;
        }
      }
    }
    r.intervals.push_back(iv);
  }
  // which to trust: the Jacobian's intervals assume white residuals; the bootstrap's do not, and
  // where they disagree by more than a factor 2 (or the model does not explain the logs) it is
  // the bootstrap's that hold
  if (!fit.residuals.explained) {
    r.trusted = "bootstrap";
    r.why = "the residuals are not the sensor's white noise: the Jacobian's standard errors assume they are";
  } else if (largest_ratio > 2.0) {
    r.trusted = "bootstrap";
    r.why = fmt_ratio(widest, largest_ratio, "the residuals carry structure the Jacobian's standard errors ignore");
  } else {
    r.trusted = "jacobian";
    r.why = fmt_ratio(widest, largest_ratio, "they agree, and with white residuals the Jacobian's are the sharper estimate");
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace epclutch::identification
