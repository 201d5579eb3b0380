// SPDX-License-Identifier: Apache-2.0
#include "epclutch/identification/load_fit.hpp"

// GCC 12 at -O3 reports null dereferences inside Eigen's dynamic-size reductions and in
// std::vector element access after a size check: false positives, silenced for this file only.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <ceres/ceres.h>

#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "epclutch/physics/valve_flow.hpp"
#include "fit_simulation.hpp"

namespace epclutch::identification {
namespace {

using detail::fit_load_force;
using detail::Openings;
using detail::openings;
using detail::run;

//! Bound of a fitted sensor offset [m]: the 2.2.4 offset is 0.0183 mm.
constexpr double kMaxOffset = 1e-3;

template <int N>
struct Residuals {
  const plant::PlantParams& p;
  const Openings& o;
  const Log& log;
  double step;
  int partitions;
  std::size_t rows;
  double pressure_weight;

  //! theta only
  template <class T>
  bool operator()(const T* const theta, T* residual) const {
    return evaluate(theta, T(0.0), residual);
  }
  //! theta and the sensor offset b [m]
  template <class T>
  bool operator()(const T* const theta, const T* const b, T* residual) const {
    return evaluate(theta, b[0], residual);
  }

  template <class T>
  bool evaluate(const T* theta, const T& b, T* residual) const {
    std::vector<T> y(rows), pa;
    if (pressure_weight > 0.0) pa.resize(rows);
    run(p, o, log, step, partitions, theta, rows, y.data(), pressure_weight > 0.0 ? pa.data() : nullptr, b);
    // in millimetres: Ceres' tolerances are absolute in places
    for (std::size_t k = 0; k < rows; ++k) residual[k] = (y[k] - (T(log.y[k]) - b)) * T(1e3);
    if (pressure_weight > 0.0) {
      for (std::size_t k = 0; k < rows; ++k) residual[rows + k] = (pa[k] - T(log.p_a[k])) * T(1e3 * pressure_weight);
    }
    return true;
  }
};

template <int N>
int solve(const plant::PlantParams& p, const Openings& o, const Log& log, const FitSettings& s, std::size_t rows,
          double* theta, double* offset, std::string& report, double& cost, bool& converged, bool& stopped) {
  const bool with_p = s.pressure_weight > 0.0 && !log.p_a.empty();
  auto* functor = new Residuals<N>{p, o, log, s.step, s.method == Method::Partitioned ? s.partitions : 1, rows, with_p ? s.pressure_weight : 0.0};
  const int residuals = static_cast<int>(with_p ? 2 * rows : rows);
  ceres::Problem problem;
  if (s.fit_offset) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residuals<N>, ceres::DYNAMIC, N, 1>(functor, residuals), nullptr, theta, offset);
    problem.SetParameterLowerBound(offset, 0, -kMaxOffset);
    problem.SetParameterUpperBound(offset, 0, kMaxOffset);
  } else {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residuals<N>, ceres::DYNAMIC, N>(functor, residuals), nullptr, theta);
  }
  for (int i = 0; i < N; ++i) {
    problem.SetParameterLowerBound(theta, i, s.lower[static_cast<std::size_t>(i)]);
    problem.SetParameterUpperBound(theta, i, s.upper[static_cast<std::size_t>(i)]);
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = s.max_iterations;
  opt.function_tolerance = s.function_tolerance;
  opt.gradient_tolerance = 0.0;
  opt.parameter_tolerance = 1e-12;
  opt.num_threads = 1;
  // with bounds, Ceres' trust-region minimizer runs a projected Armijo line search on every
  // step; its default cubic interpolation evaluates the Jacobian at every trial point (here a
  // whole Jet simulation each). Quadratic interpolation needs costs only, and one trial keeps it
  // from crawling on the noise floor of the cost: the box is still kept by the projection.
  opt.line_search_interpolation_type = ceres::QUADRATIC;
  opt.max_num_line_search_step_size_iterations = 1;
  opt.logging_type = ceres::SILENT;
  struct Progress : ceres::IterationCallback {
    const FitSettings* s = nullptr;
    ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
      // the accepted iterates; false: the caller stops the fit
      if ((it.iteration == 0 || it.step_is_successful) && !s->progress(it.iteration, it.cost)) return ceres::SOLVER_ABORT;
      return ceres::SOLVER_CONTINUE;
    }
  } progress;
  progress.s = &s;
  if (s.progress) opt.callbacks.push_back(&progress);
  ceres::Solver::Summary sum;
  ceres::Solve(opt, &problem, &sum);
  report = sum.BriefReport();
  cost = sum.final_cost;
  converged = sum.termination_type == ceres::CONVERGENCE;
  stopped = sum.termination_type == ceres::USER_FAILURE;
  return static_cast<int>(sum.iterations.size());
}

