// SPDX-License-Identifier: Apache-2.0
#include "epclutch/estimation/kalman.hpp"

#include "cholesky.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace epclutch::estimation {

using detail::cholesky;
namespace {

//! Scaled units of the states (y, v, m_A, m_B, z, theta..., D): mm, dm/s, g, 10 g, -, -, kN s/m.
constexpr double kScaleY = 1e-3, kScaleV = 0.1, kScaleMa = 1e-3, kScaleMb = 1e-2, kScaleD = 1e3;

}  // namespace

// --- the shared front ------------------------------------------------------------------------

template <class D, class P, class T>
KalmanFront<D, P, T>::KalmanFront(const P& p) noexcept : Front(p, p.freeze) {
  auto& x = this->x_;
  const auto& c = p.base.model.chamber;
  n_theta_ = p.base.model.load.basis.size();
  n_flow_ = p.noise.flow_scale0_std > 0.0 ? 2 : 0;
  d_index_ = 5 + n_theta_;
  n_ = 6 + n_theta_ + n_flow_;
  steps_ = std::max(1, static_cast<int>(std::lround(p.base.sample_period / p.base.step)));
  x.y_hat = x.y_meas;
  for (std::size_t i = 0; i < 4; ++i) x.theta[i] = T(p.theta0[i]);
  x.d = T(p.d0);
  x.flow_supply = x.flow_exhaust = T(1);
  scale_ = {};
  scale_[0] = T(kScaleY);
  scale_[1] = T(kScaleV);
  scale_[2] = T(kScaleMa);
  scale_[3] = T(kScaleMb);
  scale_[4] = T(1);
  for (int i = 0; i < n_theta_; ++i) scale_[static_cast<std::size_t>(5 + i)] = T(1);
  scale_[static_cast<std::size_t>(d_index_)] = T(kScaleD);
  for (int i = d_index_ + 1; i < n_; ++i) scale_[static_cast<std::size_t>(i)] = T(1);
  // the starting covariance: the first reading, at rest, both chambers near ambient (A.24)
  const double y0 = p.base.model.initial_position;
  const double rt = c.gas_constant * c.temperature;
  // p_A within 10 kPa; p_B, vented to ambient through the restriction, within 1 kPa (a larger
  // start error in B would meet the infinite slope of sqrt(1 - r^2) at r = 1, which the
  // linearisation cannot follow: tests/estimation/test_kalman.cpp, NEES)
  const double sp = 0.1e5, sp_b = 0.01e5;  // [Pa]
  KalmanVector<double> var{};
  var[0] = p.noise.measurement_std * p.noise.measurement_std;
  var[1] = 0.01 * 0.01;
  var[2] = std::pow(sp * physics::volume_a(c, y0) / rt, 2);
  var[3] = std::pow(sp_b * physics::volume_b(c, y0) / rt, 2);
  var[4] = 0.5 * 0.5;
  for (int i = 0; i < n_theta_; ++i) var[static_cast<std::size_t>(5 + i)] = p.noise.theta0_std * p.noise.theta0_std;
  var[static_cast<std::size_t>(d_index_)] = p.noise.d0_std * p.noise.d0_std;
  for (int i = d_index_ + 1; i < n_; ++i) var[static_cast<std::size_t>(i)] = p.noise.flow_scale0_std * p.noise.flow_scale0_std;
  // the cap of each variance: the state's physical range (the stroke, 2 m/s, the air of a chamber
  // at 1.2 P_S, the deflection's [-1, 1]); a parameter's at its initial variance
  const double stroke = p.base.model.stroke, m_max_a = physics::mass_from_pressure(c, 1.2 * p.base.model.flow.supply_pressure, physics::volume_a(c, stroke));
  const double m_max_b = physics::mass_from_pressure(c, 1.2 * p.base.model.flow.supply_pressure, std::max(physics::volume_b(c, 0.0), physics::volume_b(c, stroke)));
  const KalmanVector<double> range{stroke, 2.0, m_max_a, m_max_b, 1.0};
  x.p = {};
  cap_ = {};
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double s = static_cast<double>(scale_[k]);
    x.p[k][k] = T(var[k] / (s * s));
    cap_[k] = i >= 5 ? x.p[k][k] : T(range[k] * range[k] / (s * s));
  }
}

