#pragma once
//! The adaptive nonlinear observers of Chapter 5 on the observer-design model (5.5):
//! reduced-order (5.6) with injection gains l_v, l_m; adaptation of the load weights theta
//! (5.14) and the viscous friction D (5.17, corrected); the full-order observer (5.23) with the
//! position filter l_y; the gradient-method alternative (5.19)-(5.22).
//!
//! Timing (6.1.1): measurements every sample period (1 ms) held; the observer is integrated by
//! explicit Euler at its own step (0.1 ms). The ydot-injections are implemented without
//! differentiating y (Remark 5.2.1): each Euler step adds l (y_k - y_{k-1}) where the discrete
//! forms of 6.1.1 do, i.e. the measurement increment enters at the step a new sample arrives;
//! the z-update is the discrete one of Remark 5.2.1. The commanded valve input passes through the
//! observer's own copy of the valve delays (6.1). Allocation-free and exception-free after
//! construction.

#include <array>
#include <cstdint>

#include "epclutch/plant/model.hpp"
#include "epclutch/plant/valves.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::estimation {

enum class ObserverKind {
  ReducedOrder,          //!< (5.6), fixed theta and D
  AdaptiveReducedOrder,  //!< (5.6) with (5.14) and (5.17)
  FullOrder,             //!< (5.23) with (5.14) and (5.17)
  Gradient,              //!< (5.6) with theta, D, F from the gradient method (5.19)-(5.22)
};

//! Gains (Table 5.2 by default) and the adaptation switches of 5.3.3 / 6.1.1.
struct ObserverGains {
  double l_y = 10.0;            //!< position filter gain of (5.23a) [1/s]
  double l_v = 2000.0;          //!< velocity injection [N s/m]
  double l_m = 1e-5;            //!< mass injection [kg m^2 / m] (enters as l_m / V_A)
  double gamma = 0.1;           //!< Gamma = gamma I of (5.14)
  double gamma_boost = 30.0;    //!< Gamma is this many times larger for boost_low <= y <= boost_high (6.1.1)
  double boost_low = 3e-3;      //!< [m]
  double boost_high = 6e-3;     //!< [m]
  double gamma_d = 1e6;         //!< gamma_D of (5.17)
  //! Adaptation is frozen while the measured position moved less than this over the last
  //! `freeze_window` (5.3.3; THESIS-NOTES.md: 3 sqrt(2) noise std, about 0.42 mm) [m].
  double freeze_threshold = 3.0 * 1.41421356237 * 0.0986e-3;
  double freeze_window = 10e-3;  //!< [s], a multiple of the sample period
  //! Adaptation starts only after this many consecutive samples over the threshold: with white
  //! noise alone a 3-sigma exceedance happens in 0.27 % of the samples, two in a row in 7e-6.
  int freeze_debounce = 2;
  // gradient method (5.19)-(5.22); the thesis gives no values (docs/model.md)
  double t_d = 20e-3;           //!< filter time constant of 1/(1 + t_d s)^2 [s]
  double lambda_theta = 2e-3;   //!< lambda_1 of (5.20)
  double lambda_d = 2e5;        //!< lambda_2 of (5.21)
  double lambda_f = 20.0;       //!< lambda_3 of (5.22)
};

//! Bounds the adaptation keeps its estimates in (parameter projection).
struct AdaptationBounds {
  double theta_min = 0.0, theta_max = 1e3;  //!< each theta_hat_i [-]
  double d_min = 0.0, d_max = 1e5;          //!< D_hat [N s/m]
  double f_min = 1.0, f_max = 1e4;          //!< F_hat (gradient method) [N]
};

