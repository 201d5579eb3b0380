// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The adaptive nonlinear observers of Chapter 5 on the observer-design model (5.5), each its own
//! type with its own parameters:
//!   ReducedOrderObserver          (5.6) with injection gains l_v, l_m, fixed theta and D;
//!   AdaptiveReducedOrderObserver  (5.6) with the adaptation of the load weights theta (5.14) and
//!                                 of the viscous friction D (5.17, corrected);
//!   FullOrderObserver             (5.23): the position filter l_y, with (5.14) and (5.17);
//!   GradientObserver              (5.6) with theta, D, F from the gradient method (5.19)-(5.22);
//!   FilteredFullOrderObserver     (5.23) with the future work of 7.2: y_hat dot instead of ydot,
//!                                 adaptation with a noise dead zone and leakage (beyond the thesis).
//! They share the free functions below: the measurement intake (held samples, rejection, the
//! freeze rule of 5.3.3, the observer's copy of the valve delays) and the increments of (5.6).
//!
//! Timing (6.1.1): measurements every sample period (1 ms) held; the observer is integrated by
//! explicit Euler at its own step (0.1 ms). The ydot-injections are implemented without
//! differentiating y (Remark 5.2.1): each Euler step adds l (y_k - y_{k-1}) where the discrete
//! forms of 6.1.1 do, i.e. the measurement increment enters at the step a new sample arrives;
//! the z-update is the discrete one of Remark 5.2.1. Allocation-free and exception-free after
//! construction. Arithmetic in T (double, or float for a single-precision ECU); parameters, time
//! and the valve delay lines stay double.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "epclutch/physics/chamber.hpp"
#include "epclutch/physics/valve_flow.hpp"
#include "epclutch/plant/model.hpp"
#include "epclutch/plant/valves.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::estimation {

//! What every observer of Chapter 5 shares: the observer-design model, timing, the injections
//! of (5.6) and the rejection of implausible measurements.
struct ObserverModel {
  plant::PlantParams model{};          //!< the observer-design model (Table 5.1 / 6.1); D_z is ignored (5.1)
  plant::ValveSetParams valves{};      //!< the observer's copy of the valve delays (6.1)
  double step = 1e-4;                  //!< Euler step [s]
  double sample_period = 1e-3;         //!< measurement period [s]
  double l_v = 2000.0;                 //!< velocity injection [N s/m] (Table 5.2)
  double l_m = 1e-5;                   //!< mass injection [kg m^2 / m] (enters as l_m / V_A)
  double y_reject = 1e-3;              //!< a measurement further than this outside [0, stroke] is rejected [m]
};

//! Adaptation only while the position changes (5.3.3, 6.1.1).
struct FreezeRule {
  static constexpr int kMaxWindow = 255;  //!< longest window in samples
  //! Adaptation is frozen while the measured position moved less than this over the last
  //! `window` (THESIS-NOTES.md: 3 sqrt(2) noise std, about 0.42 mm) [m].
  double threshold = 3.0 * 1.41421356237 * 0.0986e-3;
  double window = 10e-3;  //!< [s], a multiple of the sample period
  //! Adaptation starts only after this many consecutive samples over the threshold: with white
  //! noise alone a 3-sigma exceedance happens in 0.27 % of the samples, two in a row in 7e-6.
  int debounce = 2;
};

//! The adaptation laws (5.14) and (5.17) with parameter projection (Table 5.2 by default).
struct LoadAdaptation {
  double gamma = 0.1;           //!< Gamma = gamma I of (5.14)
  double gamma_boost = 30.0;    //!< Gamma is this many times larger for boost_low <= y <= boost_high (6.1.1)
  double boost_low = 3e-3;      //!< [m]
  double boost_high = 6e-3;     //!< [m]
  double gamma_d = 1e6;         //!< gamma_D of (5.17)
  double theta_min = 0.0, theta_max = 1e3;  //!< projection of each theta_hat_i [-]
  double d_min = 0.0, d_max = 1e5;          //!< projection of D_hat [N s/m]
};

