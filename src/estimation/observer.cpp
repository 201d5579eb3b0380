// SPDX-License-Identifier: Apache-2.0
#include "epclutch/estimation/observer.hpp"

#include <algorithm>
#include <cmath>

namespace epclutch::estimation {
namespace {

//! Projection of theta_hat and D_hat onto their bounds.
template <class T, class Bounds>
void project_load(const Bounds& b, int n, AdaptedLoad<T>& l) noexcept {
  for (int i = 0; i < n; ++i) {
    auto& t = l.theta[static_cast<std::size_t>(i)];
    t = std::clamp(t, T(b.theta_min), T(b.theta_max));
  }
  l.d = std::clamp(l.d, T(b.d_min), T(b.d_max));
}

//! (5.14) theta dot = -Gamma phi (ydot - v), (5.17 corrected) D dot = -gamma_D v (ydot - v); with
//! ydot dt = dy both are multiples of e = h v - dy (6.1.1). Adds the increments to `l`.
template <class T>
void adapt_load(const LoadAdaptation& a, T h, T v_hat, T dy, T y_load, const T* phi, int n, AdaptedLoad<T>& l) noexcept {
  const T e = h * v_hat - dy;
  const T gm = adaptation_gain(a, y_load);
  for (int i = 0; i < n; ++i) l.theta[static_cast<std::size_t>(i)] += gm * phi[i] * e;
  l.d += T(a.gamma_d) * v_hat * e;
}

//! One sample of an observer `o` with state `x` and intake `in`: the measurement intake, the
//! Euler steps at the observer's step, the held sample. `first(y)` runs on the first sample.
template <class T, class Obs, class First>
bool run_sample(const ObserverModel& m, MeasurementIntake<T>& in, ChamberEstimate<T>& x, Obs& o, const Measurement& meas,
                const ValveCommand& u, First&& first) noexcept {
  T y = 0;
  if (!in.begin(m, meas, u, x, y)) return false;
  if (in.first()) first(y);
  const T dy = y - x.y_meas;
  const int n = static_cast<int>(std::lround(m.sample_period / m.step));
  for (int j = 0; j < n; ++j) {
    T os = 0, oe = 0;
    in.openings(m, j, os, oe);
    o.euler_step(y, j == 0 ? dy : T(0), os, oe, in.adapting());
  }
  x.y_meas = y;
  in.end();
  return true;
}

}  // namespace

// --- reduced-order (5.6) ---------------------------------------------------------------------

template <class T>
void BasicReducedOrderObserver<T>::euler_step(T y, T dy, T os, T oe, bool) noexcept {
  const auto& m = p_.base.model;
  T phi[physics::kMaxBasisFunctions];
  std::array<T, 4> theta{};
  for (std::size_t i = 0; i < 4; ++i) theta[i] = T(p_.theta[i]);
  const T fl = load_force_into(m.load.basis, y, theta, phi);
  const auto inc = chamber_increments(p_.base, rt_, x_, y, dy, os, oe, fl, T(p_.d), T(m.friction.coulomb));
  apply_chamber_increments(p_.base, inc, x_);
}

template <class T>
Status BasicReducedOrderObserver<T>::update(const Measurement& meas, const ValveCommand& u) noexcept {
  if (!run_sample(p_.base, in_, x_, *this, meas, u, [](T) {})) return Status::QueueOverflow;
  return sample_status(p_.base, rt_, x_, true);
}

template <class T>
StateEstimate BasicReducedOrderObserver<T>::estimate() const noexcept {
  StateEstimate e = chamber_state_estimate(p_.base, rt_, x_);
  e.theta = p_.theta;
  e.d = p_.d;
  return e;
}

// --- adaptive reduced-order (5.6), (5.14), (5.17) --------------------------------------------

template <class T>
BasicAdaptiveReducedOrderObserver<T>::BasicAdaptiveReducedOrderObserver(const AdaptiveReducedOrderObserverParams& p) noexcept
    : Front(p, p.freeze) {
  for (std::size_t i = 0; i < 4; ++i) x_.theta[i] = T(p_.theta0[i]);
  x_.d = T(p_.d0);
}

template <class T>
void BasicAdaptiveReducedOrderObserver<T>::euler_step(T y, T dy, T os, T oe, bool adapt) noexcept {
  const auto& m = p_.base.model;
  const int n = m.load.basis.size();
  T phi[physics::kMaxBasisFunctions];
  const T fl = load_force_into(m.load.basis, y, x_.theta, phi);
  const auto inc = chamber_increments<T>(p_.base, rt_, x_, y, dy, os, oe, fl, x_.d, T(m.friction.coulomb));
  AdaptedLoad<T> next = x_;
  if (adapt) adapt_load(p_.adaptation, T(p_.base.step), x_.v_hat, dy, y, phi, n, next);
  apply_chamber_increments<T>(p_.base, inc, x_);
  static_cast<AdaptedLoad<T>&>(x_) = next;
  project_load(p_.adaptation, n, static_cast<AdaptedLoad<T>&>(x_));
}

template <class T>
Status BasicAdaptiveReducedOrderObserver<T>::update(const Measurement& meas, const ValveCommand& u) noexcept {
  if (!run_sample<T>(p_.base, in_, x_, *this, meas, u, [](T) {})) return Status::QueueOverflow;
  return sample_status<T>(p_.base, rt_, x_, std::isfinite(x_.d) && std::isfinite(x_.theta[0]));
}

// --- full-order (5.23) -----------------------------------------------------------------------

template <class T>
BasicFullOrderObserver<T>::BasicFullOrderObserver(const FullOrderObserverParams& p) noexcept : Front(p, p.freeze) {
  x_.y_hat = x_.y_meas;
  for (std::size_t i = 0; i < 4; ++i) x_.theta[i] = T(p_.theta0[i]);
  x_.d = T(p_.d0);
}

template <class T>
void BasicFullOrderObserver<T>::euler_step(T y, T dy, T os, T oe, bool adapt) noexcept {
  const auto& m = p_.base.model;
  const int n = m.load.basis.size();
  const T h = T(p_.base.step);
  T phi[physics::kMaxBasisFunctions];
  // the load at the position estimate (5.23b)
  const T fl = load_force_into(m.load.basis, x_.y_hat, x_.theta, phi);
  const auto inc = chamber_increments<T>(p_.base, rt_, x_, y, dy, os, oe, fl, x_.d, T(m.friction.coulomb));
  // (5.23a): y_hat dot = v + l_y (y - y_hat)
  const T dyh = h * (x_.v_hat + T(p_.l_y) * (y - x_.y_hat));
  AdaptedLoad<T> next = x_;
  if (adapt) adapt_load(p_.adaptation, h, x_.v_hat, dy, x_.y_hat, phi, n, next);
  apply_chamber_increments<T>(p_.base, inc, x_);
  x_.y_hat = std::clamp(x_.y_hat + dyh, T(0), T(m.stroke));  // end stops as in the plant
  static_cast<AdaptedLoad<T>&>(x_) = next;
  project_load(p_.adaptation, n, static_cast<AdaptedLoad<T>&>(x_));
}

template <class T>
Status BasicFullOrderObserver<T>::update(const Measurement& meas, const ValveCommand& u) noexcept {
  if (!run_sample<T>(p_.base, in_, x_, *this, meas, u, [this](T y) { x_.y_hat = y; })) return Status::QueueOverflow;
  return sample_status<T>(p_.base, rt_, x_, std::isfinite(x_.y_hat) && std::isfinite(x_.d) && std::isfinite(x_.theta[0]));
}

// --- full-order with the changes of 7.2 -------------------------------------------------------

template <class T>
BasicFilteredFullOrderObserver<T>::BasicFilteredFullOrderObserver(const FilteredFullOrderObserverParams& p) noexcept
    : Front(p, p.freeze) {
  x_.y_hat = x_.y_meas;
  for (std::size_t i = 0; i < 4; ++i) x_.theta[i] = T(p_.theta0[i]);
  x_.d = T(p_.d0);
}

template <class T>
void BasicFilteredFullOrderObserver<T>::euler_step(T y, T, T os, T oe, bool adapt) noexcept {
  using std::abs;
  const auto& m = p_.base.model;
  const int n = m.load.basis.size();
  const T h = T(p_.base.step);
  T phi[physics::kMaxBasisFunctions];
  const T fl = load_force_into(m.load.basis, x_.y_hat, x_.theta, phi);
  const T ey = y - x_.y_hat;
  // y_hat dot = v_hat + l_y (y - y_hat) (5.23a) stands in for ydot: the increment h y_hat dot
  const T dyh = h * (x_.v_hat + T(p_.l_y) * ey);
  auto inc = chamber_increments<T>(p_.base, rt_, x_, x_.y_hat, dyh, os, oe, fl, x_.d, T(m.friction.coulomb));
  const T band = T(p_.robust.stop_band), stroke = T(m.stroke);
  const bool near_stop = x_.y_hat <= band || x_.y_hat >= stroke - band;
  if (near_stop) inc.dma -= T(p_.base.l_m) / physics::volume_a(m.chamber, x_.y_hat) * (dyh - h * x_.v_hat);  // no mass injection
  AdaptedLoad<T> next = x_;
  if (adapt && !near_stop && abs(ey) > T(p_.robust.dead_zone)) adapt_load(p_.adaptation, h, x_.v_hat, dyh, x_.y_hat, phi, n, next);
  if (p_.robust.leakage > 0.0) {
    const T sigma = T(p_.robust.leakage) * h;
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      next.theta[k] -= sigma * (x_.theta[k] - T(p_.theta0[k]));
    }
    next.d -= sigma * (x_.d - T(p_.d0));
  }
  apply_chamber_increments<T>(p_.base, inc, x_);
  x_.y_hat += dyh;
  // the inelastic end stops of the plant: no velocity into a stop
  if (x_.y_hat <= T(0)) {
    x_.y_hat = T(0);
    x_.v_hat = std::max(x_.v_hat, T(0));
  } else if (x_.y_hat >= stroke) {
    x_.y_hat = stroke;
    x_.v_hat = std::min(x_.v_hat, T(0));
  }
  static_cast<AdaptedLoad<T>&>(x_) = next;
  project_load(p_.adaptation, n, static_cast<AdaptedLoad<T>&>(x_));
}