//! Simulated positions and their derivatives: D = N weights, or D = N + 1 with the sensor offset
//! b last (then column N is d(y_sim - (y_meas - b))/db = dy_sim/db + 1, the residual's).
template <int N, int D = N>
void sensitivities(const plant::PlantParams& p, const Openings& o, const Log& log, double step, int partitions,
                   const double* theta, std::vector<double>& y, std::vector<double>& dy, double offset = 0.0) {
  using J = ceres::Jet<double, D>;
  const std::size_t rows = log.t.size();
  std::vector<J> yj(rows);
  J th[N];
  for (int i = 0; i < N; ++i) th[i] = J(theta[i], i);
  const J b = D > N ? J(offset, N) : J(offset);
  run(p, o, log, step, partitions, th, rows, yj.data(), static_cast<J*>(nullptr), b);
  y.resize(rows);
  dy.resize(rows * D);
  for (std::size_t k = 0; k < rows; ++k) {
    y[k] = yj[k].a;
    for (int i = 0; i < D; ++i) dy[k * D + static_cast<std::size_t>(i)] = yj[k].v[i] + (i == N ? 1.0 : 0.0);
  }
}


//! The coarse stage: an equation-error estimate of theta that needs no start. The pressures
//! (6.1c)/(6.1d) and the friction state (6.1e) do not depend on the load: they are integrated
//! along the *measured* motion (smoothed position, differenced velocity) with the logged valve
//! openings. The force balance (6.1b) is then linear in theta; integrated over windows of
//! `window` rows it reads
//!   (int phi(y) dt)^T theta = int (A_A p_A - A_B p_B - A_0 P_0 - f_f) dt - M (v(t_b) - v(t_a)),
//! one row per window, solved by least squares. Windows touching an end stop are left out (the
//! stop's contact force is not in the model's balance).
struct EquationError {
  Eigen::MatrixXd a;  //!< windows x n
  Eigen::VectorXd b;
};

EquationError equation_error_rows(const plant::PlantParams& p, const Openings& o, const Log& log, double step) {
  const std::size_t rows = log.t.size();
  const int n = p.load.basis.size();
  const double h = log.period;
  constexpr int kSmooth = 5, kDiff = 10, kWindow = 20;
  constexpr double kStopMargin = 0.3e-3;
  if (rows < 2) throw std::invalid_argument("the log is too short");
  std::vector<double> ys(rows), vs(rows);
  for (std::size_t k = 0; k < rows; ++k) {
    const std::size_t lo = k >= kSmooth ? k - kSmooth : 0, hi = std::min(rows - 1, k + kSmooth);
    double sum = 0.0;
    for (std::size_t i = lo; i <= hi; ++i) sum += log.y[i];
    ys[k] = sum / static_cast<double>(hi - lo + 1);
    const std::size_t dlo = k >= kDiff ? k - kDiff : 0, dhi = std::min(rows - 1, k + kDiff);
    vs[k] = (log.y[dhi] - log.y[dlo]) / (static_cast<double>(dhi - dlo) * h);
  }
  const auto& c = p.chamber;
  plant::PlantState x{ys[0], vs[0], c.ambient_pressure, c.ambient_pressure, 0.0};
  std::vector<double> arow(static_cast<std::size_t>(n), 0.0);
  std::vector<double> a_all, b_all;
  double f_int = 0.0;
  bool clear = true;
  std::size_t start = 0;
  const double stroke = p.stroke;
  for (std::size_t k = 0; k + 1 < rows; ++k) {
    for (int j = 0; j < o.per_row; ++j) {
      const double alpha = static_cast<double>(j) / o.per_row;
      x.y = ys[k] + alpha * (ys[k + 1] - ys[k]);
      x.v = vs[k] + alpha * (vs[k + 1] - vs[k]);
      const std::size_t i = k * static_cast<std::size_t>(o.per_row) + static_cast<std::size_t>(j);
      const auto d = plant::plant_derivative_with_force(p, x, o.supply[i], o.exhaust[i], 0.0);
      f_int += p.mass * d.v * step;
      for (int q = 0; q < n; ++q) arow[static_cast<std::size_t>(q)] += p.load.basis.spline(q).value(x.y) * step;
      x.p_a += step * d.p_a;
      x.p_b += step * d.p_b;
      x.z += step * d.z;
      if (x.y < kStopMargin || x.y > stroke - kStopMargin) clear = false;
    }
    if (!std::isfinite(x.p_a) || !std::isfinite(x.p_b)) {
      throw std::runtime_error("the pressures driven by the measured motion became non-finite at t = " + std::to_string(log.t[k]) + " s");
    }
    if ((k + 1 - start) == static_cast<std::size_t>(kWindow)) {
      if (clear) {
        a_all.insert(a_all.end(), arow.begin(), arow.end());
        b_all.push_back(f_int - p.mass * (vs[k + 1] - vs[start]));
      }
      std::fill(arow.begin(), arow.end(), 0.0);
      f_int = 0.0;
      clear = true;
      start = k + 1;
    }
  }
  EquationError e;
  const auto m = static_cast<Eigen::Index>(b_all.size());
  e.a.resize(m, n);
  e.b.resize(m);
  for (Eigen::Index r = 0; r < m; ++r) {
    e.b[r] = b_all[static_cast<std::size_t>(r)];
    for (int q = 0; q < n; ++q) e.a(r, q) = a_all[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(q)];
  }
  return e;
}