//! The gradient method (5.19)-(5.22); the thesis gives no values (docs/model.md).
struct GradientGains {
  double t_d = 20e-3;           //!< filter time constant of 1/(1 + t_d s)^2 [s]
  double lambda_theta = 2e-3;   //!< lambda_1 of (5.20)
  double lambda_d = 2e5;        //!< lambda_2 of (5.21)
  double lambda_f = 20.0;       //!< lambda_3 of (5.22)
  double theta_min = 0.0, theta_max = 1e3;  //!< projection of each theta_hat_i [-]
  double d_min = 0.0, d_max = 1e5;          //!< projection of D_hat [N s/m]
  double f_min = 1.0, f_max = 1e4;          //!< projection of F_hat [N]
};

//! The states every observer of (5.6) carries: velocity, deflection, the two air masses, and
//! the last accepted (held) measurement.
template <class T>
struct ChamberEstimate {
  T y_meas = 0;   //!< last accepted measurement [m]
  T v_hat = 0;    //!< velocity [m/s]
  T z_hat = 0;    //!< normalized deflection [-]
  T m_a = 0;      //!< air mass in A [kg]
  T m_b = 0;      //!< air mass in B [kg]
};

//! The increments of (5.6a), (5.6c)-(5.6e) over one Euler step.
template <class T>
struct ChamberIncrements {
  T dv = 0, dz = 0, dma = 0, dmb = 0;
  T pressure_force = 0;  //!< r of (3.2) at the step's start [N]
};

//! The measurement side of every observer: the held sample with its increment, the rejection,
//! the freeze rule and the observer's copy of the valve delays. Allocation-free.
template <class T>
class MeasurementIntake {
 public:
  static constexpr int kWindow = FreezeRule::kMaxWindow + 1;

  void reset(const ObserverModel& m, const FreezeRule& f) noexcept {
    window_ = std::clamp(static_cast<int>(std::lround(f.window / m.sample_period)), 1, kWindow - 1);
    threshold_ = f.threshold;
    debounce_ = f.debounce;
    sample_period_ = m.sample_period;
    supply_.reset(m.valves.supply_delay, 0.0);
    exhaust_.reset(m.valves.exhaust_delay, 0.0);
    samples_ = rejected_ = 0;
    moving_ = head_ = 0;
    adapting_ = false;
  }
  //! One sample: pushes the command into the delay copies, accepts or rejects the measurement
  //! (NaN, or further than y_reject outside the stops: the last one is held) and applies the
  //! freeze rule. `x.y_meas` is the previous accepted sample; returns false on a delay-line overflow.
  bool begin(const ObserverModel& m, const Measurement& meas, const ValveCommand& u, ChamberEstimate<T>& x, T& y) noexcept {
    const double t = time();
    if (!supply_.push(t, u.supply) || !exhaust_.push(t, u.exhaust)) return false;
    y = T(meas.y);
    if (!std::isfinite(meas.y) || meas.y < -m.y_reject || meas.y > m.model.stroke + m.y_reject) {
      ++rejected_;
      y = x.y_meas;
    }
    if (samples_ == 0) {
      x.y_meas = y;
      for (auto& hv : history_) hv = y;
    }
    history_[static_cast<std::size_t>(head_)] = y;
    const T old = history_[static_cast<std::size_t>((head_ - window_ + kWindow) % kWindow)];
    head_ = (head_ + 1) % kWindow;
    using std::abs;
    moving_ = (samples_ >= window_ && abs(y - old) >= T(threshold_)) ? moving_ + 1 : 0;
    adapting_ = moving_ >= debounce_;
    return true;
  }
  //! The mean valve openings (3.19)/(3.20) at Euler step j of the current sample (6.1: delayed).
  void openings(const ObserverModel& m, int j, T& supply, T& exhaust) noexcept {
    const auto& f = m.model.flow;
    const double tj = time() + j * m.step;
    const double us = supply_.output(tj, 0.5 * m.step), ue = exhaust_.output(tj, 0.5 * m.step);
    supply = T(physics::mean_valve_opening(us, f.duty_start_supply, f.duty_full_supply));
    exhaust = T(physics::mean_valve_opening(ue, f.duty_start_exhaust, f.duty_full_exhaust));
  }
  void end() noexcept { ++samples_; }
  bool first() const noexcept { return samples_ == 0; }
  bool adapting() const noexcept { return adapting_; }
  long rejected() const noexcept { return rejected_; }

