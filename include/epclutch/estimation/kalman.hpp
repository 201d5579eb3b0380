// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Kalman filters on the observer-design model (5.5) / (6.1), augmented by the load weights theta
//! and the viscous friction D as random walks (beyond the thesis: 5.1 rejected an EKF on the cost
//! of 2011 ECUs; docs/model.md "Kalman filters"):
//!   ExtendedKalmanFilter   the model linearised along the estimate (the Jacobian of each Euler
//!                          step, composed over the sample);
//!   UnscentedKalmanFilter  the same augmented model through the unscented transform (2n sigma
//!                          points, alpha = 1, beta = 0, kappa = 0: the spherical cubature rule,
//!                          all weights positive), to check the linearisation.
//!
//! State s = (y, v, m_A, m_B, z, theta_1..theta_n, D[, c_s, c_e]), n the load basis's size (at most 4),
//! c_s, c_e the flow capacities of the two valves relative to the model's (R T C_s, R T C_e: a
//! clutch's valves and its air temperature, which the model's chamber masses cannot tell apart)
//! when flow_scale0_std > 0:
//!   (5.5a) ydot = v
//!   (5.5b) M vdot = -phi(y)^T theta - D v - F z + A_A R T0 m_A / V_A(y) - A_B R T0 m_B / V_B(y) - A_0 P0
//!   (5.5c) (F / K_z) zdot = v - |v| z
//!   (5.5d) m_A dot = c_s w_s(p_A, u_s) - c_e w_e(p_A, u_e),  (5.5e) m_B dot = w_r(p_B)
//!   theta dot = w_theta, D dot = w_D (random walks, only while the freeze rule of 5.3.3 lets the
//!   parameters adapt: at rest they are not observable and their variance would only grow; nor
//!   are they corrected then, Schmidt's consider filter, with the Joseph form valid for that gain).
//! Measurement y_k = y(t_k) + b + noise, b the sensor's mean, the noise white with the stated
//! variance (2.2.4: 9.72e-3 mm^2, mean -0.0183 mm).
//!
//! Timing as the observers (6.1.1): the model is integrated by explicit Euler at the observer's
//! step (0.1 ms) with the mean valve openings of the observer's copy of the valve delays; each
//! sample, update() corrects with the sample y_k, then predicts to t_{k+1}, so estimate() is the
//! prediction for the next sample, as for the observers of Chapter 5. The covariance is kept in
//! scaled units (mm, dm/s, g, 10 g, -, -, kN s/m), symmetric by construction (the Joseph form of
//! the scalar correction, P = J P J^T + Q), positive definite (checked in the tests every sample),
//! with each variance capped at the state's physical range (each parameter's at its initial value). Estimates are projected onto their
//! bounds (theta, D as the adaptive observers', masses positive, |z| <= 1, the end stops).
//! Allocation-free and exception-free; arithmetic in T (double, or float for the ECU).

#include <array>
#include <cmath>
#include <string_view>

#include "epclutch/estimation/observer.hpp"

