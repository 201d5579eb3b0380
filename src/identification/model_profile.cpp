// SPDX-License-Identifier: Apache-2.0
// The profile of the cost in one or two fitted keys (model_fit.hpp): the likelihood-ratio
// interval beside the Jacobian's and the bootstrap's.
// GCC 12 at -O3 reports null dereferences inside Eigen's dynamic-size reductions: false
// positives, silenced for this file only (as in model_fit.cpp).
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <ceres/ceres.h>

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "epclutch/identification/model_fit.hpp"
#include "model_parts.hpp"

namespace epclutch::identification {

using namespace model_parts;

namespace {
//! The share of a Jacobian half-width by which a profile's may differ and still agree.
constexpr double kAgree = 0.3;
}  // namespace

std::vector<CostProfile> profile(const plant::PlantParams& model, const plant::ValveSetParams& valves, const std::vector<Log>& logs,
                                 const ModelFitSettings& s, const ModelFitResult& fit, const ProfileSettings& p) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(s.parameters.size());
  if (static_cast<int>(fit.parameters.size()) != n || n == 0) throw std::invalid_argument("profile: the fit's parameters are not the settings'");
  if (p.keys.empty() || p.keys.size() > 2) throw std::invalid_argument("profile: one or two keys");
  if (p.points < 3) throw std::invalid_argument("profile: at least 3 points");
  if (!(p.span > 0.0)) throw std::invalid_argument("profile: the span must be > 0");
  std::vector<int> which;
  for (const auto& k : p.keys) {
    const auto it = std::find_if(s.parameters.begin(), s.parameters.end(), [&](const FitParameter& f) { return f.key == k; });
    if (it == s.parameters.end()) throw std::invalid_argument("profile: " + k + " is not a fitted key");
    which.push_back(static_cast<int>(it - s.parameters.begin()));
  }
  std::vector<Slot> slots;
  for (const auto& q : s.parameters) slots.push_back({q.key, scale_of(q)});
  const auto o = openings_of(model, valves, logs, s.step, s.parameters);
  std::size_t rows = 0;
  for (const auto& log : logs) rows += log.t.size();
  // the residuals' variance (mm^2) and the cost's rise at the 95 % interval: 2 dC / sigma^2 is
  // chi-square with one degree of freedom
  const double sigma2 = 2.0 * fit.cost / static_cast<double>(std::max<long>(1, static_cast<long>(rows) - n));
  const double rise = 0.5 * boost::math::quantile(boost::math::chi_squared(1.0), 0.95) * sigma2;

  const int half = p.points / 2;
  // walk w: key which[w / 2] to the left (w even) or the right, each point refitted from its
  // neighbour's solution
  auto walk = [&](int w) {
    std::vector<ProfilePoint> pts;
    const int q = which[static_cast<std::size_t>(w / 2)];
    const double dir = w % 2 == 0 ? -1.0 : 1.0;
    const auto& par = s.parameters[static_cast<std::size_t>(q)];
    const auto& fp = fit.parameters[static_cast<std::size_t>(q)];
    const double se = fp.std_error > 0.0 && std::isfinite(fp.std_error) ? fp.std_error : 0.05 * std::max(std::abs(fp.value), 1e-12);
    const double h = p.span * 1.96 * se / half;
    double x[kMaxParameters] = {};
    for (int i = 0; i < n; ++i) x[i] = fit.parameters[static_cast<std::size_t>(i)].value / slots[static_cast<std::size_t>(i)].scale;
    for (int j = 1; j <= half; ++j) {
      const double v = fp.value + dir * j * h;
      if (v < par.lower || v > par.upper) break;  // the box ends the walk
      x[q] = v / slots[static_cast<std::size_t>(q)].scale;
      ceres::Problem problem;
      add_blocks_n(n, problem, model, o, logs, s.step, slots, x);
      ProfilePoint pt;
      pt.value = v;
      if (n == 1) {
        double c = 0.0;
        pt.ok = problem.Evaluate(ceres::Problem::EvaluateOptions(), &c, nullptr, nullptr, nullptr) && std::isfinite(c);
        pt.cost = c;
      } else {
        problem.SetManifold(x, new ceres::SubsetManifold(n, {q}));
        ceres::Solver::Summary sum;
        solve_within(problem, x, s.parameters, slots, p.max_iterations, s.function_tolerance, 1, {}, sum);
        pt.ok = sum.termination_type != ceres::FAILURE && std::isfinite(sum.final_cost);
        pt.cost = sum.final_cost;
      }
      pts.push_back(pt);
      if (!pt.ok) break;  // no neighbour to start the next point from
    }
    return pts;
  };
  const int walks = 2 * static_cast<int>(which.size());
  std::vector<std::vector<ProfilePoint>> by_walk(static_cast<std::size_t>(walks));
  on_threads(walks, p.threads, [&](int w) { by_walk[static_cast<std::size_t>(w)] = walk(w); });

  std::vector<CostProfile> out;
  for (std::size_t k = 0; k < which.size(); ++k) {
    const auto& fp = fit.parameters[static_cast<std::size_t>(which[k])];
    CostProfile c;
    c.key = fp.key;
    c.value = fp.value;
    c.threshold = rise;
    c.jacobian_low = fp.value - 1.96 * fp.std_error;
    c.jacobian_high = fp.value + 1.96 * fp.std_error;
    const auto& l = by_walk[2 * k];
    for (auto it = l.rbegin(); it != l.rend(); ++it) c.points.push_back(*it);
    c.points.push_back({fp.value, fit.cost, true});
    for (const auto& pt : by_walk[2 * k + 1]) c.points.push_back(pt);
    // the ends: the first point out from the solution whose cost has risen by the threshold,
    // interpolated linearly with its inner neighbour
    const auto centre = static_cast<std::ptrdiff_t>(l.size());
    auto end_of = [&](std::ptrdiff_t step, double& at, bool& open) {
      open = true;
      at = fp.value;
      for (std::ptrdiff_t i = centre + step; i >= 0 && i < static_cast<std::ptrdiff_t>(c.points.size()); i += step) {
        const auto& a = c.points[static_cast<std::size_t>(i - step)];
        const auto& b = c.points[static_cast<std::size_t>(i)];
        if (!b.ok) break;
        at = b.value;
        if (b.cost - fit.cost >= rise) {
          const double da = a.cost - fit.cost, db = b.cost - fit.cost;
          at = a.value + (b.value - a.value) * std::clamp((rise - da) / (db - da), 0.0, 1.0);
          open = false;
          break;
        }
      }
    };
    end_of(-1, c.low, c.low_open);
    end_of(1, c.high, c.high_open);
    const double jh = 1.96 * fp.std_error;
    c.agrees = jh > 0.0 && !c.low_open && !c.high_open && std::abs((fp.value - c.low) - jh) <= kAgree * jh &&
               std::abs((c.high - fp.value) - jh) <= kAgree * jh;
    c.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace epclutch::identification
