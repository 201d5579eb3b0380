// SPDX-License-Identifier: Apache-2.0
#pragma once
// The model step of the Kalman filters with its Jacobian (forward-mode slopes of the flow
// functions), and the two predictions that call it (EKF: the Jacobian; UKF: the sigma points):
// template definitions that kalman.cpp includes and instantiates, so that the filters' update
// stays one translation unit (split into files, the EKF's update took 20 % longer). Internal to
// the estimation floor.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>

#include "cholesky.hpp"
#include "epclutch/estimation/kalman.hpp"

namespace epclutch::estimation {

using detail::cholesky;

namespace {

//! A value with its derivative along one direction (forward mode), for the slope of the flow
//! functions in the Jacobian. Members a and v as ceres::Jet, so the pressure-ratio functions
//! bound the slope of sqrt(1 - r^2) at equal pressures (physics::sqrt_bounded_slope).
template <class T>
struct Slope {
  T a = 0, v = 0;
  Slope() = default;
  Slope(T value, T slope) : a(value), v(slope) {}
  template <class U>
    requires std::is_arithmetic_v<U>
  Slope(U value) : a(T(value)), v(0) {}  // NOLINT: constants enter as T(c)
  friend Slope operator+(Slope x, Slope y) { return {x.a + y.a, x.v + y.v}; }
  friend Slope operator-(Slope x, Slope y) { return {x.a - y.a, x.v - y.v}; }
  friend Slope operator-(Slope x) { return {-x.a, -x.v}; }
  friend Slope operator*(Slope x, Slope y) { return {x.a * y.a, x.a * y.v + x.v * y.a}; }
  friend Slope operator/(Slope x, Slope y) { return {x.a / y.a, (x.v * y.a - x.a * y.v) / (y.a * y.a)}; }
  Slope& operator+=(Slope y) { return *this = *this + y; }
  Slope& operator-=(Slope y) { return *this = *this - y; }
  friend bool operator<(Slope x, Slope y) { return x.a < y.a; }
  friend bool operator<=(Slope x, Slope y) { return x.a <= y.a; }
  friend bool operator>(Slope x, Slope y) { return x.a > y.a; }
  friend bool operator>=(Slope x, Slope y) { return x.a >= y.a; }
  friend bool operator==(Slope x, Slope y) { return x.a == y.a; }
  friend bool operator!=(Slope x, Slope y) { return x.a != y.a; }
};

}  // namespace

template <class D, class P, class T>
void KalmanFront<D, P, T>::model_step(KalmanVector<T>& x, T os, T oe, T* jac, bool physical_rows_only) const noexcept {
  using std::abs;
  const auto& b = this->p_.base;
  const auto& m = b.model;
  const auto& c = m.chamber;
  const T h = T(b.step), mass = T(m.mass), rt = this->rt_;
  const T y = x[0], v = x[1], ma = x[2], mb = x[3], z = x[4];
  const auto id = static_cast<std::size_t>(d_index_);
  const T d = x[id];
  const int fi = d_index_ + 1;
  const T cs = n_flow_ > 0 ? x[static_cast<std::size_t>(fi)] : T(1), ce = n_flow_ > 0 ? x[static_cast<std::size_t>(fi + 1)] : T(1);
  const T va = physics::volume_a(c, y), vb = physics::volume_b(c, y);
  const T pa = rt * ma / va, pb = rt * mb / vb;
  T phi[physics::kMaxBasisFunctions], dphi[physics::kMaxBasisFunctions];
  m.load.basis.evaluate(y, phi);
  T fl = 0, dfl = 0;
  if (jac != nullptr) m.load.basis.evaluate_slope(y, dphi);
  for (int i = 0; i < n_theta_; ++i) {
    fl += phi[i] * x[static_cast<std::size_t>(5 + i)];
    if (jac != nullptr) dfl += dphi[i] * x[static_cast<std::size_t>(5 + i)];
  }
  const T fc = T(m.friction.coulomb), kz = T(m.friction.stiffness);
  const T acc = (-fl - d * v - fc * z + physics::pressure_force(c, pa, pb)) / mass;  // (5.5b)
  // the two valves' flows apart, each scaled by its flow capacity (5.5d)
  const Slope<T> ws = physics::valve_flow(m.flow, c.ambient_pressure, Slope<T>(pa, T(1)), Slope<T>(os, T(0)), Slope<T>(T(0), T(0)));
  const Slope<T> we = physics::valve_flow(m.flow, c.ambient_pressure, Slope<T>(pa, T(1)), Slope<T>(T(0), T(0)), Slope<T>(oe, T(0)));
  const Slope<T> wv = Slope<T>(cs, T(0)) * ws + Slope<T>(ce, T(0)) * we;
  const Slope<T> wr = physics::restriction_flow(m.flow, c.ambient_pressure, Slope<T>(pb, T(1)));
  const T sv = v > T(0) ? T(1) : (v < T(0) ? T(-1) : T(0));
  const T zd = kz / fc * (v - abs(v) * z);  // (5.5c)

  KalmanVector<T> next = x;
  next[0] = y + h * v;
  next[1] = v + h * acc;
  next[2] = ma + h * wv.a;
  next[3] = mb + h * wr.a;
  next[4] = z + h * zd;

  const int n = n_;
  auto J = [&](int i, int k) -> T& { return jac[i * n + k]; };
  if (jac != nullptr) {
    const int rows = physical_rows_only ? 5 : n;
    for (int i = 0; i < rows * n; ++i) jac[i] = T(0);
    for (int i = 0; i < rows; ++i) J(i, i) = T(1);
    const T aa = T(c.area_a), ab = T(c.area_b);
    const T dpa_dy = -pa * aa / va, dpb_dy = pb * ab / vb;
    J(0, 1) = h;
    J(1, 0) = h / mass * (-dfl + aa * dpa_dy - ab * dpb_dy);
    J(1, 1) = T(1) - h * d / mass;
    J(1, 2) = h * aa * rt / (va * mass);
    J(1, 3) = -h * ab * rt / (vb * mass);
    J(1, 4) = -h * fc / mass;
    for (int i = 0; i < n_theta_; ++i) J(1, 5 + i) = -h * phi[i] / mass;
    J(1, d_index_) = -h * v / mass;
    J(2, 0) = h * wv.v * dpa_dy;
    J(2, 2) = T(1) + h * wv.v * rt / va;
    if (n_flow_ > 0) {
      J(2, fi) = h * ws.a;
      J(2, fi + 1) = h * we.a;
    }
    J(3, 0) = h * wr.v * dpb_dy;
    J(3, 3) = T(1) + h * wr.v * rt / vb;
    J(4, 1) = h * kz / fc * (T(1) - sv * z);
    J(4, 4) = T(1) - h * kz / fc * abs(v);
  }
  auto freeze_row = [&](int i) {
    if (jac == nullptr) return;
    for (int k = 0; k < n; ++k) J(i, k) = T(0);
  };
  // |z| <= 1 (5.2.4), masses positive, the inelastic end stops of the plant
  if (next[4] > T(1) || next[4] < T(-1)) {
    next[4] = std::clamp(next[4], T(-1), T(1));
    freeze_row(4);
  }
  const T m_min = T(1e-3 * physics::mass_from_pressure(c, c.ambient_pressure, c.volume_a0));
  if (next[2] < m_min) {
    next[2] = m_min;
    freeze_row(2);
  }
  if (next[3] < m_min) {
    next[3] = m_min;
    freeze_row(3);
  }
  const T stroke = T(m.stroke);
  if (next[0] <= T(0) || next[0] >= stroke) {
    const bool low = next[0] <= T(0);
    next[0] = low ? T(0) : stroke;
    freeze_row(0);
    if (low ? next[1] < T(0) : next[1] > T(0)) {
      next[1] = T(0);
      freeze_row(1);
    }
  }
  x = next;
}

// --- EKF -------------------------------------------------------------------------------------

// The augmented model's parameter rows (theta, D, the flow scales: index >= 5) are the identity in
// every step's Jacobian F and so in their product J = [[A, B], [0, I]] (A 5 x 5 over the physical
// states, B 5 x (n - 5)). The prediction uses that structure; every sum it keeps is the dense
// product's, term for term in the same order, so the result is the dense product's (a term it
// leaves out is an exact zero, and x + 0 is x).
template <class T>
void BasicExtendedKalmanFilter<T>::predict() noexcept {
  constexpr int kPhys = 5;
  constexpr auto W = static_cast<std::size_t>(kMaxKalmanStates);
  const int n = this->n_;
  KalmanVector<T> x;
  this->to_vector(x);
  // the rows of J over the physical states, row stride W (columns n .. W - 1 stay zero)
  std::array<T, kPhys * W> j_a{}, j_b{};
  T* j = j_a.data();     // J so far
  T* rows = j_b.data();  // the next J (the two swap each step)
  for (int i = 0; i < kPhys; ++i) j[static_cast<std::size_t>(i) * W + static_cast<std::size_t>(i)] = T(1);
  std::array<T, kPhys * kMaxKalmanStates> f{};  // a step's Jacobian: its first five rows, stride n
  for (int s = 0; s < this->steps_; ++s) {
    T os = 0, oe = 0;
    this->openings(s, os, oe);
    this->model_step(x, os, oe, f.data(), true);
    // the new rows F J, a column at a time (the column of J's rows in registers); F's zeros give
    // exact zero terms, so skipping them is the same sum
    for (int c = 0; c < n; ++c) {
      const auto ac = static_cast<std::size_t>(c);
      T t[kPhys];
      for (int k = 0; k < kPhys; ++k) t[k] = j[static_cast<std::size_t>(k) * W + ac];
      for (int r = 0; r < kPhys; ++r) {
        const T* fr = &f[static_cast<std::size_t>(r * n)];
        T acc = T(0);
        for (int k = 0; k < kPhys; ++k) acc += fr[k] * t[k];
        // the parameter rows of J are unit rows: F(r, c) J(c, .) adds F(r, c) in column c
        if (c >= kPhys) acc += fr[c];
        rows[static_cast<std::size_t>(r) * W + ac] = acc;
      }
    }
    std::swap(j, rows);
  }
  this->from_vector(x);
  // P = Js P Js^T, Js = S^-1 J S in the scaled units: its first five rows; the others are unit rows,
  // so (Js P) keeps P's rows there and the block of P over the parameters is unchanged
  auto& p = this->x_.p;
  const auto& sc = this->scale_;
  std::array<std::array<T, kMaxKalmanStates>, kPhys> js{};
  std::array<std::array<T, kMaxKalmanStates>, kMaxKalmanStates> m{};
  for (int r = 0; r < kPhys; ++r) {
    const auto ar = static_cast<std::size_t>(r);
    for (int c = 0; c < n; ++c) {
      const auto ac = static_cast<std::size_t>(c);
      js[ar][ac] = j[ar * W + ac] * sc[ac] / sc[ar];
    }
  }
  for (int r = 0; r < kPhys; ++r) {
    const auto ar = static_cast<std::size_t>(r);
    for (int c = 0; c < n; ++c) {
      T s = 0;
      for (int k = 0; k < n; ++k) s += js[ar][static_cast<std::size_t>(k)] * p[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)];
      m[ar][static_cast<std::size_t>(c)] = s;
    }
  }
  for (int r = kPhys; r < n; ++r) m[static_cast<std::size_t>(r)] = p[static_cast<std::size_t>(r)];
  for (int c = 0; c < kPhys; ++c) {
    const auto ac = static_cast<std::size_t>(c);
    for (int r = c; r < n; ++r) {
      const auto ar = static_cast<std::size_t>(r);
      T s = 0;
      for (int k = 0; k < n; ++k) s += m[ar][static_cast<std::size_t>(k)] * js[ac][static_cast<std::size_t>(k)];
      p[ar][ac] = s;
      p[ac][ar] = s;
    }
  }
}