 private:
  double time() const noexcept { return static_cast<double>(samples_) * sample_period_; }
  plant::DelayLine supply_, exhaust_;
  std::array<T, kWindow> history_{};
  int window_ = 10, head_ = 0, moving_ = 0, debounce_ = 2;
  double threshold_ = 0.0, sample_period_ = 1e-3;
  long samples_ = 0, rejected_ = 0;
  bool adapting_ = false;
};

//! R T_0 of the observer's model.
template <class T>
T gas_rt(const ObserverModel& m) noexcept {
  return T(m.model.chamber.gas_constant * m.model.chamber.temperature);
}

//! The starting estimate: the measured initial position, both chambers at ambient (A.24).
template <class T>
ChamberEstimate<T> initial_chamber_estimate(const ObserverModel& m) noexcept {
  const auto& c = m.model.chamber;
  const double y0 = m.model.initial_position;
  ChamberEstimate<T> x;
  x.y_meas = T(y0);
  x.m_a = T(physics::mass_from_pressure(c, c.ambient_pressure, physics::volume_a(c, y0)));
  x.m_b = T(physics::mass_from_pressure(c, c.ambient_pressure, physics::volume_b(c, y0)));
  return x;
}

//! The increments of (5.6) at measured position y with increment dy over the step (Remark 5.2.1),
//! load force fl, viscous friction d and Coulomb friction fc:
//!   (5.6a) M vdot = -f_l - D v - F z + r + l_v (ydot - v)
//!   (5.6c) z += K_z/F (h v - z |dy|)         (discrete form of Remark 5.2.1)
//!   (5.6d) m_A dot = w_v(p_A, u) + l_m / V_A (ydot - v)
//!   (5.6e) m_B dot = w_r(p_B)
template <class T>
ChamberIncrements<T> chamber_increments(const ObserverModel& p, T rt, const ChamberEstimate<T>& x, T y, T dy, T os, T oe, T fl,
                                        T d, T fc) noexcept {
  using std::abs;
  const auto& m = p.model;
  const auto& c = m.chamber;
  const T h = T(p.step);
  const T mass = T(m.mass);
  const T va = physics::volume_a(c, y), vb = physics::volume_b(c, y);
  const T pa = rt * x.m_a / va, pb = rt * x.m_b / vb;
  const T kz = T(m.friction.stiffness);
  ChamberIncrements<T> inc;
  const T r = physics::pressure_force(c, pa, pb);  // pressure force (3.2)
  inc.pressure_force = r;
  const T l_v = T(p.l_v), l_m = T(p.l_m);
  inc.dv = h / mass * (-fl - d * x.v_hat - fc * x.z_hat + r - l_v * x.v_hat) + l_v / mass * dy;
  inc.dz = kz / fc * (h * x.v_hat - x.z_hat * abs(dy));
  inc.dma = h * (physics::valve_flow(m.flow, c.ambient_pressure, pa, os, oe) - l_m / va * x.v_hat) + l_m / va * dy;
  inc.dmb = h * physics::restriction_flow(m.flow, c.ambient_pressure, pb);
  return inc;
}

//! Applies the increments: |z| <= 1 (a property of LuGre, 5.2.4), the masses stay positive.
template <class T>
void apply_chamber_increments(const ObserverModel& p, const ChamberIncrements<T>& inc, ChamberEstimate<T>& x) noexcept {
  const auto& c = p.model.chamber;
  x.v_hat += inc.dv;
  x.z_hat = std::clamp(x.z_hat + inc.dz, T(-1), T(1));
  const T m_min = T(1e-3 * physics::mass_from_pressure(c, c.ambient_pressure, c.volume_a0));
  x.m_a = std::max(x.m_a + inc.dma, m_min);
  x.m_b = std::max(x.m_b + inc.dmb, m_min);
}

//! phi(y)^T theta [N] with phi evaluated into `phi`.
template <class T>
T load_force_into(const physics::LoadBasis& b, T y, const std::array<T, 4>& theta, T* phi) noexcept {
  b.evaluate(y, phi);
  T fl = 0;
  for (int i = 0; i < b.size(); ++i) fl += phi[i] * theta[static_cast<std::size_t>(i)];
  return fl;
}

//! Gamma of (5.14) at y: gamma, times gamma_boost inside the boost zone (6.1.1).
template <class T>
T adaptation_gain(const LoadAdaptation& a, T y) noexcept {
  return (y >= T(a.boost_low) && y <= T(a.boost_high)) ? T(a.gamma * a.gamma_boost) : T(a.gamma);
}