struct ObserverParams {
  ObserverKind kind = ObserverKind::FullOrder;
  plant::PlantParams model{};          //!< the observer-design model (Table 5.1 / 6.1); D_z is ignored (5.1)
  plant::ValveSetParams valves{};      //!< the observer's copy of the valve delays
  ObserverGains gains{};
  AdaptationBounds bounds{};
  double step = 1e-4;                  //!< Euler step [s]
  double sample_period = 1e-3;         //!< measurement period [s]
  std::array<double, 4> theta0{};      //!< initial theta_hat
  double d0 = 2500.0;                  //!< initial D_hat [N s/m]
  double f0 = 400.0;                   //!< initial F_hat [N] (gradient method; the others use the model's F)
  double y_reject = 1e-3;              //!< a measurement further than this outside [0, stroke] is rejected [m]
};

//! Everything that changes: the whole memory of an observer, in the observer's scalar T
//! (double, or float for a single-precision ECU).
template <class T>
struct BasicObserverState {
  T y_hat = 0;    //!< position estimate [m] (full-order; else the held measurement)
  T v_hat = 0;    //!< velocity [m/s]
  T z_hat = 0;    //!< normalized deflection [-]
  T m_a = 0;      //!< air mass in A [kg]
  T m_b = 0;      //!< air mass in B [kg]
  std::array<T, 4> theta{};  //!< theta_hat
  T d = 0;        //!< D_hat
  T f = 0;        //!< F_hat
  T y_meas = 0;   //!< last accepted measurement [m]
  // gradient method: 1/(1 + t_d s)^2 filters, (value, derivative) each
  std::array<std::array<T, 2>, 4> phi_f{};
  std::array<T, 2> y_f{}, z_f{}, r_f{};
};
using ObserverState = BasicObserverState<double>;

//! The observer, its state and arithmetic in T. What stays double in every instantiation: the
//! parameters (converted where used), time and the valve delay lines (150 s at 0.1 ms steps
//! needs more than float's 24 bits), and the StateEstimate it hands to a controller.
//! Instantiated for double (Observer) and float (ObserverF) in observer.cpp.
template <class T>
class BasicObserver {
 public:
  static constexpr int kWindow = 256;  //!< longest freeze window in samples (+1)
  using State = BasicObserverState<T>;

  explicit BasicObserver(const ObserverParams& p) noexcept;

  //! One sample: the measurement of this sample and the valve command decided at it.
  //! Returns Ok, or NonFinite if the estimates became non-finite (the state is then kept).
  Status update(const Measurement& m, const ValveCommand& u) noexcept;

  //! What a controller sees (Remark 6.1.1): y_hat, v_hat, x3 = R T0 m_A_hat, p_A_hat, and for the
  //! adaptive kinds theta_hat and D_hat.
  StateEstimate estimate() const noexcept;
  double p_a_hat() const noexcept;  //!< [Pa]
  double p_b_hat() const noexcept;  //!< [Pa]
  const State& state() const noexcept { return x_; }
  //! Replaces the estimates (e.g. to start from chosen initial errors); the first update still
  //! takes the first measurement as y_hat.
  void reset(const State& x) noexcept { x_ = x; }
  const ObserverParams& params() const noexcept { return p_; }
  long rejected() const noexcept { return rejected_; }
  bool adapting() const noexcept { return adapting_; }

  //! One Euler step with measurement increment dy over the step (Remark 5.2.1: dy = y_k - y_{k-1};
  //! the ydot form passes ydot * step), the mean valve openings, and whether to adapt. Public so
  //! that the two forms can be compared and the continuous-time propositions tested.
  void euler_step(T y, T dy, T opening_supply, T opening_exhaust, bool adapt) noexcept;

 private:
  bool adaptive() const noexcept { return p_.kind != ObserverKind::ReducedOrder; }
  T gamma_at(T y) const noexcept;
  void project() noexcept;

  ObserverParams p_;
  State x_{};
  plant::DelayLine supply_, exhaust_;
  std::array<T, kWindow> history_{};
  int window_ = 10, head_ = 0;
  long samples_ = 0, rejected_ = 0;
  int moving_ = 0;  // consecutive samples over the freeze threshold
  bool adapting_ = false;
  T rt_ = 0;
};

extern template class BasicObserver<double>;
extern template class BasicObserver<float>;
using Observer = BasicObserver<double>;
using ObserverF = BasicObserver<float>;

}  // namespace epclutch::estimation