template <class D, class P, class T>
void KalmanFront<D, P, T>::to_vector(KalmanVector<T>& v) const noexcept {
  const auto& x = this->x_;
  v = {};
  v[0] = x.y_hat;
  v[1] = x.v_hat;
  v[2] = x.m_a;
  v[3] = x.m_b;
  v[4] = x.z_hat;
  for (int i = 0; i < n_theta_; ++i) v[static_cast<std::size_t>(5 + i)] = x.theta[static_cast<std::size_t>(i)];
  v[static_cast<std::size_t>(d_index_)] = x.d;
  if (n_flow_ > 0) {
    v[static_cast<std::size_t>(d_index_ + 1)] = x.flow_supply;
    v[static_cast<std::size_t>(d_index_ + 2)] = x.flow_exhaust;
  }
}

template <class D, class P, class T>
void KalmanFront<D, P, T>::from_vector(const KalmanVector<T>& v) noexcept {
  auto& x = this->x_;
  x.y_hat = v[0];
  x.v_hat = v[1];
  x.m_a = v[2];
  x.m_b = v[3];
  x.z_hat = v[4];
  for (int i = 0; i < n_theta_; ++i) x.theta[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(5 + i)];
  x.d = v[static_cast<std::size_t>(d_index_)];
  if (n_flow_ > 0) {
    x.flow_supply = v[static_cast<std::size_t>(d_index_ + 1)];
    x.flow_exhaust = v[static_cast<std::size_t>(d_index_ + 2)];
  }
}

template <class D, class P, class T>
KalmanVector<double> KalmanFront<D, P, T>::vector() const noexcept {
  KalmanVector<T> v;
  to_vector(v);
  KalmanVector<double> out{};
  for (int i = 0; i < n_; ++i) out[static_cast<std::size_t>(i)] = static_cast<double>(v[static_cast<std::size_t>(i)]);
  return out;
}

template <class D, class P, class T>
void KalmanFront<D, P, T>::correct(T y) noexcept {
  auto& x = this->x_;
  auto& p = x.p;
  const auto& nz = this->p_.noise;
  const T sy = scale_[0];
  const T r = T(nz.measurement_std * nz.measurement_std) / (sy * sy);
  const T nu = (y - T(nz.measurement_bias) - x.y_hat) / sy;  // innovation, scaled
  T s = p[0][0] + r;
  x.innovation = nu * sy;
  x.innovation_var = s * sy * sy;
  const T nis = nu * nu / s;
  const T gate2 = T(nz.innovation_gate * nz.innovation_gate);
  adapt_noise(nz.innovation_gate > 0.0 ? std::min(nis, gate2) : nis);
  if (nz.innovation_gate > 0.0 && nis > gate2) {
    // an outlier: taken with the measurement variance inflated so that the innovation sits on
    // the gate (Chang 2014, R_f = (f - 1) H P H^T + f R with f = NIS / gate^2; the Joseph form
    // below holds for it), so one bad reading moves the estimate by at most the gate's worth and
    // nothing of the covariance is rescaled; kReinitAfter in a row say the position is really
    // elsewhere (a model far off, a re-mounted sensor): y and v are taken from the readings
    ++x.gated;
    if (++x.gated_in_a_row >= kReinitAfter) {
      reinitialise(y);
      return;
    }
    s *= nis / gate2;
  } else {
    x.gated_in_a_row = 0;
  }
  // The gain. While the piston stands, a reading corrects y and v alone: at rest the position
  // cannot tell how the force balance splits between the load, F z and A_A p_A, nor anything of
  // theta and D, and correcting them from the noise there makes p_A and the parameters wander (a
  // held reference for 10 minutes: tests/estimation/test_kalman.cpp); the flows keep m_A, m_B
  // meanwhile (Schmidt's consider filter for those states). The piston stands when the readings
  // say so (the freeze rule) and the estimate agrees (its speed below the freeze rule's): a model
  // that moves while the readings do not (a stuck valve, a wrong pressure) is corrected in full.
  // The parameters are corrected only while the readings move. Within three noise stds of an end
  // stop a reading corrects the position alone, moving or not: there it says only that the force
  // may push into the stop. The Joseph form below is the covariance of any gain.
  using std::abs;
  const bool adapt = this->in_.adapting();
  const T near = T(3.0 * nz.measurement_std);
  const bool at_stop = x.y_hat <= near || x.y_hat >= T(this->p_.base.model.stroke) - near;
  const auto& fr = this->p_.freeze;
  const bool stands = !adapt && abs(x.v_hat) * T(fr.window) < T(fr.threshold);
  KalmanVector<T> k{}, p0{};
  for (int i = 0; i < n_; ++i) {
    const auto a = static_cast<std::size_t>(i);
    p0[a] = p[a][0];
    const bool on = i == 0 || (!at_stop && (i < 5 ? (i == 1 || !stands) : adapt));
    k[a] = on ? p0[a] / s : T(0);
  }
  KalmanVector<T> v;
  to_vector(v);
  for (int i = 0; i < n_; ++i) v[static_cast<std::size_t>(i)] += k[static_cast<std::size_t>(i)] * nu * scale_[static_cast<std::size_t>(i)];
  from_vector(v);
  // Joseph form for H = e_0: (I - K H) P (I - K H)^T + K R K^T, symmetric term by term
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j <= i; ++j) {
      const auto a = static_cast<std::size_t>(i), bj = static_cast<std::size_t>(j);
      const T pij = p[a][bj] - k[a] * p0[bj] - p0[a] * k[bj] + s * k[a] * k[bj];
      p[a][bj] = pij;
      p[bj][a] = pij;
    }
  }
}