//! Solves the equation-error rows; throws std::invalid_argument naming the weight the log does
//! not excite when the column-scaled regressor is rank-deficient (condition < 1e-6).
std::array<double, 4> solve_equation_error(const EquationError& e, int n, double& condition) {
  if (e.a.rows() < 4 * n) {
    throw std::invalid_argument("the load is not identifiable from this log: fewer than " + std::to_string(4 * n) +
                                " windows of 20 ms away from the end stops");
  }
  Eigen::VectorXd scale(n);
  for (int q = 0; q < n; ++q) {
    scale[q] = e.a.col(q).norm();
    if (!(scale[q] > 0.0)) {
      throw std::invalid_argument("the load is not identifiable from this log: theta_" + std::to_string(q + 1) +
                                  " is not excited (the piston never enters the support of phi_" + std::to_string(q + 1) + ")");
    }
  }
  const Eigen::MatrixXd as = e.a * scale.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(as, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  condition = sv[n - 1] / sv[0];
  if (!(condition > 1e-6)) {
    Eigen::Index worst = 0;
    svd.matrixV().col(n - 1).cwiseAbs().maxCoeff(&worst);
    throw std::invalid_argument("the load is not identifiable from this log: theta_" + std::to_string(worst + 1) +
                                " is not excited independently of the others (condition of the scaled regressor " +
                                std::to_string(condition) + "); the log must move the piston through the basis's knots");
  }
  const Eigen::VectorXd th = svd.solve(e.b).cwiseQuotient(scale);
  std::array<double, 4> out{};
  for (int q = 0; q < n; ++q) out[static_cast<std::size_t>(q)] = th[q];
  return out;
}

//! Sum of squared position errors of the simulation with weights theta [m^2].
double position_sse(const plant::PlantParams& p, const Openings& o, const Log& log, double step, int partitions, const double* theta) {
  std::vector<double> y(log.t.size());
  run(p, o, log, step, partitions, theta, log.t.size(), y.data(), static_cast<double*>(nullptr));
  double se = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) se += (y[k] - log.y[k]) * (y[k] - log.y[k]);
  return std::isfinite(se) ? se : std::numeric_limits<double>::infinity();
}

}  // namespace

std::array<double, 4> equation_error_estimate(const plant::PlantParams& model, const plant::ValveSetParams& valves,
                                              const Log& log, double step, double* condition) {
  const Openings o = openings(model, valves, log, step);
  double cond = 0.0;
  const auto th = solve_equation_error(equation_error_rows(model, o, log, step), model.load.basis.size(), cond);
  if (condition != nullptr) *condition = cond;
  return th;
}