namespace epclutch::estimation {

//! Most states of the augmented model: y, v, m_A, m_B, z, four theta, D, the two flow scales.
inline constexpr int kMaxKalmanStates = 8 + physics::kMaxBasisFunctions;

//! The noise the filters assume (scenario keys of [observer], docs/scenario-keys.md).
struct KalmanNoise {
  double measurement_std = 0.0986e-3;   //!< position noise std [m] (2.2.4: variance 9.72e-3 mm^2)
  double measurement_bias = -0.0183e-3; //!< position noise mean, subtracted [m] (2.2.4)
  double position_std = 1e-6;           //!< unmodelled change of the position per sample [m]
  double force_std = 20.0;              //!< unmodelled force on the piston, std per sample [N]
  double flow_std = 1e-6;               //!< unmodelled mass flow into each chamber (a leak), std per sample [kg/s]
  double flow_relative_std = 0.05;      //!< error of the modelled flow, relative, std per sample [-]
  double deflection_std = 0.01;         //!< unmodelled change of z per sample, while the position moves [-]
  double theta_rate_std = 0.05;         //!< random walk of each theta_i [1/sqrt(s)] while adapting
  double d_rate_std = 100.0;            //!< random walk of D [N s/m / sqrt(s)] while adapting
  double theta0_std = 5.0;              //!< initial std of each theta_i; also the cap of its std [-]
  double d0_std = 2500.0;               //!< initial std of D_hat; also the cap [N s/m]
  //! A reading whose innovation exceeds this many predicted standard deviations is an outlier:
  //! it is taken with its measurement variance inflated until the innovation sits on the gate
  //! (robust scaling, Chang 2014: R_f = (f - 1) H P H^T + f R), so that one bad reading moves the
  //! estimate by at most `innovation_gate` stds and a real jump is followed, never rejected
  //! outright (0: no scaling). After kReinitAfter outliers in a row the position and the velocity
  //! are re-initialised from the readings (counted in the trace's filter_resets).
  double innovation_gate = 6.0;
  //! Innovation-driven process noise (Sage-Husa / Ding 2007): the normalised innovation squared,
  //! averaged over `nis_window_s`, above 2 inflates the process noise of v, m_A and m_B by that
  //! average / 2, at most this factor; it decays back as the average does (1: off).
  double adaptive_noise_max = 10.0;
  double nis_window = 0.05;             //!< averaging window of the normalised innovation squared [s]
  //! Initial std of each valve's flow-capacity scale c_s, c_e (0: not estimated, the model's
  //! conductances and temperature are taken as they are); also the cap of its std [-].
  double flow_scale0_std = 0.0;
  double flow_scale_rate_std = 0.05;    //!< random walk of each flow scale while its valve is open [1/sqrt(s)]
  double flow_scale_min = 0.5;          //!< projection of each flow scale [-]
  double flow_scale_max = 1.5;          //!< [-]
};

//! The bounds the estimates are projected onto.
struct KalmanBounds {
  double theta_min = 0.0, theta_max = 1e3;  //!< each theta_hat_i [-]
  double d_min = 0.0, d_max = 1e5;          //!< D_hat [N s/m]
};

//! Readings a re-initialisation fits the velocity to (least squares).
inline constexpr int kRecentReadings = 8;

//! What the filters carry beyond the chamber estimate: the covariance in scaled units.
template <class T>
struct KalmanState : ChamberEstimate<T>, AdaptedLoad<T> {
  T y_hat = 0;  //!< position estimate [m]
  std::array<std::array<T, kMaxKalmanStates>, kMaxKalmanStates> p{};  //!< covariance, scaled units
  T flow_supply = 1;       //!< flow-capacity scale of the supply valve c_s [-]
  T flow_exhaust = 1;      //!< flow-capacity scale of the exhaust valve c_e [-]
  T innovation = 0;        //!< last innovation y_k - b - y_hat [m]
  T innovation_var = 0;    //!< its predicted variance [m^2]
  T nis_mean = 1;          //!< normalised innovation squared, averaged over nis_window [-]
  T noise_scale = 1;       //!< the process noise's present inflation [-]
  int gated_in_a_row = 0;  //!< consecutive outliers
  long gated = 0;          //!< outliers in all (readings taken with an inflated variance)
  long resets = 0;         //!< re-initialisations of the position and velocity from the readings
  std::array<T, kRecentReadings> recent{};  //!< the last readings, newest at recent_head - 1 [m]
  int recent_head = 0, recent_n = 0;
};

//! Parameters of both filters.
struct KalmanParams {
  ObserverModel base{};            //!< the model (l_v, l_m unused), timing, the valve delays, the range rejection
  KalmanNoise noise{};
  KalmanBounds bounds{};
  FreezeRule freeze{};             //!< the parameters' random walk only while the position moves (5.3.3)
  std::array<double, 4> theta0{};  //!< initial theta_hat [-]
  double d0 = 2500.0;              //!< initial D_hat [N s/m]
};

template <class T>
class BasicExtendedKalmanFilter;
template <class T>
class BasicUnscentedKalmanFilter;

struct ExtendedKalmanFilterParams : KalmanParams {
  template <class T>
  using Kind = BasicExtendedKalmanFilter<T>;
  static constexpr std::string_view kName = "ekf";
};
struct UnscentedKalmanFilterParams : KalmanParams {
  template <class T>
  using Kind = BasicUnscentedKalmanFilter<T>;
  static constexpr std::string_view kName = "ukf";
};

//! The augmented state as a vector, scaled (s_i = x_i / scale_i).
template <class T>
using KalmanVector = std::array<T, kMaxKalmanStates>;

//! What the two filters share: the augmented model, its scaling, the correction, the bounds.
//! `Derived::predict(supply, exhaust openings per step)` moves the state and covariance over one sample.
template <class Derived, class P, class T>
class KalmanFront : public ObserverFront<Derived, P, KalmanState<T>, T> {
  using Front = ObserverFront<Derived, P, KalmanState<T>, T>;

 public:
  static constexpr int kReinitAfter = 10;  //!< outliers in a row before y and v are taken from the readings
  using Front::estimate;
  //! One sample: the measurement of this sample and the valve command decided at it.
  Status update(const Measurement& m, const ValveCommand& u) noexcept;
  //! y = y_hat and the pressures at y_hat; theta_hat, D_hat.
  StateEstimate estimate() const noexcept;
  //! Number of states n: 6 + the load basis's size.
  int states() const noexcept { return n_; }
  //! The covariance of the physical states i, j (units of the states, m, m/s, kg, kg, -, -, N s/m).
  double covariance(int i, int j) const noexcept;
  //! Whether the covariance is symmetric and positive definite (Cholesky; for the tests).
  bool covariance_positive_definite() const noexcept;
  //! Normalised estimation error squared e^T P^-1 e of the physical error e (for the NEES test;
  //! NaN when P is not positive definite).
  double nees(const KalmanVector<double>& error) const noexcept;
  //! The state as a physical vector (y, v, m_A, m_B, z, theta, D).
  KalmanVector<double> vector() const noexcept;
  //! The trace columns of the observers, then p_a_std_pa, innovation_m, flow_supply_scale and
  //! flow_exhaust_scale (when estimated) and filter_resets.
  int columns(const char** names) const noexcept;
  void record(double* out) const noexcept;
  long gated() const noexcept { return this->x_.gated; }
  long resets() const noexcept { return this->x_.resets; }
  //! Index of the first flow scale in the state vector (-1: not estimated).
  int flow_index() const noexcept { return n_flow_ > 0 ? d_index_ + 1 : -1; }
  //! The cap of each variance in physical units (the physical range of the state).
  double variance_cap(int i) const noexcept {
    const auto a = static_cast<std::size_t>(i);
    return static_cast<double>(cap_[a]) * static_cast<double>(scale_[a]) * static_cast<double>(scale_[a]);
  }

