// SPDX-License-Identifier: Apache-2.0
#include "epclutch/control/analysis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <thread>
#include <vector>

#include "epclutch/parallel.hpp"

namespace epclutch::control {
namespace {

//! Nelder-Mead minimisation of f over R^N from x0 with initial simplex steps `step`.
template <std::size_t N, class F>
std::array<double, N> nelder_mead(F&& f, std::array<double, N> x0, const std::array<double, N>& step, int iterations,
                                  double& fbest) {
  std::array<std::array<double, N>, N + 1> s{};
  std::array<double, N + 1> v{};
  s[0] = x0;
  for (std::size_t i = 0; i < N; ++i) {
    s[i + 1] = x0;
    s[i + 1][i] += step[i];
  }
  for (std::size_t i = 0; i <= N; ++i) v[i] = f(s[i]);
  for (int it = 0; it < iterations; ++it) {
    std::array<std::size_t, N + 1> idx{};
    for (std::size_t i = 0; i <= N; ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    const std::size_t best = idx[0], worst = idx[N], second = idx[N - 1];
    std::array<double, N> c{};  // centroid of all but the worst
    for (std::size_t j = 0; j <= N; ++j) {
      if (j == worst) continue;
      for (std::size_t i = 0; i < N; ++i) c[i] += s[j][i] / static_cast<double>(N);
    }
    auto along = [&](double t) {
      std::array<double, N> x{};
      for (std::size_t i = 0; i < N; ++i) x[i] = c[i] + t * (s[worst][i] - c[i]);
      return x;
    };
    const auto xr = along(-1.0);
    const double fr = f(xr);
    if (fr < v[best]) {
      const auto xe = along(-2.0);
      const double fe = f(xe);
      if (fe < fr) {
        s[worst] = xe;
        v[worst] = fe;
      } else {
        s[worst] = xr;
        v[worst] = fr;
      }
    } else if (fr < v[second]) {
      s[worst] = xr;
      v[worst] = fr;
    } else {
      const auto xc = along(fr < v[worst] ? -0.5 : 0.5);
      const double fc = f(xc);
      if (fc < std::min(fr, v[worst])) {
        s[worst] = xc;
        v[worst] = fc;
      } else {  // shrink towards the best
        for (std::size_t j = 0; j <= N; ++j) {
          if (j == best) continue;
          for (std::size_t i = 0; i < N; ++i) s[j][i] = s[best][i] + 0.5 * (s[j][i] - s[best][i]);
          v[j] = f(s[j]);
        }
      }
    }
  }
  std::size_t b = 0;
  for (std::size_t i = 1; i <= N; ++i) {
    if (v[i] < v[b]) b = i;
  }
  fbest = v[b];
  return s[b];
}

struct RayProblem {
  const SwitchedControllerParams& p;
  double limit;
  double w[3];
  long evaluations = 0;  // of this copy: each thread counts its own

  //! xi on the ray eta = rho d.
  Xi point(const double d[3], double rho) const {
    return {rho * d[0] / std::sqrt(w[0]), rho * d[1] / std::sqrt(w[1]), rho * d[2] / std::sqrt(w[2])};
  }
  bool outside(const double d[3], double rho, double x1s) {
    ++evaluations;
    const Xi xi = point(d, rho);
    const LoadView l = LoadView::of(p.model);
    return !(std::abs(backstepping_flow(p.model, l, p.local, x1s + xi.xi1, xi)) <= limit);
  }
  //! First crossing radius along the ray (infinity if none below rho_max).
  double first_crossing(const double d[3], double x1s) {
    double lo = 1e-12, hi = lo;
    constexpr double rho_max = 1e3;
    while (!outside(d, hi, x1s)) {
      lo = hi;
      hi *= 1.02;
      if (hi > rho_max) return std::numeric_limits<double>::infinity();
    }
    for (int i = 0; i < 60 && (hi - lo) > 1e-13 * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (outside(d, mid, x1s)) {
        hi = mid;
      } else {
        lo = mid;
      }
    }
    return hi;
  }
  //! V_1 at the first crossing for (polar, azimuth, x1s); x1s clamped to the range.
  double level(const std::array<double, 3>& q, double x1s_min, double x1s_max) {
    const double d[3] = {std::sin(q[0]) * std::cos(q[1]), std::sin(q[0]) * std::sin(q[1]), std::cos(q[0])};
    const double x1s = std::clamp(q[2], x1s_min, x1s_max);
    const double rho = first_crossing(d, x1s);
    return 0.5 * rho * rho;
  }
};

}  // namespace

namespace {
//! f(i) for i in [0, n) on up to `threads` threads, each with its own copy of `state` (whose
//! evaluations are summed into `evaluations`): the same values in the same places on any number.
template <class F>
void for_each_index(int n, int threads, const RayProblem& state, long& evaluations, F&& f) {
  threads = std::max(1, std::min(threads, n));
  std::vector<RayProblem> states(static_cast<std::size_t>(threads), state);
  run_shares(threads, [&](int t) {
    for (int i = t; i < n; i += threads) f(states[static_cast<std::size_t>(t)], i);
  });
  for (const auto& s : states) evaluations += s.evaluations;
}
}  // namespace

AttractionLevel attraction_level(const SwitchedControllerParams& p, double x1s_min, double x1s_max, int threads) {
  const RayProblem rp0{p, p.model.rt0_umax(), {p.local.alpha1, p.local.beta1, p.local.lambda1}};
  if (threads <= 0) threads = static_cast<int>(std::min(8U, std::max(1U, std::thread::hardware_concurrency())));
  struct Start {
    double value;
    std::array<double, 3> q;
  };
  constexpr int directions = 400, references = 26;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  std::vector<Start> starts(static_cast<std::size_t>(directions * references));
  long evaluations = 0;
  // every start in its own place: the order (and so the sort below) is the single thread's
  for_each_index(directions * references, threads, rp0, evaluations, [&](RayProblem& rp, int k) {
    const int r = k / directions, i = k % directions;
    const double x1s = x1s_min + (x1s_max - x1s_min) * r / (references - 1);
    const double z = 1.0 - 2.0 * (i + 0.5) / directions;
    const std::array<double, 3> q{std::acos(z), golden * i, x1s};
    starts[static_cast<std::size_t>(k)] = {rp.level(q, x1s_min, x1s_max), q};
  });
  std::sort(starts.begin(), starts.end(), [](const Start& a, const Start& b) { return a.value < b.value; });
  AttractionLevel out;
  out.epsilon = std::numeric_limits<double>::infinity();
  const int refined = static_cast<int>(std::min<std::size_t>(8, starts.size()));
  std::vector<double> value(static_cast<std::size_t>(refined));
  std::vector<std::array<double, 3>> at(static_cast<std::size_t>(refined));
  for_each_index(refined, threads, rp0, evaluations, [&](RayProblem& rp, int i) {
    double f = 0.0;
    at[static_cast<std::size_t>(i)] = nelder_mead<3>([&](const std::array<double, 3>& x) { return rp.level(x, x1s_min, x1s_max); },
                                                     starts[static_cast<std::size_t>(i)].q, {0.05, 0.05, 0.02 * (x1s_max - x1s_min) + 1e-6}, 400, f);
    value[static_cast<std::size_t>(i)] = f;
  });
  std::array<double, 3> best_q = starts.front().q;
  for (int i = 0; i < refined; ++i) {
    if (value[static_cast<std::size_t>(i)] < out.epsilon) {
      out.epsilon = value[static_cast<std::size_t>(i)];
      best_q = at[static_cast<std::size_t>(i)];
    }
  }
  const double d[3] = {std::sin(best_q[0]) * std::cos(best_q[1]), std::sin(best_q[0]) * std::sin(best_q[1]), std::cos(best_q[0])};
  out.x1s_worst = std::clamp(best_q[2], x1s_min, x1s_max);
  out.xi_worst = rp0.point(d, std::sqrt(2.0 * out.epsilon));
  out.evaluations = evaluations;
  return out;
}

const char* analysis_build() { return __DATE__ " " __TIME__; }

double alpha_ratio_limit(const ControlModelParams& m, double x1, double x1s) noexcept {
  const LoadView l = LoadView::of(m);
  auto P = [&](double x) { return m.volume(x) * (l.force(x) + m.area * m.ambient_pressure); };
  const double factor = m.mass / (2.0 * m.area);
  if (std::abs(x1 - x1s) < 1e-9) {
    const double v = m.volume(x1s);
    const double dp = m.area * (l.force(x1s) + m.area * m.ambient_pressure) + v * l.slope(x1s);
    return factor * std::abs(v * dp / m.area);
  }
  return factor * std::abs((P(x1) - P(x1s)) / std::log(m.volume(x1) / m.volume(x1s)));
}

AlphaRatioBound alpha_ratio_bound(const ControlModelParams& m, double x_max) {
  AlphaRatioBound out;
  out.bound = std::numeric_limits<double>::infinity();
  constexpr int n = 200;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double x1 = x_max * i / n, x1s = x_max * j / n;
      const double r = alpha_ratio_limit(m, x1, x1s);
      if (r < out.bound) out = {r, x1, x1s};
    }
  }
  double f = 0.0;
  auto clamped = [&](const std::array<double, 2>& q) {
    return alpha_ratio_limit(m, std::clamp(q[0], 0.0, x_max), std::clamp(q[1], 0.0, x_max));
  };
  const auto q = nelder_mead<2>(clamped, {out.x1, out.x1s}, {x_max / n, x_max / n}, 300, f);
  if (f < out.bound) out = {f, std::clamp(q[0], 0.0, x_max), std::clamp(q[1], 0.0, x_max)};
  return out;
}

MlBound ml_bound(const ControlModelParams& m, double x_max) {
  const auto& e = m.load.basis.exponential_params();
  auto at = [&](double x) {
    const double v = m.volume(x);
    return (m.area * (e.k * (1.0 - std::exp(-e.l * x)) + m.area * m.ambient_pressure) + v * e.k * e.l * std::exp(-e.l * x)) /
           (m.area * x + v);
  };
  MlBound b;
  b.at_x_max = at(x_max);
  b.worst = b.at_x_max;
  for (int i = 1; i <= 2500; ++i) b.worst = std::min(b.worst, at(x_max * i / 2500));
  return b;
}

}  // namespace epclutch::control