//! The estimates at the step's start are finite.
template <class T>
bool finite(const ChamberEstimate<T>& x) noexcept {
  return std::isfinite(x.v_hat) && std::isfinite(x.m_a) && std::isfinite(x.m_b) && std::isfinite(x.z_hat);
}

//! p_A and p_B of the estimated masses at the held position [Pa].
template <class T>
double chamber_a_pressure(const ObserverModel& m, T rt, const ChamberEstimate<T>& x) noexcept {
  return static_cast<double>(rt * x.m_a / physics::volume_a(m.model.chamber, x.y_meas));
}
template <class T>
double chamber_b_pressure(const ObserverModel& m, T rt, const ChamberEstimate<T>& x) noexcept {
  return static_cast<double>(rt * x.m_b / physics::volume_b(m.model.chamber, x.y_meas));
}

//! The status after a sample: non-finite estimates, or a pressure estimate above 1.2 P_S (the
//! plant's own bound; the masses are kept positive, so the lower bound holds by construction).
template <class T>
Status sample_status(const ObserverModel& m, T rt, const ChamberEstimate<T>& x, bool extra_finite) noexcept {
  if (!finite(x) || !extra_finite) return Status::NonFinite;
  const double p_max = 1.2 * m.model.flow.supply_pressure;
  if (!(chamber_a_pressure(m, rt, x) <= p_max) || !(chamber_b_pressure(m, rt, x) <= p_max)) return Status::PressureOutOfRange;
  return Status::Ok;
}

//! The part of a StateEstimate every observer fills: y (held), v, x3 = R T0 m_A (4.1.1,
//! THESIS-NOTES.md), p_A, p_B, z.
template <class T>
StateEstimate chamber_state_estimate(const ObserverModel& m, T rt, const ChamberEstimate<T>& x) noexcept {
  StateEstimate e;
  e.y = static_cast<double>(x.y_meas);
  e.v = static_cast<double>(x.v_hat);
  e.x3 = static_cast<double>(rt * x.m_a);
  e.p_a = chamber_a_pressure(m, rt, x);
  e.p_b = chamber_b_pressure(m, rt, x);
  e.z = static_cast<double>(x.z_hat);
  e.observed = true;
  return e;
}

//! Names of the trace columns of theta_hat_1..4.
inline constexpr std::array<const char*, 4> kThetaColumns = {"theta_hat_1", "theta_hat_2", "theta_hat_3", "theta_hat_4"};

//! The theta and D of an adaptive observer.
template <class T>
struct AdaptedLoad {
  std::array<T, 4> theta{};  //!< theta_hat [-]
  T d = 0;                   //!< D_hat [N s/m]
};

//! The front every observer kind shares (a small front over its own params and state, CRTP):
//! the accessors, the estimator concept's estimate(m, truth), and the trace columns y_hat_m,
//! v_hat_m_s, p_a_hat_pa, p_b_hat_pa, z_hat, theta_hat_i, d_hat (and f_hat where the state has F).
//! Derived provides estimate(), update() and euler_step().
template <class Derived, class P, class S, class T>
class ObserverFront {
 public:
  using Params = P;
  using State = S;
  //! The estimate at the sample time, before this sample's update (the estimator concept).
  StateEstimate estimate(const Measurement&, const plant::PlantState*) const noexcept { return self().estimate(); }
  const State& state() const noexcept { return x_; }
  //! Replaces the estimates (e.g. to start from chosen initial errors).
  void reset(const State& x) noexcept { x_ = x; }
  const Params& params() const noexcept { return p_; }
  long rejected() const noexcept { return in_.rejected(); }
  //! What the freeze rule of 5.3.3 says for this sample (the `adapting` column of observe).
  bool adapting() const noexcept { return in_.adapting(); }
  int columns(const char** names) const noexcept {
    int k = 0;
    for (const char* c : {"y_hat_m", "v_hat_m_s", "p_a_hat_pa", "p_b_hat_pa", "z_hat"}) names[k++] = c;
    for (int i = 0; i < n_theta(); ++i) names[k++] = kThetaColumns[static_cast<std::size_t>(i)];
    names[k++] = "d_hat";
    if constexpr (requires { x_.f; }) names[k++] = "f_hat";
    return k;
  }
  void record(double* out) const noexcept {
    const StateEstimate e = self().estimate();
    int k = 0;
    for (double v : {e.y, static_cast<double>(x_.v_hat), e.p_a, e.p_b, static_cast<double>(x_.z_hat)}) out[k++] = v;
    for (int i = 0; i < n_theta(); ++i) out[k++] = e.theta[static_cast<std::size_t>(i)];
    out[k++] = e.d;
    if constexpr (requires { x_.f; }) out[k++] = static_cast<double>(x_.f);
  }