template <class D, class P, class T>
void KalmanFront<D, P, T>::add_process_noise(T dma, T dmb, bool open_supply, bool open_exhaust) noexcept {
  auto& x = this->x_;
  const auto& nz = this->p_.noise;
  const auto& b = this->p_.base;
  const double ts = b.sample_period;
  auto add = [&](int i, double std_physical) {
    const auto k = static_cast<std::size_t>(i);
    const double s = static_cast<double>(scale_[k]);
    x.p[k][k] += T(std_physical * std_physical / (s * s));
  };
  // a floor on every variance (scaled units): a clamped state (|z| = 1, an end stop) has no
  // variance of its own after the step, and P must stay positive definite
  for (int i = 0; i < n_; ++i) x.p[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)] += T(1e-12);
  // the dynamics' noise, inflated while the innovations say the model is off (adapt_noise)
  const double q = static_cast<double>(x.noise_scale), sq = std::sqrt(q);
  add(0, nz.position_std);
  add(1, sq * nz.force_std * ts / b.model.mass);
  // the flows: an absolute part (a leak) and a part relative to the modelled flow over the sample
  const double ra = nz.flow_relative_std * static_cast<double>(dma), rb = nz.flow_relative_std * static_cast<double>(dmb);
  add(2, sq * std::sqrt(ra * ra + nz.flow_std * ts * nz.flow_std * ts));
  add(3, sq * std::sqrt(rb * rb + nz.flow_std * ts * nz.flow_std * ts));
  // a valve's flow capacity drifts only while that valve is open: closed, nothing tells of it
  if (n_flow_ > 0) {
    if (open_supply) add(d_index_ + 1, nz.flow_scale_rate_std * std::sqrt(ts));
    if (open_exhaust) add(d_index_ + 2, nz.flow_scale_rate_std * std::sqrt(ts));
  }
  // z and the parameters change only with motion (5.1): at rest (the freeze rule of 5.3.3) their
  // noise would random-walk the split of the force balance between F z and A_A p_A, which the
  // position cannot see there, and so p_A with it
  if (this->in_.adapting()) {
    add(4, nz.deflection_std);
    for (int i = 0; i < n_theta_; ++i) add(5 + i, nz.theta_rate_std * std::sqrt(ts));
    add(d_index_, nz.d_rate_std * std::sqrt(ts));
  }
}