void position_sensitivities(const plant::PlantParams& model, const plant::ValveSetParams& valves, const Log& log,
                            double step, int partitions, const double* theta, std::vector<double>& y,
                            std::vector<double>& dy_dtheta) {
  const Openings o = openings(model, valves, log, step);
  switch (model.load.basis.size()) {
    case 2: sensitivities<2>(model, o, log, step, partitions, theta, y, dy_dtheta); break;
    case 3: sensitivities<3>(model, o, log, step, partitions, theta, y, dy_dtheta); break;
    default: throw std::invalid_argument("the fit supports the two- and three-spline bases");
  }
}

std::string check_log(const Log& log, const plant::PlantParams& model) {
  (void)model;
  if (log.t.size() < 200 || log.t.back() - log.t.front() < 1.0) return "the log is too short: at least 1 s and 200 rows are needed";
  double lo = log.y.front(), hi = log.y.front();
  for (double v : log.y) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (hi - lo < 1e-3) return "the position moves less than 1 mm: the load cannot be seen";
  bool active = false;
  for (const auto& u : log.u) active = active || u.supply > 0.0 || u.exhaust > 0.0;
  if (!active) return "no valve is ever opened: nothing drives the piston";
  return "";
}

FitSettings default_settings(const physics::LoadBasis& basis) {
  FitSettings s;
  if (basis.kind() == physics::LoadBasisKind::AppendixA) {
    s.theta0 = {9.385e5, -0.5817e5, 0.3909e5, 0.0};
    s.lower = {0.0, -1e7, -1e7, 0.0};
    s.upper = {1e7, 1e7, 1e7, 0.0};
  } else {
    s.theta0 = {4.0, 5.0, 0.0, 0.0};
    s.lower = {0.0, 0.0, 0.0, 0.0};
    s.upper = {1e3, 1e3, 0.0, 0.0};
  }
  return s;
}

void simulate_log(const plant::PlantParams& model, const plant::ValveSetParams& valves, const Log& log, double step,
                  int partitions, const double* theta, std::vector<double>& y, std::vector<double>& p_a, double offset) {
  const Openings o = openings(model, valves, log, step);
  y.assign(log.t.size(), 0.0);
  p_a.assign(log.t.size(), 0.0);
  run(model, o, log, step, partitions, theta, log.t.size(), y.data(), p_a.data(), offset);
}