 protected:
  ObserverFront(const P& p, const FreezeRule& freeze) noexcept : p_(p) {
    rt_ = gas_rt<T>(p_.base);
    in_.reset(p_.base, freeze);
    static_cast<ChamberEstimate<T>&>(x_) = initial_chamber_estimate<T>(p_.base);
  }
  int n_theta() const noexcept { return p_.base.model.load.basis.size(); }
  //! The chamber part of the estimate, with the adapted theta_hat and D_hat where the state has them.
  StateEstimate chamber_and_load() const noexcept {
    StateEstimate e = chamber_state_estimate<T>(p_.base, rt_, x_);
    if constexpr (requires { x_.theta; }) {
      e.has_load = true;
      for (std::size_t i = 0; i < 4; ++i) e.theta[i] = static_cast<double>(x_.theta[i]);
      e.d = static_cast<double>(x_.d);
    }
    return e;
  }
  const Derived& self() const noexcept { return static_cast<const Derived&>(*this); }

  P p_;
  S x_{};
  MeasurementIntake<T> in_;
  T rt_ = 0;
};

// ---------------------------------------------------------------------------------------------

template <class T>
class BasicReducedOrderObserver;

struct ReducedOrderObserverParams {
  template <class T>
  using Kind = BasicReducedOrderObserver<T>;
  static constexpr std::string_view kName = "reduced-order";
  ObserverModel base{};
  std::array<double, 4> theta{};  //!< the load weights (fixed) [-]
  double d = 2500.0;              //!< viscous friction (fixed) [N s/m]
};

//! (5.6) with fixed theta and D: the reduced-order observer of 5.2.
template <class T>
class BasicReducedOrderObserver : public ObserverFront<BasicReducedOrderObserver<T>, ReducedOrderObserverParams, ChamberEstimate<T>, T> {
  using Front = ObserverFront<BasicReducedOrderObserver<T>, ReducedOrderObserverParams, ChamberEstimate<T>, T>;
  using Front::in_;
  using Front::p_;
  using Front::rt_;
  using Front::x_;

 public:
  explicit BasicReducedOrderObserver(const ReducedOrderObserverParams& p) noexcept : Front(p, FreezeRule{}) {}
  using Front::estimate;
  //! One sample: the measurement of this sample and the valve command decided at it.
  Status update(const Measurement& m, const ValveCommand& u) noexcept;
  //! One Euler step with measurement increment dy (Remark 5.2.1: dy = y_k - y_{k-1}; the ydot
  //! form passes ydot * step) and the mean valve openings; public for the propositions' tests.
  void euler_step(T y, T dy, T opening_supply, T opening_exhaust, bool adapt = false) noexcept;
  //! y (held), v, x3 = R T0 m_A, p_A, p_B, z; the fixed theta and D (not flagged as adapted).
  StateEstimate estimate() const noexcept;
};

// ---------------------------------------------------------------------------------------------

template <class T>
class BasicAdaptiveReducedOrderObserver;

struct AdaptiveReducedOrderObserverParams {
  template <class T>
  using Kind = BasicAdaptiveReducedOrderObserver<T>;
  static constexpr std::string_view kName = "adaptive-reduced-order";
  ObserverModel base{};
  LoadAdaptation adaptation{};
  FreezeRule freeze{};
  std::array<double, 4> theta0{};  //!< initial theta_hat [-]
  double d0 = 2500.0;              //!< initial D_hat [N s/m]
};

//! The state of an adaptive observer of (5.6): the chamber estimate and theta_hat, D_hat.
template <class T>
struct AdaptiveReducedOrderState : ChamberEstimate<T>, AdaptedLoad<T> {};