template <class D, class P, class T>
void KalmanFront<D, P, T>::adapt_noise(T nis) noexcept {
  auto& x = this->x_;
  const auto& nz = this->p_.noise;
  const T a = T(std::clamp(this->p_.base.sample_period / std::max(nz.nis_window, 1e-9), 0.0, 1.0));
  x.nis_mean += a * (nis - x.nis_mean);
  // a consistent filter has a mean NIS of 1: above 2 the model is off, and its noise is too small
  x.noise_scale = std::clamp(x.nis_mean / T(2), T(1), T(std::max(1.0, nz.adaptive_noise_max)));
}

template <class D, class P, class T>
void KalmanFront<D, P, T>::reinitialise(T y) noexcept {
  auto& x = this->x_;
  auto& p = x.p;
  const auto& nz = this->p_.noise;
  const double ts = this->p_.base.sample_period;
  // the position from this reading, the velocity from the slope of the recent ones (least squares)
  x.y_hat = std::clamp(y - T(nz.measurement_bias), T(0), T(this->p_.base.model.stroke));
  const int n = x.recent_n;
  T slope = 0;
  if (n >= 2) {
    T st = 0, sy = 0, stt = 0, sty = 0;
    for (int i = 0; i < n; ++i) {
      const T t = T(-i);  // samples back from the newest
      const T yi = x.recent[static_cast<std::size_t>((x.recent_head - 1 - i + 2 * kRecentReadings) % kRecentReadings)];
      st += t, sy += yi, stt += t * t, sty += t * yi;
    }
    const T den = T(n) * stt - st * st;
    slope = den > T(0) ? (T(n) * sty - st * sy) / den / T(ts) : T(0);
  }
  x.v_hat = slope;
  // y, v, m_A and m_B each become a block of their own (the rest keeps its covariance: a
  // principal block of a positive definite matrix is one, so P stays positive definite); y at
  // the reading's variance, v at the slope's plus 0.05 m/s, the masses at least 0.5 bar wide
  const auto& c = this->p_.base.model.chamber;
  const double sy = static_cast<double>(scale_[0]), sv = static_cast<double>(scale_[1]);
  const double r = nz.measurement_std * nz.measurement_std;
  const double var_slope = n >= 2 ? 12.0 * r / (static_cast<double>(n) * (static_cast<double>(n) * n - 1.0) * ts * ts) : 0.0;
  const T keep_a = p[2][2], keep_b = p[3][3];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < n_; ++j) {
      if (j == i) continue;
      p[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = T(0);
      p[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)] = T(0);
    }
  }
  p[0][0] = T(r / (sy * sy));
  p[1][1] = T((var_slope + 0.05 * 0.05) / (sv * sv));
  const double wide_a = physics::mass_from_pressure(c, 0.5e5, physics::volume_a(c, static_cast<double>(x.y_hat))) / static_cast<double>(scale_[2]);
  const double wide_b = physics::mass_from_pressure(c, 0.5e5, physics::volume_b(c, static_cast<double>(x.y_hat))) / static_cast<double>(scale_[3]);
  p[2][2] = std::max(keep_a, T(wide_a * wide_a));
  p[3][3] = std::max(keep_b, T(wide_b * wide_b));
  x.gated_in_a_row = 0;
  x.nis_mean = T(1);
  x.noise_scale = T(1);
  ++x.resets;
}

template <class D, class P, class T>
void KalmanFront<D, P, T>::cap_variance() noexcept {
  using std::sqrt;
  auto& p = this->x_.p;
  for (int i = 0; i < n_; ++i) {
    const auto a = static_cast<std::size_t>(i);
    if (!(p[a][a] > cap_[a])) continue;
    const T f = sqrt(cap_[a] / p[a][a]);  // D P D with D = diag(1, .., f, .., 1): still positive definite
    for (int j = 0; j < n_; ++j) {
      const auto bj = static_cast<std::size_t>(j);
      p[a][bj] *= f;
      p[bj][a] *= f;
    }
  }
}