FitResult fit_load(const plant::PlantParams& model, const plant::ValveSetParams& valves, const Log& log,
                   const FitSettings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  FitResult r;
  const int n = model.load.basis.size();
  if (n != 2 && n != 3) throw std::invalid_argument("the fit supports the two- and three-spline bases");
  r.n = n;
  const Openings o = openings(model, valves, log, s.step);
  const std::size_t rows = log.t.size();
  const int parts = s.method == Method::Partitioned ? s.partitions : 1;
  auto clamp_inside = [&](double* th) {
    // a start on (or outside) a bound is moved inside by 1e-3 of the range: with a parameter
    // exactly on its bound Ceres 2.1's projected step can vanish and the fit stall there
    for (int i = 0; i < n; ++i) {
      const double lo = s.lower[static_cast<std::size_t>(i)], hi = s.upper[static_cast<std::size_t>(i)];
      const double margin = 1e-3 * (hi - lo);
      th[i] = std::clamp(th[i], lo + margin, hi - margin);
    }
  };
  double theta[4] = {s.theta0[0], s.theta0[1], s.theta0[2], s.theta0[3]};
  clamp_inside(theta);
  // coarse stage: the equation-error estimate (also the identifiability check: it throws when
  // the log does not excite a weight); the fine stage starts from whichever of it and theta0
  // simulates the log better
  r.start = "theta0";
  if (s.two_stage) {
    double ee[4] = {};
    const auto th = solve_equation_error(equation_error_rows(model, o, log, s.step), n, r.regressor_condition);
    for (int i = 0; i < n; ++i) ee[i] = r.theta_coarse[static_cast<std::size_t>(i)] = th[static_cast<std::size_t>(i)];
    clamp_inside(ee);
    if (position_sse(model, o, log, s.step, parts, ee) <= position_sse(model, o, log, s.step, parts, theta)) {
      std::copy(ee, ee + 4, theta);
      r.start = "equation-error";
    }
  }
  for (int i = 0; i < n; ++i) r.theta_start[static_cast<std::size_t>(i)] = theta[i];
  {
    bool conv = false;
    const int it = n == 2 ? solve<2>(model, o, log, s, rows, theta, &r.offset, r.report, r.cost, conv, r.stopped)
                          : solve<3>(model, o, log, s, rows, theta, &r.offset, r.report, r.cost, conv, r.stopped);
    r.iterations = it;
    r.converged = conv;
  }
  for (int i = 0; i < 4; ++i) r.theta[static_cast<std::size_t>(i)] = i < n ? theta[i] : 0.0;

  // the Jacobian of the positions at the solution: identifiability (condition of the
  // column-normalised Jacobian) and the standard errors of the weights, sigma^2 (J^T J)^-1 with
  // sigma^2 from the residuals (white measurement noise assumed)
  std::vector<double> ys, dy;
  const int m = s.fit_offset ? n + 1 : n;  // Jacobian columns
  if (n == 2) {
    s.fit_offset ? sensitivities<2, 3>(model, o, log, s.step, parts, theta, ys, dy, r.offset) : sensitivities<2>(model, o, log, s.step, parts, theta, ys, dy);
  } else {
    s.fit_offset ? sensitivities<3, 4>(model, o, log, s.step, parts, theta, ys, dy, r.offset) : sensitivities<3>(model, o, log, s.step, parts, theta, ys, dy);
  }
  Eigen::MatrixXd jac(static_cast<Eigen::Index>(rows), m);
  double se = 0.0;
  for (std::size_t k = 0; k < rows; ++k) {
    for (int i = 0; i < m; ++i) jac(static_cast<Eigen::Index>(k), i) = dy[k * static_cast<std::size_t>(m) + static_cast<std::size_t>(i)];
    se += (ys[k] - (log.y[k] - r.offset)) * (ys[k] - (log.y[k] - r.offset));
  }
  Eigen::VectorXd norms(m);
  for (int i = 0; i < m; ++i) norms[i] = jac.col(i).norm();
  if (norms.minCoeff() > 0.0) {
    const Eigen::MatrixXd jn = jac * norms.cwiseInverse().asDiagonal();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jn);
    r.condition = svd.singularValues()[m - 1] / svd.singularValues()[0];
    const double sigma2 = se / static_cast<double>(std::max<std::size_t>(1, rows - static_cast<std::size_t>(m)));
    const Eigen::MatrixXd cov = sigma2 * (jac.transpose() * jac).inverse();
    for (int i = 0; i < n; ++i) r.theta_std[static_cast<std::size_t>(i)] = std::sqrt(std::max(0.0, cov(i, i)));
    if (s.fit_offset) r.offset_std = std::sqrt(std::max(0.0, cov(n, n)));
  }
  if (!(r.condition > 1e-8)) r.converged = false;  // a flat direction at the end: no unique fit

  // the fitted simulation, its errors (Appendix A Table 2: sums of squares) and (A.26)
  r.y_sim.assign(rows, 0.0);
  r.p_a_sim.assign(rows, 0.0);
  run(model, o, log, s.step, parts, theta, rows, r.y_sim.data(), r.p_a_sim.data(), r.offset);  // the openings of the fit, not again
  r.position_error = 0.0;
  for (std::size_t k = 0; k < rows; ++k) r.position_error += std::pow(r.y_sim[k] - (log.y[k] - r.offset), 2);
  r.position_rms = std::sqrt(r.position_error / static_cast<double>(rows));
  // (A.26): p_A = (f_l + A_A P_0) / A_A at the measured position (v = 0 and p_B = P_0 assumed)
  const auto& c = model.chamber;
  r.p_a_est.resize(rows);
  for (std::size_t k = 0; k < rows; ++k) r.p_a_est[k] = (model.load.force_with(log.y[k] - r.offset, theta) + c.area_a * c.ambient_pressure) / c.area_a;
  if (!log.p_a.empty()) {
    double sp = 0.0, sa = 0.0;
    for (std::size_t k = 0; k < rows; ++k) {
      sp += std::pow(r.p_a_sim[k] - log.p_a[k], 2);
      sa += std::pow(r.p_a_est[k] - log.p_a[k], 2);
    }
    r.pressure_error = sp;
    r.pressure_rms = std::sqrt(sp / static_cast<double>(rows));
    r.pressure_error_a26 = sa;
    r.pressure_rms_a26 = std::sqrt(sa / static_cast<double>(rows));
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace epclutch::identification
