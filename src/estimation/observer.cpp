#include "epclutch/estimation/observer.hpp"

#include <algorithm>
#include <cmath>

#include "epclutch/physics/chamber.hpp"
#include "epclutch/physics/valve_flow.hpp"

namespace epclutch::estimation {

template <class T>
BasicObserver<T>::BasicObserver(const ObserverParams& p) noexcept : p_(p) {
  rt_ = T(p_.model.chamber.gas_constant * p_.model.chamber.temperature);
  window_ = std::clamp(static_cast<int>(std::lround(p_.gains.freeze_window / p_.sample_period)), 1, kWindow - 1);
  supply_.reset(p_.valves.supply_delay, 0.0);
  exhaust_.reset(p_.valves.exhaust_delay, 0.0);
  const auto& c = p_.model.chamber;
  const double y0 = p_.model.initial_position;
  x_.y_hat = x_.y_meas = T(y0);
  x_.m_a = T(physics::mass_from_pressure(c, c.ambient_pressure, physics::volume_a(c, y0)));  // (A.24)
  x_.m_b = T(physics::mass_from_pressure(c, c.ambient_pressure, physics::volume_b(c, y0)));
  for (std::size_t i = 0; i < 4; ++i) x_.theta[i] = T(p_.theta0[i]);
  x_.d = T(p_.d0);
  x_.f = T(p_.kind == ObserverKind::Gradient ? p_.f0 : p_.model.friction.coulomb);
}

template <class T>
T BasicObserver<T>::gamma_at(T y) const noexcept {
  const auto& g = p_.gains;
  return (y >= T(g.boost_low) && y <= T(g.boost_high)) ? T(g.gamma * g.gamma_boost) : T(g.gamma);
}

template <class T>
void BasicObserver<T>::project() noexcept {
  const auto& b = p_.bounds;
  for (int i = 0; i < p_.model.load.basis.size(); ++i) {
    auto& t = x_.theta[static_cast<std::size_t>(i)];
    t = std::clamp(t, T(b.theta_min), T(b.theta_max));
  }
  x_.d = std::clamp(x_.d, T(b.d_min), T(b.d_max));
  x_.f = std::clamp(x_.f, T(b.f_min), T(b.f_max));
}

template <class T>
void BasicObserver<T>::euler_step(T y, T dy, T os, T oe, bool adapt) noexcept {
  using std::abs;
  const auto& m = p_.model;
  const auto& c = m.chamber;
  const auto& g = p_.gains;
  const T h = T(p_.step);
  const T mass = T(m.mass);
  const bool full = p_.kind == ObserverKind::FullOrder;
  const int n = m.load.basis.size();
  const T va = physics::volume_a(c, y), vb = physics::volume_b(c, y);
  const T pa = rt_ * x_.m_a / va, pb = rt_ * x_.m_b / vb;
  // the load where the observer evaluates it: phi(y) in (5.6), phi(y_hat) in (5.23b)
  const T yl = full ? x_.y_hat : y;
  T phi[physics::kMaxBasisFunctions];
  m.load.basis.evaluate(yl, phi);
  T fl = 0;
  for (int i = 0; i < n; ++i) fl += phi[i] * x_.theta[static_cast<std::size_t>(i)];
  const T fc = x_.f, kz = T(m.friction.stiffness);
  const T r = physics::pressure_force(c, pa, pb);  // pressure force (3.2)
  const T l_v = T(g.l_v), l_m = T(g.l_m);

  // (5.6a) / (5.23b): M vdot = -phi^T theta - D v - F z + r + l_v (ydot - v)
  const T dv = h / mass * (-fl - x_.d * x_.v_hat - fc * x_.z_hat + r - l_v * x_.v_hat) + l_v / mass * dy;
  // (5.6c) / (5.23d), discrete form of Remark 5.2.1: z += K_z/F (h v - z |dy|)
  const T dz = kz / fc * (h * x_.v_hat - x_.z_hat * abs(dy));
  // (5.6d): m_A dot = w_v(p_A, u) + l_m / V_A (ydot - v)
  const T dma = h * (physics::valve_flow(m.flow, c.ambient_pressure, pa, os, oe) - l_m / va * x_.v_hat) + l_m / va * dy;
  // (5.6e): m_B dot = w_r(p_B)
  const T dmb = h * physics::restriction_flow(m.flow, c.ambient_pressure, pb);
  // (5.23a): y_hat dot = v + l_y (y - y_hat)
  const T dyh = full ? h * (x_.v_hat + T(g.l_y) * (y - x_.y_hat)) : T(0);

  // adaptation: (5.14) theta dot = -Gamma phi (ydot - v), (5.17 corrected) D dot = -gamma_D v (ydot - v);
  // with ydot dt = dy: both are multiples of e = h v - dy (6.1.1)
  std::array<T, physics::kMaxBasisFunctions> dth{};
  T dd = 0, df = 0;
  if (adapt && (p_.kind == ObserverKind::AdaptiveReducedOrder || full)) {
    const T e = h * x_.v_hat - dy;
    const T gm = gamma_at(yl);
    for (int i = 0; i < n; ++i) dth[static_cast<std::size_t>(i)] = gm * phi[i] * e;
    dd = T(g.gamma_d) * x_.v_hat * e;
  }
  if (p_.kind == ObserverKind::Gradient) {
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
    if (adapt) {
      for (int i = 0; i < n; ++i) {
        dth[static_cast<std::size_t>(i)] = -h * T(g.lambda_theta) / mass * eps * x_.phi_f[static_cast<std::size_t>(i)][0];  // (5.20)
      }
      dd = h * T(g.lambda_d) / mass * eps * yd_f;   // (5.21)
      df = h * T(g.lambda_f) / mass * eps * z_f;    // (5.22)
    }
    for (int i = 0; i < n; ++i) filter(x_.phi_f[static_cast<std::size_t>(i)], phi[i]);
    filter(x_.y_f, y);
    filter(x_.z_f, x_.z_hat);
    filter(x_.r_f, r);
  }

  x_.v_hat += dv;
  x_.z_hat = std::clamp(x_.z_hat + dz, T(-1), T(1));  // |z| <= 1, a property of LuGre (5.2.4)
  const T m_min = T(1e-3 * physics::mass_from_pressure(c, c.ambient_pressure, c.volume_a0));
  x_.m_a = std::max(x_.m_a + dma, m_min);  // masses stay positive
  x_.m_b = std::max(x_.m_b + dmb, m_min);
  x_.y_hat = full ? std::clamp(x_.y_hat + dyh, T(0), T(m.stroke)) : y;  // end stops as in the plant
  for (int i = 0; i < n; ++i) x_.theta[static_cast<std::size_t>(i)] += dth[static_cast<std::size_t>(i)];
  x_.d += dd;
  x_.f += df;
  project();
}

template <class T>
Status BasicObserver<T>::update(const Measurement& meas, const ValveCommand& u) noexcept {
  const double t = static_cast<double>(samples_) * p_.sample_period;
  // the observer's copy of the valve delays (6.1)
  if (!supply_.push(t, u.supply) || !exhaust_.push(t, u.exhaust)) return Status::QueueOverflow;
  // reject NaN and positions outside the stops by more than the noise: hold the last one
  T y = T(meas.y);
  if (!std::isfinite(meas.y) || meas.y < -p_.y_reject || meas.y > p_.model.stroke + p_.y_reject) {
    ++rejected_;
    y = x_.y_meas;
  }
  if (samples_ == 0) {
    x_.y_meas = y;
    if (p_.kind == ObserverKind::FullOrder) x_.y_hat = y;
    for (auto& hv : history_) hv = y;
    x_.y_f = {y, T(0)};
  }
  const T dy = y - x_.y_meas;
  // adaptation only while the position changes (5.3.3): moved at least the threshold over the window
  history_[static_cast<std::size_t>(head_)] = y;
  const T old = history_[static_cast<std::size_t>((head_ - window_ + kWindow) % kWindow)];
  head_ = (head_ + 1) % kWindow;
  using std::abs;
  moving_ = (samples_ >= window_ && abs(y - old) >= T(p_.gains.freeze_threshold)) ? moving_ + 1 : 0;
  adapting_ = moving_ >= p_.gains.freeze_debounce;

  const auto& f = p_.model.flow;
  const int n = static_cast<int>(std::lround(p_.sample_period / p_.step));
  for (int j = 0; j < n; ++j) {
    const double tj = t + j * p_.step;
    const double us = supply_.output(tj, 0.5 * p_.step), ue = exhaust_.output(tj, 0.5 * p_.step);
    euler_step(y, j == 0 ? dy : T(0), T(physics::mean_valve_opening(us, f.duty_start_supply, f.duty_full_supply)),
               T(physics::mean_valve_opening(ue, f.duty_start_exhaust, f.duty_full_exhaust)), adapting_);
  }
  x_.y_meas = y;
  ++samples_;
  const bool finite = std::isfinite(x_.v_hat) && std::isfinite(x_.m_a) && std::isfinite(x_.m_b) && std::isfinite(x_.z_hat) &&
                      std::isfinite(x_.y_hat) && std::isfinite(x_.d) && std::isfinite(x_.theta[0]);
  if (!finite) return Status::NonFinite;
  // physical bounds: a chamber pressure estimate above 1.2 P_S (the plant's own bound) cannot be
  // (the masses are kept positive above, so the lower bound holds by construction)
  const double p_max = 1.2 * p_.model.flow.supply_pressure;
  if (!(p_a_hat() <= p_max) || !(p_b_hat() <= p_max)) return Status::PressureOutOfRange;
  return Status::Ok;
}

template <class T>
double BasicObserver<T>::p_a_hat() const noexcept {
  return static_cast<double>(rt_ * x_.m_a / physics::volume_a(p_.model.chamber, x_.y_meas));
}
template <class T>
double BasicObserver<T>::p_b_hat() const noexcept {
  return static_cast<double>(rt_ * x_.m_b / physics::volume_b(p_.model.chamber, x_.y_meas));
}

template <class T>
StateEstimate BasicObserver<T>::estimate() const noexcept {
  StateEstimate e;
  e.y = static_cast<double>(p_.kind == ObserverKind::FullOrder ? x_.y_hat : x_.y_meas);
  e.v = static_cast<double>(x_.v_hat);
  e.x3 = static_cast<double>(rt_ * x_.m_a);  // x3 = p_A V_A = R T0 m_A (4.1.1, THESIS-NOTES.md)
  e.p_a = p_a_hat();
  e.p_b = p_b_hat();
  e.z = static_cast<double>(x_.z_hat);
  e.has_load = adaptive();
  for (std::size_t i = 0; i < 4; ++i) e.theta[i] = static_cast<double>(x_.theta[i]);
  e.d = static_cast<double>(x_.d);
  return e;
}

template class BasicObserver<double>;
template class BasicObserver<float>;

}  // namespace epclutch::estimation