template <class D, class P, class T>
void KalmanFront<D, P, T>::project() noexcept {
  auto& x = this->x_;
  const auto& pp = this->p_;
  const auto& m = pp.base.model;
  const auto& c = m.chamber;
  for (int i = 0; i < n_theta_; ++i) {
    auto& t = x.theta[static_cast<std::size_t>(i)];
    t = std::clamp(t, T(pp.bounds.theta_min), T(pp.bounds.theta_max));
  }
  x.d = std::clamp(x.d, T(pp.bounds.d_min), T(pp.bounds.d_max));
  x.flow_supply = std::clamp(x.flow_supply, T(pp.noise.flow_scale_min), T(pp.noise.flow_scale_max));
  x.flow_exhaust = std::clamp(x.flow_exhaust, T(pp.noise.flow_scale_min), T(pp.noise.flow_scale_max));
  x.y_hat = std::clamp(x.y_hat, T(0), T(m.stroke));
  x.z_hat = std::clamp(x.z_hat, T(-1), T(1));
  const T m_min = T(1e-3 * physics::mass_from_pressure(c, c.ambient_pressure, c.volume_a0));
  const T p_max = T(1.05 * m.flow.supply_pressure);  // no chamber is above the supply
  const T ma_max = p_max * physics::volume_a(c, x.y_hat) / this->rt_, mb_max = p_max * physics::volume_b(c, x.y_hat) / this->rt_;
  x.m_a = std::clamp(x.m_a, m_min, ma_max);
  x.m_b = std::clamp(x.m_b, m_min, mb_max);
}

template <class D, class P, class T>
Status KalmanFront<D, P, T>::update(const Measurement& meas, const ValveCommand& u) noexcept {
  auto& x = this->x_;
  auto& in = this->in_;
  const auto& b = this->p_.base;
  const long rejected = in.rejected();
  T y = 0;
  if (!in.begin(b, meas, u, x, y)) return Status::QueueOverflow;
  const bool accepted = in.rejected() == rejected;
  if (accepted) {
    x.recent[static_cast<std::size_t>(x.recent_head)] = y;
    x.recent_head = (x.recent_head + 1) % kRecentReadings;
    x.recent_n = std::min(x.recent_n + 1, kRecentReadings);
  }
  if (in.first()) {
    x.y_hat = std::clamp(y - T(this->p_.noise.measurement_bias), T(0), T(b.model.stroke));
  } else if (accepted) {
    correct(y);
    project();
  }
  const T ma = x.m_a, mb = x.m_b;
  open_supply_ = open_exhaust_ = false;
  static_cast<D&>(*this).predict();
  add_process_noise(x.m_a - ma, x.m_b - mb, open_supply_, open_exhaust_);
  cap_variance();
  project();
  x.y_meas = y;
  in.end();
  bool ok = std::isfinite(x.y_hat) && std::isfinite(x.d);
  for (int i = 0; i < n_; ++i) ok = ok && std::isfinite(x.p[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)]);
  for (int i = 0; i < n_theta_; ++i) ok = ok && std::isfinite(x.theta[static_cast<std::size_t>(i)]);
  ok = ok && std::isfinite(x.flow_supply) && std::isfinite(x.flow_exhaust);
  return sample_status<T>(b, this->rt_, x, ok);
}

template <class D, class P, class T>
StateEstimate KalmanFront<D, P, T>::estimate() const noexcept {
  const auto& x = this->x_;
  const auto& b = this->p_.base;
  const auto& c = b.model.chamber;
  StateEstimate e;
  e.y = static_cast<double>(x.y_hat);
  e.v = static_cast<double>(x.v_hat);
  e.x3 = static_cast<double>(this->rt_ * x.m_a);
  e.p_a = static_cast<double>(this->rt_ * x.m_a / physics::volume_a(c, x.y_hat));
  e.p_b = static_cast<double>(this->rt_ * x.m_b / physics::volume_b(c, x.y_hat));
  e.z = static_cast<double>(x.z_hat);
  e.observed = true;
  e.has_load = true;
  for (std::size_t i = 0; i < 4; ++i) e.theta[i] = static_cast<double>(x.theta[i]);
  e.d = static_cast<double>(x.d);
  e.flow_supply = static_cast<double>(x.flow_supply);
  e.flow_exhaust = static_cast<double>(x.flow_exhaust);
  e.filter_resets = x.resets;
  return e;
}