//! (5.6) with the adaptation (5.14), (5.17): 5.3.
template <class T>
class BasicAdaptiveReducedOrderObserver
    : public ObserverFront<BasicAdaptiveReducedOrderObserver<T>, AdaptiveReducedOrderObserverParams, AdaptiveReducedOrderState<T>, T> {
  using Front = ObserverFront<BasicAdaptiveReducedOrderObserver<T>, AdaptiveReducedOrderObserverParams, AdaptiveReducedOrderState<T>, T>;
  using Front::in_;
  using Front::p_;
  using Front::rt_;
  using Front::x_;

 public:
  explicit BasicAdaptiveReducedOrderObserver(const AdaptiveReducedOrderObserverParams& p) noexcept;
  using Front::estimate;
  Status update(const Measurement& m, const ValveCommand& u) noexcept;
  void euler_step(T y, T dy, T opening_supply, T opening_exhaust, bool adapt) noexcept;
  StateEstimate estimate() const noexcept { return this->chamber_and_load(); }
};

// ---------------------------------------------------------------------------------------------

template <class T>
class BasicFullOrderObserver;

struct FullOrderObserverParams {
  template <class T>
  using Kind = BasicFullOrderObserver<T>;
  static constexpr std::string_view kName = "full-order";
  ObserverModel base{};
  double l_y = 10.0;               //!< position filter gain of (5.23a) [1/s]
  LoadAdaptation adaptation{};
  FreezeRule freeze{};
  std::array<double, 4> theta0{};  //!< initial theta_hat [-]
  double d0 = 2500.0;              //!< initial D_hat [N s/m]
};

template <class T>
struct FullOrderState : ChamberEstimate<T>, AdaptedLoad<T> {
  T y_hat = 0;  //!< position estimate of (5.23a) [m]
};

//! (5.23): the full-order observer of 5.4 with (5.14) and (5.17); the load at y_hat (5.23b).
template <class T>
class BasicFullOrderObserver : public ObserverFront<BasicFullOrderObserver<T>, FullOrderObserverParams, FullOrderState<T>, T> {
  using Front = ObserverFront<BasicFullOrderObserver<T>, FullOrderObserverParams, FullOrderState<T>, T>;
  using Front::in_;
  using Front::p_;
  using Front::rt_;
  using Front::x_;

 public:
  explicit BasicFullOrderObserver(const FullOrderObserverParams& p) noexcept;
  using Front::estimate;
  //! The first update still takes the first measurement as y_hat.
  Status update(const Measurement& m, const ValveCommand& u) noexcept;
  void euler_step(T y, T dy, T opening_supply, T opening_exhaust, bool adapt) noexcept;
  //! As the adaptive reduced-order one, with y = y_hat.
  StateEstimate estimate() const noexcept {
    StateEstimate e = this->chamber_and_load();
    e.y = static_cast<double>(this->x_.y_hat);
    return e;
  }
};

// ---------------------------------------------------------------------------------------------

template <class T>
class BasicFilteredFullOrderObserver;

//! What the filtered variant adds to the adaptation of (5.14), (5.17).
struct NoiseRobustAdaptation {
  //! No adaptation while |y - y_hat| is below this: one std of the position noise of 2.2.4 by
  //! default (measured: it changes the Table 5.3 figures by at most 0.4 kPa either way) [m].
  double dead_zone = 0.0986e-3;
  //! Within this of an end stop the position error drives neither the mass injection nor the
  //! adaptation: the readings beyond the stop cannot be followed, those inside it can, and that
  //! bias would drain chamber A at rest (three noise stds of 2.2.4) [m].
  double stop_band = 3.0 * 0.0986e-3;
  double leakage = 0.0;  //!< sigma of the leakage -sigma (theta_hat - theta0), likewise D_hat [1/s]
};

struct FilteredFullOrderObserverParams {
  template <class T>
  using Kind = BasicFilteredFullOrderObserver<T>;
  static constexpr std::string_view kName = "full-order-filtered";
  ObserverModel base{};
  double l_y = 10.0;               //!< position filter gain of (5.23a) [1/s]
  LoadAdaptation adaptation{};
  NoiseRobustAdaptation robust{};
  FreezeRule freeze{};
  std::array<double, 4> theta0{};  //!< initial theta_hat, and the prior the leakage pulls to [-]
  double d0 = 2500.0;              //!< initial D_hat, and its prior [N s/m]
};