// --- UKF -------------------------------------------------------------------------------------

template <class T>
void BasicUnscentedKalmanFilter<T>::predict() noexcept {
  using std::sqrt;
  const int n = this->n_;
  const auto& b = this->p_.base;
  const auto& sc = this->scale_;
  auto& p = this->x_.p;
  std::array<std::array<T, kMaxKalmanStates>, kMaxKalmanStates> l{};
  if (!cholesky(p, n, l)) {
    // lost to rounding (float): once more with a jitter of 1e-6 of the mean variance
    T tr = 0;
    for (int i = 0; i < n; ++i) tr += p[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)];
    for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)] += T(1e-6) * tr / T(n);
    if (!cholesky(p, n, l)) {
      p[0][0] = T(NAN);  // not positive definite: the status reports it
      return;
    }
  }
  KalmanVector<T> mean;
  this->to_vector(mean);
  // sigma points mean +- sqrt(n) L e_k, physical units; masses kept positive
  std::array<KalmanVector<T>, 2 * kMaxKalmanStates> pts{};
  const T spread = sqrt(T(n));
  const auto& c = b.model.chamber;
  const T m_min = T(1e-3 * physics::mass_from_pressure(c, c.ambient_pressure, c.volume_a0));
  for (int k = 0; k < n; ++k) {
    for (int sgn = 0; sgn < 2; ++sgn) {
      auto& q = pts[static_cast<std::size_t>(2 * k + sgn)];
      for (int i = 0; i < n; ++i) {
        const auto ai = static_cast<std::size_t>(i);
        const T dx = spread * l[ai][static_cast<std::size_t>(k)] * sc[ai];
        q[ai] = mean[ai] + (sgn == 0 ? dx : -dx);
      }
      q[2] = std::max(q[2], m_min);
      q[3] = std::max(q[3], m_min);
      q[4] = std::clamp(q[4], T(-1), T(1));
      q[0] = std::clamp(q[0], T(0), T(b.model.stroke));
      for (int i = this->d_index_ + 1; i < n; ++i) q[static_cast<std::size_t>(i)] = std::max(q[static_cast<std::size_t>(i)], T(0.05));
    }
  }
  const int np = 2 * n;
  for (int s = 0; s < this->steps_; ++s) {
    T os = 0, oe = 0;
    this->openings(s, os, oe);
    for (int k = 0; k < np; ++k) this->model_step(pts[static_cast<std::size_t>(k)], os, oe, nullptr);
  }
  const T w = T(1) / T(np);
  KalmanVector<T> avg{};
  for (int k = 0; k < np; ++k) {
    for (int i = 0; i < n; ++i) avg[static_cast<std::size_t>(i)] += w * pts[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
  }
  for (int r = 0; r < n; ++r) {
    for (int cc = 0; cc <= r; ++cc) {
      T s = 0;
      for (int k = 0; k < np; ++k) {
        const auto& q = pts[static_cast<std::size_t>(k)];
        s += (q[static_cast<std::size_t>(r)] - avg[static_cast<std::size_t>(r)]) * (q[static_cast<std::size_t>(cc)] - avg[static_cast<std::size_t>(cc)]);
      }
      s = w * s / (sc[static_cast<std::size_t>(r)] * sc[static_cast<std::size_t>(cc)]);
      p[static_cast<std::size_t>(r)][static_cast<std::size_t>(cc)] = s;
      p[static_cast<std::size_t>(cc)][static_cast<std::size_t>(r)] = s;
    }
  }
  this->from_vector(avg);
}

}  // namespace epclutch::estimation