  // The model, public for the tests (Jacobian against finite differences).
  //! One Euler step of the augmented model in physical units; with `jac` (row-major n x n,
  //! physical units) also d(next)/d(state). Applies the end stops, |z| <= 1 and positive masses.
  //! `physical_rows_only`: only the rows of y, v, m_A, m_B, z are written (the parameters' rows are
  //! unit rows, left as the caller set them).
  void model_step(KalmanVector<T>& x, T opening_supply, T opening_exhaust, T* jac, bool physical_rows_only = false) const noexcept;

 protected:
  KalmanFront(const P& p) noexcept;
  void to_vector(KalmanVector<T>& x) const noexcept;
  void from_vector(const KalmanVector<T>& x) noexcept;
  void correct(T y) noexcept;
  //! dma, dmb: the masses' change over the sample; whether each valve was open during it.
  void add_process_noise(T dma, T dmb, bool open_supply, bool open_exhaust) noexcept;
  void project() noexcept;
  void cap_variance() noexcept;
  void reinitialise(T y) noexcept;
  //! The mean openings at Euler step j of this sample (the delay copies are read once, in
  //! order), remembering whether each valve was open during the sample.
  void openings(int j, T& supply, T& exhaust) noexcept {
    this->in_.openings(this->p_.base, j, supply, exhaust);
    open_supply_ = open_supply_ || supply > T(0);
    open_exhaust_ = open_exhaust_ || exhaust > T(0);
  }
  bool open_supply_ = false, open_exhaust_ = false;
  void adapt_noise(T nis) noexcept;
  int n_ = 6;
  int n_theta_ = 0;
  int d_index_ = 5;               //!< index of D
  int n_flow_ = 0;                //!< flow scales estimated (0 or 2)
  KalmanVector<T> scale_{};       //!< physical = scaled * scale
  KalmanVector<T> cap_{};         //!< cap of each variance, scaled units (0: none)
  int steps_ = 10;                //!< Euler steps per sample

  friend Derived;
};

//! The extended Kalman filter: the state by the Euler steps of the model, the covariance by the
//! product J of the steps' Jacobians, P = J P J^T + Q.
template <class T>
class BasicExtendedKalmanFilter : public KalmanFront<BasicExtendedKalmanFilter<T>, ExtendedKalmanFilterParams, T> {
  using Base = KalmanFront<BasicExtendedKalmanFilter<T>, ExtendedKalmanFilterParams, T>;

 public:
  explicit BasicExtendedKalmanFilter(const ExtendedKalmanFilterParams& p) noexcept : Base(p) {}
  void predict() noexcept;
};

//! The unscented Kalman filter: 2n sigma points through the Euler steps of the model.
template <class T>
class BasicUnscentedKalmanFilter : public KalmanFront<BasicUnscentedKalmanFilter<T>, UnscentedKalmanFilterParams, T> {
  using Base = KalmanFront<BasicUnscentedKalmanFilter<T>, UnscentedKalmanFilterParams, T>;

 public:
  explicit BasicUnscentedKalmanFilter(const UnscentedKalmanFilterParams& p) noexcept : Base(p) {}
  void predict() noexcept;
};

extern template class KalmanFront<BasicExtendedKalmanFilter<double>, ExtendedKalmanFilterParams, double>;
extern template class KalmanFront<BasicExtendedKalmanFilter<float>, ExtendedKalmanFilterParams, float>;
extern template class KalmanFront<BasicUnscentedKalmanFilter<double>, UnscentedKalmanFilterParams, double>;
extern template class KalmanFront<BasicUnscentedKalmanFilter<float>, UnscentedKalmanFilterParams, float>;
extern template class BasicExtendedKalmanFilter<double>;
extern template class BasicExtendedKalmanFilter<float>;
extern template class BasicUnscentedKalmanFilter<double>;
extern template class BasicUnscentedKalmanFilter<float>;

using ExtendedKalmanFilter = BasicExtendedKalmanFilter<double>;
using ExtendedKalmanFilterF = BasicExtendedKalmanFilter<float>;
using UnscentedKalmanFilter = BasicUnscentedKalmanFilter<double>;
using UnscentedKalmanFilterF = BasicUnscentedKalmanFilter<float>;

}  // namespace epclutch::estimation