template <class T>
Status BasicFilteredFullOrderObserver<T>::update(const Measurement& meas, const ValveCommand& u) noexcept {
  if (!run_sample<T>(p_.base, in_, x_, *this, meas, u, [this](T y) { x_.y_hat = y; })) return Status::QueueOverflow;
  return sample_status<T>(p_.base, rt_, x_, std::isfinite(x_.y_hat) && std::isfinite(x_.d) && std::isfinite(x_.theta[0]));
}

// --- gradient method (5.19)-(5.22) -----------------------------------------------------------

template <class T>
BasicGradientObserver<T>::BasicGradientObserver(const GradientObserverParams& p) noexcept : Front(p, p.freeze) {
  for (std::size_t i = 0; i < 4; ++i) x_.theta[i] = T(p_.theta0[i]);
  x_.d = T(p_.d0);
  x_.f = T(p_.f0);
}

template <class T>
void BasicGradientObserver<T>::euler_step(T y, T dy, T os, T oe, bool adapt) noexcept {
  const auto& m = p_.base.model;
  const auto& g = p_.gradient;
  const int n = m.load.basis.size();
  const T h = T(p_.base.step);
  const T mass = T(m.mass);
  T phi[physics::kMaxBasisFunctions];
  const T fl = load_force_into(m.load.basis, y, x_.theta, phi);
  const auto inc = chamber_increments<T>(p_.base, rt_, x_, y, dy, os, oe, fl, x_.d, x_.f);
  // filters 1/(1 + t_d s)^2: x1' = x2, x2' = (u - x1 - 2 t_d x2) / t_d^2 (Figure 5.7)
  const T td = T(g.t_d), td2 = td * td;
  auto filter = [&](std::array<T, 2>& s, T u) {
    const T a = (u - s[0] - T(2) * td * s[1]) / td2;
    s[0] += h * s[1];
    s[1] += h * a;
    return a;
  };
  const T y_acc = (y - x_.y_f[0] - T(2) * td * x_.y_f[1]) / td2;  // s^2/(1 + t_d s)^2 y
  const T yd_f = -x_.y_f[1];                                      // ydot_f = -s/(1 + t_d s)^2 y
  const T z_f = -x_.z_f[0];
  const T r_f = x_.r_f[0];
  T pred = yd_f * x_.d + z_f * x_.f + r_f;
  for (int i = 0; i < n; ++i) pred -= x_.phi_f[static_cast<std::size_t>(i)][0] * x_.theta[static_cast<std::size_t>(i)];
  const T eps = y_acc - pred / mass;  // (5.19): prediction error of the filtered acceleration
  std::array<T, physics::kMaxBasisFunctions> dth{};
  T dd = 0, df = 0;
  if (adapt) {
    for (int i = 0; i < n; ++i) {
      dth[static_cast<std::size_t>(i)] = -h * T(g.lambda_theta) / mass * eps * x_.phi_f[static_cast<std::size_t>(i)][0];  // (5.20)
    }
    dd = h * T(g.lambda_d) / mass * eps * yd_f;  // (5.21)
    df = h * T(g.lambda_f) / mass * eps * z_f;   // (5.22)
  }
  for (int i = 0; i < n; ++i) filter(x_.phi_f[static_cast<std::size_t>(i)], phi[i]);
  filter(x_.y_f, y);
  filter(x_.z_f, x_.z_hat);
  filter(x_.r_f, inc.pressure_force);

  apply_chamber_increments<T>(p_.base, inc, x_);
  for (int i = 0; i < n; ++i) x_.theta[static_cast<std::size_t>(i)] += dth[static_cast<std::size_t>(i)];
  x_.d += dd;
  x_.f += df;
  project_load(g, n, static_cast<AdaptedLoad<T>&>(x_));
  x_.f = std::clamp(x_.f, T(g.f_min), T(g.f_max));
}

template <class T>
Status BasicGradientObserver<T>::update(const Measurement& meas, const ValveCommand& u) noexcept {
  if (!run_sample<T>(p_.base, in_, x_, *this, meas, u, [this](T y) { x_.y_f = {y, T(0)}; })) return Status::QueueOverflow;
  return sample_status<T>(p_.base, rt_, x_, std::isfinite(x_.d) && std::isfinite(x_.theta[0]));
}

template class BasicReducedOrderObserver<double>;
template class BasicReducedOrderObserver<float>;
template class BasicAdaptiveReducedOrderObserver<double>;
template class BasicAdaptiveReducedOrderObserver<float>;
template class BasicFullOrderObserver<double>;
template class BasicFullOrderObserver<float>;
template class BasicFilteredFullOrderObserver<double>;
template class BasicFilteredFullOrderObserver<float>;
template class BasicGradientObserver<double>;
template class BasicGradientObserver<float>;

}  // namespace epclutch::estimation