template <class D, class P, class T>
double KalmanFront<D, P, T>::covariance(int i, int j) const noexcept {
  const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
  return static_cast<double>(this->x_.p[a][b]) * static_cast<double>(scale_[a]) * static_cast<double>(scale_[b]);
}

template <class D, class P, class T>
bool KalmanFront<D, P, T>::covariance_positive_definite() const noexcept {
  std::array<std::array<double, kMaxKalmanStates>, kMaxKalmanStates> a{}, l{};
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < n_; ++j) {
      const auto ai = static_cast<std::size_t>(i), bj = static_cast<std::size_t>(j);
      if (this->x_.p[ai][bj] != this->x_.p[bj][ai]) return false;
      a[ai][bj] = static_cast<double>(this->x_.p[ai][bj]);
    }
  }
  return cholesky(a, n_, l);
}

template <class D, class P, class T>
double KalmanFront<D, P, T>::nees(const KalmanVector<double>& error) const noexcept {
  std::array<std::array<double, kMaxKalmanStates>, kMaxKalmanStates> a{}, l{};
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < n_; ++j) a[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = static_cast<double>(this->x_.p[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]);
  }
  if (!cholesky(a, n_, l)) return std::nan("");
  // solve L w = e (scaled); NEES = |w|^2
  KalmanVector<double> w{};
  double sum = 0.0;
  for (int i = 0; i < n_; ++i) {
    const auto ai = static_cast<std::size_t>(i);
    double s = error[ai] / static_cast<double>(scale_[ai]);
    for (int k = 0; k < i; ++k) s -= l[ai][static_cast<std::size_t>(k)] * w[static_cast<std::size_t>(k)];
    w[ai] = s / l[ai][ai];
    sum += w[ai] * w[ai];
  }
  return sum;
}

template <class D, class P, class T>
int KalmanFront<D, P, T>::columns(const char** names) const noexcept {
  int k = Front::columns(names);
  names[k++] = "p_a_std_pa";
  names[k++] = "innovation_m";
  if (n_flow_ > 0) {
    names[k++] = "flow_supply_scale";
    names[k++] = "flow_exhaust_scale";
  }
  names[k++] = "filter_resets";
  return k;
}

template <class D, class P, class T>
void KalmanFront<D, P, T>::record(double* out) const noexcept {
  const StateEstimate e = estimate();
  int k = 0;
  for (double v : {e.y, e.v, e.p_a, e.p_b, e.z}) out[k++] = v;
  for (int i = 0; i < n_theta_; ++i) out[k++] = e.theta[static_cast<std::size_t>(i)];
  out[k++] = e.d;
  // p_A = R T0 m_A / V_A(y): its std from the covariance of (y, m_A)
  const auto& c = this->p_.base.model.chamber;
  const double va = physics::volume_a(c, e.y);
  const double gy = -e.p_a * c.area_a / va, gm = static_cast<double>(this->rt_) / va;
  const double var = gy * gy * covariance(0, 0) + 2.0 * gy * gm * covariance(0, 2) + gm * gm * covariance(2, 2);
  out[k++] = std::sqrt(std::max(var, 0.0));
  out[k++] = static_cast<double>(this->x_.innovation);
  if (n_flow_ > 0) {
    out[k++] = e.flow_supply;
    out[k++] = e.flow_exhaust;
  }
  out[k++] = static_cast<double>(this->x_.resets);
}

}  // namespace epclutch::estimation

#include "kalman_model.hpp"  // the model step and the predictions, in this translation unit

namespace epclutch::estimation {

template class KalmanFront<BasicExtendedKalmanFilter<double>, ExtendedKalmanFilterParams, double>;
template class KalmanFront<BasicExtendedKalmanFilter<float>, ExtendedKalmanFilterParams, float>;
template class KalmanFront<BasicUnscentedKalmanFilter<double>, UnscentedKalmanFilterParams, double>;
template class KalmanFront<BasicUnscentedKalmanFilter<float>, UnscentedKalmanFilterParams, float>;
template class BasicExtendedKalmanFilter<double>;
template class BasicExtendedKalmanFilter<float>;
template class BasicUnscentedKalmanFilter<double>;
template class BasicUnscentedKalmanFilter<float>;

}  // namespace epclutch::estimation