//! The full-order observer with the future work of 7.2: every place (5.23) uses the
//! differentiated measurement ydot (the injections l_v, l_m, the |ydot| of (5.6c) and the
//! adaptation error ydot - v_hat) takes the observer's own y_hat dot = v_hat + l_y (y - y_hat)
//! instead, so ydot - v_hat becomes l_y (y - y_hat): the noise enters once, not differentiated.
//! The adaptation (5.14), (5.17) then integrates it only outside a dead zone scaled to the noise,
//! with an optional leakage towards the prior. The thesis's observer stays `full-order`.
template <class T>
class BasicFilteredFullOrderObserver
    : public ObserverFront<BasicFilteredFullOrderObserver<T>, FilteredFullOrderObserverParams, FullOrderState<T>, T> {
  using Front = ObserverFront<BasicFilteredFullOrderObserver<T>, FilteredFullOrderObserverParams, FullOrderState<T>, T>;
  using Front::in_;
  using Front::p_;
  using Front::rt_;
  using Front::x_;

 public:
  explicit BasicFilteredFullOrderObserver(const FilteredFullOrderObserverParams& p) noexcept;
  using Front::estimate;
  Status update(const Measurement& m, const ValveCommand& u) noexcept;
  //! dy is not used: the step takes h y_hat dot in its place.
  void euler_step(T y, T dy, T opening_supply, T opening_exhaust, bool adapt) noexcept;
  StateEstimate estimate() const noexcept {
    StateEstimate e = this->chamber_and_load();
    e.y = static_cast<double>(this->x_.y_hat);
    return e;
  }
};

// ---------------------------------------------------------------------------------------------

template <class T>
class BasicGradientObserver;

struct GradientObserverParams {
  template <class T>
  using Kind = BasicGradientObserver<T>;
  static constexpr std::string_view kName = "gradient";
  ObserverModel base{};
  GradientGains gradient{};
  FreezeRule freeze{};
  std::array<double, 4> theta0{};  //!< initial theta_hat [-]
  double d0 = 2500.0;              //!< initial D_hat [N s/m]
  double f0 = 400.0;               //!< initial F_hat [N]
};

template <class T>
struct GradientState : ChamberEstimate<T>, AdaptedLoad<T> {
  T f = 0;  //!< F_hat [N]
  // the 1/(1 + t_d s)^2 filters of Figure 5.7, (value, derivative) each
  std::array<std::array<T, 2>, 4> phi_f{};
  std::array<T, 2> y_f{}, z_f{}, r_f{};
};

//! (5.6) with theta, D and F from the gradient method (5.19)-(5.22): 5.3.4.
template <class T>
class BasicGradientObserver : public ObserverFront<BasicGradientObserver<T>, GradientObserverParams, GradientState<T>, T> {
  using Front = ObserverFront<BasicGradientObserver<T>, GradientObserverParams, GradientState<T>, T>;
  using Front::in_;
  using Front::p_;
  using Front::rt_;
  using Front::x_;

 public:
  explicit BasicGradientObserver(const GradientObserverParams& p) noexcept;
  using Front::estimate;
  Status update(const Measurement& m, const ValveCommand& u) noexcept;
  void euler_step(T y, T dy, T opening_supply, T opening_exhaust, bool adapt) noexcept;
  StateEstimate estimate() const noexcept { return this->chamber_and_load(); }
};

extern template class BasicReducedOrderObserver<double>;
extern template class BasicReducedOrderObserver<float>;
extern template class BasicAdaptiveReducedOrderObserver<double>;
extern template class BasicAdaptiveReducedOrderObserver<float>;
extern template class BasicFullOrderObserver<double>;
extern template class BasicFullOrderObserver<float>;
extern template class BasicFilteredFullOrderObserver<double>;
extern template class BasicFilteredFullOrderObserver<float>;
extern template class BasicGradientObserver<double>;
extern template class BasicGradientObserver<float>;

using ReducedOrderObserver = BasicReducedOrderObserver<double>;
using AdaptiveReducedOrderObserver = BasicAdaptiveReducedOrderObserver<double>;
using FullOrderObserver = BasicFullOrderObserver<double>;
using GradientObserver = BasicGradientObserver<double>;
using FilteredFullOrderObserver = BasicFilteredFullOrderObserver<double>;
using FullOrderObserverF = BasicFullOrderObserver<float>;

}  // namespace epclutch::estimation
