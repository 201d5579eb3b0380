// SPDX-License-Identifier: Apache-2.0
// What the residuals of a fit say (model_fit.hpp): their check against the sensor noise, the
// ranking of the keys missing, the block bootstrap of the intervals.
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

#include "model_parts.hpp"

namespace epclutch::identification {

using namespace model_parts;

namespace {
//! The residual's rms over the sensor noise beyond which autocorrelated residuals are a model
//! error: a correct model leaves the noise (1.00 on the logs of docs/identification.md), the noise
//! estimate is good to a few per cent.
constexpr double kExcessNoise = 1.1;

//! "the bootstrap's spread of KEY is 1.30 times its Jacobian standard error" (the largest ratio).
std::string fmt_ratio(const std::string& key, double ratio, const char* tail) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", ratio);
  return "the bootstrap's spread is at most " + std::string(buf) + " times the Jacobian's standard error (" + key + "); " + tail;
}

}  // namespace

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
      p.start = k == "sensor.offset_m" ? offset : model_value(fitted, valves, k);
      p.lower = -1.0;
      p.upper = 1.0;
      slots.push_back({k, scale_of(p)});
      x[i++] = p.start / slots.back().scale;
    }
  }
  const auto o = openings_of(fitted, valves, logs, step, slots);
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


BootstrapResult bootstrap(const plant::PlantParams& model, const plant::ValveSetParams& valves, const std::vector<Log>& logs,
                          const ModelFitSettings& s, const ModelFitResult& fit, const BootstrapSettings& b) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(s.parameters.size());
  if (static_cast<int>(fit.parameters.size()) != n || n == 0) throw std::invalid_argument("bootstrap: the fit's parameters are not the settings'");
  if (b.resamples < 2) throw std::invalid_argument("bootstrap: at least 2 resamples");
  if (!(b.block_s > 0.0)) throw std::invalid_argument("bootstrap: the block must be longer than 0 s");
  std::vector<Slot> slots;
  for (const auto& p : s.parameters) slots.push_back({p.key, scale_of(p)});
  const auto o = openings_of(model, valves, logs, s.step, s.parameters);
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
  on_threads(b.resamples, b.threads, resample);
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
