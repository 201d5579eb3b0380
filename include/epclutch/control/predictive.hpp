// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The predictive on/off controller (beyond the thesis; docs/model.md, "Beyond the thesis: the
//! predictive on/off controller"): each sample it predicts the actuator model (6.1) / (5.5) from
//! the state estimate, with the load theta_hat and damping D_hat the estimator believes (Remark
//! 6.1.1), the valve delays of its model and the commands it has already sent, and chooses
//! u in {-1, 0, 1}:
//!
//!   - closed: the valves stay closed from now on (u = 0). Its predicted end position y_H(0),
//!     low-passed while the valves rest, decides: within the hold band, nothing is commanded;
//!   - "open the valve towards the set point for k samples, then closed" (move blocking, k in
//!     1 .. K): the end position y_H(k) grows monotonically with k, so the k whose end position
//!     is nearest the set point is found by bisection (about log2 K predictions, the open
//!     trajectory computed once and shared, every candidate continued from its closing step),
//!     then refined down the cost int |y - r| dt + w_T |y_H - r|;
//!   - a valve opens when its best k lands nearer than closed does and costs less by the price
//!     of an opening; an open valve stays open while one more sample costs less than closing now;
//!   - with sub-sample closing, the last sample of an opening whose end positions k - 1 and k
//!     bracket the aim is a PWM duty: its mean opening (3.19)/(3.20) interpolated between the
//!     two, refined by one regula-falsi prediction (the end position moves by a fifth of a
//!     millimetre per sample of a fast release, the tolerance of 2.2.1 is 0.2 mm); it is part of
//!     the same opening (no extra valve cycle), and the next sample closes;
//!   - learned landing: a long move's travel, measured at the first rest after it, over the
//!     travel its model predicted at the closing is a gain g (per valve, low-passed at
//!     `landing_rate`, within 0.8 .. 1.25); the next long move the same way aims at
//!     y_0 + (r - y_0) / g. It corrects what the estimate cannot see (a flow, a friction, a
//!     temperature of this clutch) from the clutch's own repeated moves;
//!   - braking: a step's long move that would settle into the arrival band later than
//!     `brake_after` may close its valve later and then open the other one for b samples: for
//!     b of a third, two thirds and all of the longest brake B the k whose braked end position
//!     is nearest the aim is bisected, and the braked opening that settles first (stays within
//!     the band from the earliest step) replaces the unbraked one if it settles sooner. While
//!     the valve is open the plan is kept or re-bisected; where it closes, the brake's length is
//!     bisected anew from the state of that moment (0: no brake), and then the brake is held;
//!   - at rest (valves resting, the measured position standing still) the model's end position
//!     minus the piston's is an offset that shifts every later aim (offset-free predictive
//!     control); after a step's move the valves open again only from rest.
//!
//! The prediction is the 5-state model in the masses (y, v, m_A, m_B, z) at a coarse step: the
//! viscous term and the deflection z (5.1) implicit (stable at any step), the rest explicit, the
//! valves' openings averaged over each step (delays need not be multiples of it), the load from
//! a table over the stroke. A computation budget bounds the model steps of one decision.
//! Allocation-free and exception-free; arithmetic in T (double, or float for a single-precision
//! ECU).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "epclutch/physics/chamber.hpp"
#include "epclutch/physics/friction.hpp"
#include "epclutch/physics/load.hpp"
#include "epclutch/physics/valve_flow.hpp"
#include "epclutch/plant/model.hpp"
#include "epclutch/plant/valves.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::control {

//! The tuning of the predictive controller (scenario keys of [controller], docs/scenario-keys.md).
struct PredictiveSettings {
  double horizon = 0.16;          //!< prediction horizon from the decision [s]
  double max_hold = 0.10;         //!< longest opening considered, K samples [s] (< horizon)
  double step = 2e-3;             //!< step of the prediction [s]
  double band = 0.1e-3;           //!< hold band: nothing opens while |y_H(0) - r| is within it [m]
  double opening_price = 2e-5;    //!< price of one valve opening in the cost [m s]
  double terminal_weight = 0.3;   //!< the end error counts as if it lasted this long after the horizon [s]
  double sample_period = 1e-3;    //!< commands are held this long [s]
  double budget = 2000;           //!< most model steps of one decision (the bound of its computation time)
  double rest_window = 0.05;      //!< the valves rest and the measured position stands still this long: trust it [s]
  bool corrections_from_rest = true;  //!< after the step's move, open only from rest
  bool measured_position = false; //!< start the prediction at the measured position, not the estimate's
  double hold_filter = 0.02;      //!< time constant of the hold statistic's low-pass [s] (0: none)
  //! the last sample of an opening may be a PWM duty (3.19)/(3.20): the valve closes within the
  //! sample, where the predicted end position meets the aim
  bool sub_sample_closing = false;
  //! learned landing: rate at which each long move's measured travel over its predicted one
  //! corrects the aim of the next long move the same way (0: off)
  double landing_rate = 0.0;
  double landing_min_travel = 2e-3;  //!< a move this long or longer learns and is corrected [m]
  double landing_lead = 0.0;         //!< a long move aims this far past the set point, into the tolerance band [m]
  //! braking: the longest pulse of the other valve after a step's long move (0: no braking) [s]
  double max_brake = 0.0;
  double brake_min_travel = 2e-3;    //!< a step's move this long or longer may brake [m]
  double brake_band = 0.2e-3;        //!< braking is taken where it settles into this band around the aim sooner [m]
  double brake_after = 0.0;          //!< ... and only where without it the move would settle later than this [s]
};

template <class T>
class BasicPredictiveController;

//! The predictive controller: its prediction model (the observer-design model of Table 5.1 /
//! 6.1 by default), that model's valve delays, and its tuning.
struct PredictiveControllerParams {
  static constexpr std::string_view kName = "predictive";
  //! a valve commanded by the prediction; off while both rest
  static constexpr std::array<ModeName, 2> kModes = {kModeOff, ModeName{ControlMode{5}, "predictive"}};
  template <class T>
  using Kind = BasicPredictiveController<T>;
  plant::PlantParams prediction_model{};   //!< (6.1): load basis and theta, friction, flows
  plant::ValveSetParams prediction_valves{};  //!< the delays the controller assumes
  PredictiveSettings settings{};
};

//! What one decision did (for the benchmarks and the tests).
struct PredictiveDecisionInfo {
  int model_steps = 0;    //!< model steps computed (the budget bounds them)
};

template <class T>
class BasicPredictiveController {
 public:
  using Params = PredictiveControllerParams;
  static constexpr bool kUsesState = true;
  //! Its own code in the trace's mode column (CONTRACT.md): a valve commanded by the prediction.
  static constexpr ControlMode kMode = PredictiveControllerParams::kModes[1].code;
  static constexpr int kMaxSteps = 256;  //!< longest horizon in model steps
  static constexpr int kMaxPending = 16; //!< most commands in flight per valve the prediction reads
  //! The controller's copy of a valve's delay: its commands change at most once per sample, so
  //! 127 changes in flight cover the longest delay the schema allows (0.1 s) at 1 ms.
  using CommandLine = plant::BasicDelayLine<128>;

  explicit BasicPredictiveController(const Params& p) noexcept : p_(p) {
    const auto& s = p_.settings;
    h_ = T(s.step);
    arrive_tol_ = T(s.brake_band);
    brake_after_ = static_cast<int>(std::floor(s.brake_after / s.step + 1e-9));
    n_ = std::clamp(static_cast<int>(std::lround(s.horizon / s.step)), 1, kMaxSteps);
    k_max_ = std::max(1, static_cast<int>(std::lround(s.max_hold / s.sample_period)));
    k_brake_ = std::max(0, static_cast<int>(std::lround(s.max_brake / s.sample_period)));
    hold_alpha_ = s.sample_period / (s.hold_filter + s.sample_period);
    rest_n_ = std::clamp(static_cast<int>(std::lround(s.rest_window / s.sample_period)), 1, static_cast<int>(kRestWindow) - 1);
    supply_.reset(p_.prediction_valves.supply_delay, 0.0);
    exhaust_.reset(p_.prediction_valves.exhaust_delay, 0.0);
    const auto& m = p_.prediction_model;
    const auto& c = m.chamber;
    rt_ = T(c.gas_constant * c.temperature);
    inv_mass_ = T(1.0 / m.mass);
    coulomb_ = T(m.friction.coulomb);
    z_rate_ = T(m.friction.stiffness / m.friction.coulomb);
    p0_ = T(c.ambient_pressure);
    flow_ = m.flow;
    ps_ = T(m.flow.supply_pressure);
    // the load basis tabulated over the stroke (the force table is its combination with theta)
    inv_dy_ = T(kLoadTable / m.stroke);
    for (int j = 0; j <= kLoadTable; ++j) {
      std::array<double, physics::kMaxBasisFunctions> phi{};
      m.load.basis.evaluate(m.stroke * j / kLoadTable, phi.data());
      for (int i = 0; i < m.load.basis.size(); ++i) phi_table_[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = T(phi[static_cast<std::size_t>(i)]);
    }
  }

  ControlDecision decide(const ControlInput& in) noexcept {
    info_ = {};
    const double t = in.t;
    prepare_openings(t);
    // at rest within the band nothing is predicted: the valves have rested for the rest window,
    // the low-passed measured position stands still within the band of an unchanged set point
    const bool changed = in.reference != last_reference_;
    const bool rest = observe_rest(in.y_measured, moving_ || u_ != 0);
    if (changed) move_start_ = y_filtered_, learn_pending_ = false;
    if (learn_pending_ && rest) learn_landing(in.reference);
    if (rest && !changed && u_ == 0 && std::abs(y_filtered_ - in.reference) <= p_.settings.band) return command(t, 0);
    // nor while the piston settles after the step's move: the valves open again only from rest
    if (!rest && !changed && u_ == 0 && moved_ && p_.settings.corrections_from_rest) return command(t, 0);
    const StateEstimate& e = in.estimate;
    set_load(e.has_load ? e.theta.data() : p_.prediction_model.load.theta.data(),
             e.has_load ? e.d : p_.prediction_model.friction.viscous);
    damping_ = T(1) / (T(1) + h_ * viscous_ * inv_mass_);
    // the valves' flow capacities the estimator found (1 where it estimates none)
    flow_.conductance_supply = p_.prediction_model.flow.conductance_supply * e.flow_supply;
    flow_.conductance_exhaust = p_.prediction_model.flow.conductance_exhaust * e.flow_exhaust;
    X x0 = initial_state(e);
    if (p_.settings.measured_position) x0.y = std::clamp(T(in.y_measured), T(0), T(p_.prediction_model.stroke));
    const T r = T(in.reference);
    budget_ = static_cast<int>(p_.settings.budget);

    // closed from now on, in the model's view
    const Outcome model = run(x0, 0, 0, 0, r, T(0));
    // the model's offset: at rest, how far the model's closed end position lies from where the
    // piston stands (an error of the estimate's position, pressure or load); it shifts the aim
    // point of every prediction until the set point changes (offset-free predictive control)
    if (changed) offset_ = T(0);
    if (rest) {
      // within half the band the model is trusted (the low-passed measurement's own noise)
      const T d = model.error - T(y_filtered_ - in.reference), w = T(0.5 * p_.settings.band);
      offset_ = d > w ? d - w : (d < -w ? d + w : T(0));
    }
    // the learned landing shifts the aim of the step's long move
    T shift = offset_;
    const double travel = in.reference - move_start_;
    const bool inside = in.reference > kLandingMargin && in.reference < p_.prediction_model.stroke - kLandingMargin;
    if (p_.settings.landing_rate > 0.0 && inside && (changed || !moved_) && std::abs(travel) >= p_.settings.landing_min_travel) {
      // the step's move only: a correction from rest aims at the set point
      shift += T(travel * (1.0 / landing_gain_[travel > 0.0 ? 0 : 1] - 1.0) + (travel > 0.0 ? 1.0 : -1.0) * p_.settings.landing_lead);
    }
    const T aim = r + shift;
    Outcome closed = model;
    closed.error -= shift;
    bool closed_cost = shift == T(0);  // the cost is against r until re-run against the aim
    const auto closed_at_aim = [&]() -> const Outcome& {
      if (!closed_cost) closed = run(x0, 0, 0, 0, aim, T(0)), closed_cost = true;
      return closed;
    };
    // the hold statistic, what opens a valve from rest: the closed end error, low-passed while
    // the valves rest (noise in the estimate must not open them), reset at a change of the set
    // point and while a valve acts; at rest it is the measured position's error
    const bool fresh = changed || u_ != 0;
    last_reference_ = in.reference;
    filtered_error_ = fresh ? closed.error : filtered_error_ + T(hold_alpha_) * (closed.error - filtered_error_);
    const T statistic = rest ? closed.error : filtered_error_;
    int u = 0, plan = 0;
    T last = 1;  // mean opening of this sample's command (sub-sample closing: < 1)
    const T band = T(p_.settings.band);
    using std::abs;
    if (changed) moved_ = opened_ = false, brake_plan_ = 0, braking_ = 0;
    // a valve open the wrong way (the set point changed under it) is no move to finish; a plan
    // that brakes passes the set point closed, by design
    const bool wrong_way = u_ != 0 && brake_plan_ == 0 && T(u_) * closed.error > T(0) && abs(closed.error) > band;
    const bool braking = braking_ > 0;
    if (braking) {
      // the brake: the other valve, held for the samples decided where the move's valve closed
      if (--braking_ > 0) u = u_;
    } else if (u_ != 0 && last_ < T(1)) {
      // the last, partial sample of an opening has been commanded: the valve closes
    } else if (u_ == 0 || wrong_way) {
      // once the step's move is made, the valves open again only from rest: a correction decided
      // on a settling piston would answer the model's error in its transient
      if (abs(statistic) > band && (rest || !moved_ || !p_.settings.corrections_from_rest)) {
        const int s = statistic < T(0) ? 1 : -1;
        // aim where the statistic says the piston would end: the instantaneous prediction also
        // carries the estimate's noise, closed.error - statistic
        const T noise = closed.error - statistic, point = aim + noise;
        const Outcome stay = noise == T(0) ? closed_at_aim() : run(x0, 0, 0, 0, point, T(0));
        Outcome best = last_sample(s, stay, search(x0, s, stay, point), point);
        if (k_brake_ > 0 && !moved_ && abs(stay.error) >= T(p_.settings.brake_min_travel) && best.arrival > brake_after_ && budget_ >= 2 * n_) {
          // the braked opening: open longer, then the other valve for a third, two thirds or all
          // of the longest brake; the one that settles into the arrival band first
          Outcome braked = best;
          for (int i = 1; i <= 3 && budget_ >= 2 * n_; ++i) {
            const int b = std::max(1, (k_brake_ * i + 1) / 3);
            const Outcome c = search_braked(x0, s, b, point, nullptr, best.hold, std::min(k_max_, best.hold + 2 * b + 2));
            if (c.hold > 0 && abs(c.error) <= std::max(abs(best.error), band) && c.arrival < braked.arrival) braked = c;
          }
          best = braked;
        }
        if (best.hold > 0 && abs(best.error) < abs(stay.error) && best.cost + T(p_.settings.opening_price) < stay.cost) {
          u = s;
          plan = best.hold;
          last = best.last;
          brake_plan_ = best.brake;
        }
      }
    } else if (brake_plan_ > 0) {
      // an open valve whose plan brakes: the plan, one sample on, still beats braking now; else
      // (and near its end) the braked opening is bisected anew; where it says brake now, the
      // brake's length is bisected from this state
      start_open(x0);
      const Outcome now = run(x0, 0, u_, 0, aim, T(0), T(1), brake_plan_);
      bool keep = false;
      if (plan_ > kReplanWithin) {
        const Outcome shifted = candidate(u_, plan_ - 1, aim, T(1), brake_plan_);
        keep = shifted.cost < now.cost;
      }
      if (keep) {
        u = u_, plan = plan_ - 1;
      } else {
        const Outcome best = search_braked(x0, u_, brake_plan_, aim, &now);
        if (best.hold > 0) {
          u = u_, plan = best.hold;
        } else {
          const int b = brake_length(x0, u_, brake_plan_, aim, now);
          brake_plan_ = 0;
          if (b > 0) u = -u_, braking_ = b, brake_valve_ = u_;
        }
      }
    } else if (plan_ > kReplanWithin) {
      // an open valve whose plan closes it later: the plan, one sample on, still beats closing now
      // (re-planned in full only near its end, or when it no longer does)
      start_open(x0);
      const Outcome shifted = candidate(u_, plan_ - 1, aim);
      if (shifted.cost < closed_at_aim().cost) {
        u = u_;
        plan = plan_ - 1;
      } else {
        const Outcome best = search(x0, u_, closed_at_aim(), aim);
        if (best.hold > 0 && best.cost < closed.cost) u = u_, plan = best.hold;
      }
    } else if (T(u_) * closed.error < T(0)) {  // an open valve, and closing now stops short
      const Outcome best = last_sample(u_, closed_at_aim(), search(x0, u_, closed_at_aim(), aim), aim);
      if (best.hold > 0 && best.cost < closed.cost) u = u_, plan = best.hold, last = best.last;
    } else {  // closing now reaches the set point: one more sample?
      start_open(x0);
      if (candidate(u_, 1, aim).cost < closed_at_aim().cost) u = u_, plan = 1;
    }
    if (u != 0) opened_ = true;
    if (u_ != 0 && u == 0 && opened_) {
      // the step's move closes (its brake too): its predicted landing, to be compared with where
      // it rests
      if (!moved_) {
        landing_predicted_ = static_cast<double>(model.error) + in.reference, learn_pending_ = true;
        landing_valve_ = braking ? brake_valve_ : u_;
      }
      moved_ = true;
      brake_plan_ = 0;
    }
    plan_ = plan;
    return command(t, u, last);
  }
  bool switched_input() const noexcept { return true; }
  const Params& params() const noexcept { return p_; }
  //! What the last decision did.
  const PredictiveDecisionInfo& last_decision() const noexcept { return info_; }

 private:
  //! The prediction's state: position, velocity, the air masses of A and B, the deflection (5.1).
  struct X {
    T y = 0, v = 0, ma = 0, mb = 0, z = 0;
  };
  static constexpr int kNever = kMaxSteps + 1;  //!< an arrival step: none within the horizon
  //! A candidate's result: end error y_H - r, its cost, its hold k.
  struct Outcome {
    T error = 0, cost = 0;
    int hold = 0;
    T last = 1;     //!< mean opening of the last of the hold's samples (sub-sample closing: < 1)
    int brake = 0;  //!< samples of the other valve after the hold (braking)
    int arrival = kNever;  //!< prediction step from which the position stays within the arrival band of the aim
  };

  //! The load theta and damping of this decision; the force table follows a change of theta.
  void set_load(const double* theta, double viscous) noexcept {
    viscous_ = T(viscous);
    bool same = true;
    for (std::size_t i = 0; i < 4; ++i) same = same && T(theta[i]) == theta_[i];
    if (same && have_table_) return;
    for (std::size_t i = 0; i < 4; ++i) theta_[i] = T(theta[i]);
    const int n = p_.prediction_model.load.basis.size();
    for (std::size_t j = 0; j <= static_cast<std::size_t>(kLoadTable); ++j) {
      T f = 0;
      for (int i = 0; i < n; ++i) f += theta_[static_cast<std::size_t>(i)] * phi_table_[static_cast<std::size_t>(i)][j];
      force_table_[j] = f;
    }
    have_table_ = true;
  }
  //! f_l(y) from the force table, linearly interpolated [N].
  EPCLUTCH_INLINE T load(T y) const noexcept {
    const T x = y * inv_dy_;
    const int j = std::clamp(static_cast<int>(x), 0, kLoadTable - 1);
    const T frac = x - T(j);
    const T a = force_table_[static_cast<std::size_t>(j)], b = force_table_[static_cast<std::size_t>(j) + 1];
    return a + frac * (b - a);
  }

  //! The decision u: it enters the controller's copy of the valve delays.
  ControlDecision command(double t, int u, T last = 1) noexcept {
    u_ = u;
    last_ = last;
    ValveCommand duties = ValveCommand::from_switched(u);
    if (u != 0 && last < T(1)) {
      // the duty whose mean opening (3.19)/(3.20) is `last`
      const auto& f = p_.prediction_model.flow;
      const double r0 = u > 0 ? f.duty_start_supply : f.duty_start_exhaust, r1 = u > 0 ? f.duty_full_supply : f.duty_full_exhaust;
      (u > 0 ? duties.supply : duties.exhaust) = r0 + static_cast<double>(last) * (r1 - r0);
    }
    supply_.push(t, duties.supply);
    exhaust_.push(t, duties.exhaust);
    ControlDecision d;
    d.u = u;
    d.duties = duties;
    d.mode = u == 0 ? ControlMode::Off : kMode;
    return d;
  }

  //! Learned landing: the step's long move has come to rest; its measured travel over its
  //! predicted travel updates the gain of its valve.
  void learn_landing(double r) noexcept {
    learn_pending_ = false;
    const double predicted = landing_predicted_ - move_start_, actual = y_filtered_ - move_start_;
    const double stroke = p_.prediction_model.stroke, margin = kLandingMargin;
    const bool inside = y_filtered_ > margin && y_filtered_ < stroke - margin && landing_predicted_ > margin && landing_predicted_ < stroke - margin;
    if (!inside || std::abs(predicted) < p_.settings.landing_min_travel || std::abs(r - move_start_) < p_.settings.landing_min_travel) return;
    const double g = actual / predicted;
    if (!(g > 0.5 && g < 2.0)) return;
    double& gain = landing_gain_[landing_valve_ > 0 ? 0 : 1];
    gain = std::clamp(gain + p_.settings.landing_rate * (g - gain), kLandingGainMin, kLandingGainMax);
  }
  static constexpr double kLandingMargin = 0.5e-3;  //!< a landing this close to an end of the stroke may rest on it [m]
  static constexpr double kLandingGainMin = 0.8, kLandingGainMax = 1.25;

  //! The low-passed measured position and whether it has stood still, with the valves resting,
  //! over the rest window.
  bool observe_rest(double y, bool acting) noexcept {
    if (!std::isfinite(y)) return false;
    if (!have_y_) {
      y_filtered_ = y;
      have_y_ = true;
    }
    y_filtered_ += hold_alpha_ * (y - y_filtered_);
    const std::size_t head = static_cast<std::size_t>(rest_head_);
    const double old = rest_history_[(head + kRestWindow - static_cast<std::size_t>(rest_n_)) % kRestWindow];
    rest_history_[head] = y_filtered_;
    rest_head_ = (rest_head_ + 1) % static_cast<int>(kRestWindow);
    resting_ = acting ? 0 : resting_ + 1;
    return resting_ > rest_n_ && std::abs(y_filtered_ - old) < p_.settings.band;
  }

  //! The state the prediction starts from: the estimate's, with p_B = P_0 and the deflection of
  //! the static force balance where the estimator has no chamber B (the sensors).
  X initial_state(const StateEstimate& e) const noexcept {
    const auto& m = p_.prediction_model;
    const auto& c = m.chamber;
    X x;
    x.y = std::clamp(T(e.y), T(0), T(m.stroke));
    x.v = T(e.v);
    const T pa = std::max(T(e.p_a), p0_);
    const T pb = e.p_b > 0.0 ? T(e.p_b) : p0_;
    x.ma = pa * physics::volume_a(c, x.y) / rt_;
    x.mb = pb * physics::volume_b(c, x.y) / rt_;
    if (e.p_b > 0.0) {
      x.z = T(e.z);
    } else {
      const T net = physics::pressure_force(c, pa, pb) - load(x.y) - viscous_ * x.v;
      x.z = std::clamp(net / coulomb_, T(-1), T(1));
    }
    return x;
  }

  //! The commands in flight (the controller's own, through its model's delays) as the mean
  //! openings (3.19)/(3.20) over each prediction step when nothing more is commanded.
  void prepare_openings(double t) noexcept {
    const double tol = 1e-9;
    const auto& f = p_.prediction_model.flow;
    moving_ = false;
    fill_base(supply_, t, tol, f.duty_start_supply, f.duty_full_supply, p_.prediction_valves.supply_delay, base_supply_, n_base_supply_);
    fill_base(exhaust_, t, tol, f.duty_start_exhaust, f.duty_full_exhaust, p_.prediction_valves.exhaust_delay, base_exhaust_, n_base_exhaust_);
  }
  void fill_base(CommandLine& line, double t, double tol, double r0, double r1, double delay,
                 std::array<T, kMaxSteps>& out, int& n_out) noexcept {
    // piecewise constant: the acting duty until the first event, each event's until the next,
    // closed from t + delay on (what is commanded from now on is the candidate's)
    std::array<PendingDuty, kMaxPending> ev{};
    const double acting = line.output(t, tol);
    const int n_ev = line.pending(ev.data(), kMaxPending);
    moving_ = moving_ || n_ev > 0 || acting != 0.0;
    const double h = p_.settings.step, until = t + delay;
    n_out = std::min(n_, static_cast<int>(std::ceil(delay / h)));
    for (int j = 0; j < n_out; ++j) {
      const double a = t + j * h, b = std::min(a + h, until);
      double sum = 0.0, from = a, duty = acting;
      for (int i = 0; i <= n_ev && from < b; ++i) {
        const double to = i < n_ev ? std::min(b, std::max(from, ev[static_cast<std::size_t>(i)].t)) : b;
        sum += physics::mean_valve_opening(duty, r0, r1) * (to - from);
        if (i < n_ev) duty = ev[static_cast<std::size_t>(i)].duty;
        from = to;
      }
      out[static_cast<std::size_t>(j)] = T(sum / h);
    }
  }
  //! The opening of the commands in flight at prediction step j.
  T base(const std::array<T, kMaxSteps>& b, int n, int j) const noexcept { return j < n ? b[static_cast<std::size_t>(j)] : T(0); }

  //! The mean opening over prediction step j of a valve opened by the commands of samples
  //! 0 .. k - 1 (from now), with its delay, the last of them at mean opening `last`.
  T coverage(int j, int k, double delay, T last = 1) const noexcept {
    const double ts = p_.settings.sample_period;
    if (last >= T(1)) return window(j, delay, delay + k * ts);
    return window(j, delay, delay + (k - 1) * ts) + last * window(j, delay + (k - 1) * ts, delay + k * ts);
  }
  //! The share of prediction step j within [from, to) (seconds from now).
  T window(int j, double from, double to) const noexcept {
    const double h = p_.settings.step, a = j * h, b = a + h;
    return T(std::max(0.0, std::min(b, to) - std::max(a, from)) / h);
  }
  //! The delay the controller's model gives valve s (> 0: supply, < 0: exhaust) [s].
  double delay_of(int s) const noexcept { return s > 0 ? p_.prediction_valves.supply_delay : p_.prediction_valves.exhaust_delay; }

  //! One model step of (6.1) in the masses: viscous friction and z implicit, the rest explicit.
  EPCLUTCH_INLINE void advance(X& x, T os, T oe) const noexcept {
    const auto& m = p_.prediction_model;
    const auto& c = m.chamber;
    const T va = physics::volume_a(c, x.y), vb = physics::volume_b(c, x.y);
    const T pa = rt_ * x.ma / va, pb = rt_ * x.mb / vb;
    const T force = physics::pressure_force(c, pa, pb) - load(x.y) - coulomb_ * x.z;
    const T wv = physics::valve_flow(flow_, c.ambient_pressure, pa, os, oe);
    const T wr = physics::restriction_flow(flow_, c.ambient_pressure, pb);
    x.v = (x.v + h_ * inv_mass_ * force) * damping_;
    x.y += h_ * x.v;
    if (x.y <= T(0)) {
      x.y = T(0);
      if (x.v < T(0)) x.v = T(0);
    } else if (x.y >= T(m.stroke)) {
      x.y = T(m.stroke);
      if (x.v > T(0)) x.v = T(0);
    }
    using std::abs;
    const T ah = z_rate_ * h_;
    x.z = (x.z + ah * x.v) / (T(1) + ah * abs(x.v));
    x.ma += h_ * wv;
    x.mb += h_ * wr;
    // an open valve does not overshoot its source's pressure (the explicit step near r = 1)
    const T va1 = physics::volume_a(c, x.y);
    if (os > T(0) && rt_ * x.ma > ps_ * va1) x.ma = ps_ * va1 / rt_;
    if (oe > T(0) && rt_ * x.ma < p0_ * va1) x.ma = p0_ * va1 / rt_;
  }

  //! The trajectory from x at step j0 to the horizon: valve s (0: none) open for k samples from
  //! now, then the other valve for `brake` samples; returns the end error and the cost from j0
  //! on plus `cost0`.
  Outcome run(X x, int j0, int s, int k, T r, T cost0, T last = 1, int brake = 0, int outside0 = 0) noexcept {
    using std::abs;
    T cost = cost0;
    int outside = outside0;  // the step after the last one outside the arrival band
    const double ts = p_.settings.sample_period, ds = delay_of(1), de = delay_of(-1);
    const double bd = delay_of(-s), b0 = bd + k * ts, b1 = bd + (k + brake) * ts;
    for (int j = j0; j < n_; ++j) {
      T os = base(base_supply_, n_base_supply_, j), oe = base(base_exhaust_, n_base_exhaust_, j);
      if (s > 0) os += coverage(j, k, ds, last);
      if (s < 0) oe += coverage(j, k, de, last);
      if (brake > 0) (s > 0 ? oe : os) += window(j, b0, b1);
      advance(x, os, oe);
      const T e = abs(x.y - r);
      cost += h_ * e;
      if (e > arrive_tol_) outside = j + 1;
    }
    info_.model_steps += n_ - j0;
    budget_ -= n_ - j0;
    Outcome o;
    o.error = x.y - r;
    o.cost = cost + T(p_.settings.terminal_weight) * abs(o.error);
    o.hold = k;
    o.last = last;
    o.brake = brake;
    o.arrival = outside >= n_ ? kNever : outside;
    return o;
  }

  //! The always-open trajectory of valve s (k = K) up to step j: its states and costs, computed once.
  void extend_open(int s, int j, T r) noexcept {
    using std::abs;
    const double delay = delay_of(s);
    while (open_n_ < j) {
      const int i = open_n_;
      X x = open_x_[static_cast<std::size_t>(i)];
      T os = base(base_supply_, n_base_supply_, i), oe = base(base_exhaust_, n_base_exhaust_, i);
      (s > 0 ? os : oe) += coverage(i, k_max_, delay);
      advance(x, os, oe);
      open_x_[static_cast<std::size_t>(i + 1)] = x;
      const T e = abs(x.y - r);
      open_cost_[static_cast<std::size_t>(i + 1)] = open_cost_[static_cast<std::size_t>(i)] + h_ * e;
      open_outside_[static_cast<std::size_t>(i + 1)] = e > arrive_tol_ ? i + 1 : open_outside_[static_cast<std::size_t>(i)];
      ++open_n_;
      ++info_.model_steps;
      --budget_;
    }
  }

  //! Candidate k of valve s: the shared open trajectory up to the step its valve closes in, then
  //! its own continuation.
  Outcome candidate(int s, int k, T r, T last = 1, int brake = 0) noexcept {
    const double ts = p_.settings.sample_period;
    const int full = last < T(1) ? k - 1 : k;  // the open trajectory is shared while fully open
    double until = delay_of(s) + full * ts;
    if (brake > 0) until = std::min(until, delay_of(-s) + k * ts);  // ... and the other valve closed
    const int j = std::min(n_, static_cast<int>(until / p_.settings.step));
    extend_open(s, j, r);
    return run(open_x_[static_cast<std::size_t>(j)], j, s, k, r, open_cost_[static_cast<std::size_t>(j)], last, brake,
               open_outside_[static_cast<std::size_t>(j)]);
  }

  //! Braking: the k in k_lo .. k_hi (0 .. K) whose end position, with b samples of the other
  //! valve after it, is nearest r (s y_H(k, b) grows with k), by bisection within the budget;
  //! `now` is k = 0 where the caller has it. Starts the shared open trajectory at x0.
  Outcome search_braked(const X& x0, int s, int b, T r, const Outcome* now = nullptr, int k_lo = 0, int k_hi = -1) noexcept {
    using std::abs;
    start_open(x0);
    Outcome lo = now ? *now : (k_lo > 0 ? candidate(s, k_lo, r, T(1), b) : run(x0, 0, s, 0, r, T(0), T(1), b));
    if (T(s) * lo.error >= T(0)) return lo;  // braking after k_lo already reaches the aim
    Outcome hi = candidate(s, k_hi > 0 ? k_hi : k_max_, r, T(1), b);
    if (T(s) * hi.error < T(0)) return hi;  // even the longest opening stops short
    while (hi.hold - lo.hold > 1 && budget_ >= n_) {
      const Outcome mid = candidate(s, (lo.hold + hi.hold) / 2, r, T(1), b);
      (T(s) * mid.error < T(0) ? lo : hi) = mid;
    }
    return abs(lo.error) <= abs(hi.error) ? lo : hi;
  }

  //! Braking: the brake's length in 0 .. b samples (from now, the move's valve s closing now)
  //! whose end position is nearest r (s y_H falls as the brake lengthens), by bisection; `full`
  //! is the brake of b samples.
  int brake_length(const X& x0, int s, int b, T r, const Outcome& full) noexcept {
    using std::abs;
    Outcome lo = run(x0, 0, s, 0, r, T(0), T(1), 0);  // no brake: the longest travel
    if (T(s) * lo.error <= T(0)) return 0;             // closing alone does not pass the aim
    Outcome hi = full;
    if (T(s) * hi.error >= T(0)) return b;             // even the longest brake passes it
    while (hi.brake - lo.brake > 1 && budget_ >= n_) {
      const Outcome mid = run(x0, 0, s, 0, r, T(0), T(1), (lo.brake + hi.brake) / 2);
      (T(s) * mid.error > T(0) ? lo : hi) = mid;
    }
    return abs(lo.error) <= abs(hi.error) ? lo.brake : hi.brake;
  }

  //! Sub-sample closing: where the best opening is one sample, whose end position lies beyond
  //! the aim while closing now stops short of it, that sample's mean opening is interpolated
  //! between the two and refined by one regula-falsi step (the open trajectory of s from x0 is
  //! the search's). Returns `best` otherwise, or where the budget is spent.
  Outcome last_sample(int s, const Outcome& closed, const Outcome& best, T r) noexcept {
    using std::abs;
    if (!p_.settings.sub_sample_closing || best.hold != 1 || budget_ < n_) return best;
    const T e0 = closed.error, e1 = best.error;
    if (!(T(s) * e0 < T(0) && T(s) * e1 > T(0))) return best;
    const T f = e0 / (e0 - e1);
    Outcome c = candidate(s, 1, r, f);
    if (budget_ >= n_ && T(s) * c.error != T(0)) {
      // regula falsi on the bracket of c and the side of zero it lacks
      const bool past = T(s) * c.error > T(0);
      const T fa = past ? T(0) : f, ea = past ? e0 : c.error, fb = past ? f : T(1), eb = past ? c.error : e1;
      const Outcome d = candidate(s, 1, r, fa + (fb - fa) * ea / (ea - eb));
      if (abs(d.error) < abs(c.error)) c = d;
    }
    // a sliver of a sample is no opening; nearly all of it is the whole sample
    if (c.last < T(kMinLast)) return closed;
    return c.last > T(1) - T(kMinLast) ? best : c;
  }
  static constexpr double kMinLast = 0.05;  //!< mean openings of a last sample below it are none

  //! The k in 1 .. K whose end position is nearest r (s y_H(k) grows with k), by bisection
  //! within the budget, then refined down the cost; `closed` is k = 0.
  //! Starts the shared open trajectory at x0.
  void start_open(const X& x0) noexcept {
    open_x_[0] = x0;
    open_cost_[0] = T(0);
    open_outside_[0] = 0;
    open_n_ = 0;
  }

  Outcome search(const X& x0, int s, const Outcome& closed, T r) noexcept {
    using std::abs;
    start_open(x0);
    const auto affordable = [&] { return budget_ >= n_; };
    Outcome lo = closed, hi = candidate(s, k_max_, r);
    Outcome best = hi;
    if (T(s) * hi.error < T(0)) return best;  // even the longest opening stops short
    while (hi.hold - lo.hold > 1 && affordable()) {
      const Outcome mid = candidate(s, (lo.hold + hi.hold) / 2, r);
      (T(s) * mid.error < T(0) ? lo : hi) = mid;
    }
    best = (lo.hold > 0 && abs(lo.error) <= abs(hi.error)) ? lo : hi;
    // then down the cost from there: a slightly longer opening may arrive sooner at a small end error
    for (int dir : {1, -1}) {
      for (int k = best.hold + dir; k >= 1 && k <= k_max_ && affordable(); k += dir) {
        const Outcome c = candidate(s, k, r);
        if (!(c.cost < best.cost)) break;
        best = c;
      }
    }
    return best;
  }

  Params p_;
  physics::FlowParams flow_{};         //!< the model's flows with the estimated flow capacities
  CommandLine supply_, exhaust_;       //!< the controller's copy of the valve delays
  int u_ = 0;                          //!< the last command
  T last_ = 1;                         //!< the last command's mean opening (< 1: the partial last sample)
  std::array<double, 2> landing_gain_{1.0, 1.0};  //!< learned landing: measured / predicted travel, supply and exhaust
  double move_start_ = 0.0;            //!< the low-passed measured position at the set point's change [m]
  double landing_predicted_ = 0.0;     //!< the model's end position when the step's move closed [m]
  int landing_valve_ = 0;              //!< the valve of that move
  bool learn_pending_ = false;         //!< the move has closed and not yet come to rest
  int plan_ = 0;                       //!< samples the open valve's plan still keeps it open
  int brake_plan_ = 0;                 //!< samples of the other valve the open valve's plan brakes with (0: none)
  int braking_ = 0;                    //!< samples of the brake still to command (the other valve is open)
  int brake_valve_ = 0;                //!< the valve of the move the brake ends
  static constexpr int kReplanWithin = 3;  //!< a plan this close to its end is searched anew
  bool moving_ = false;                //!< a command of the controller's still in flight
  double last_reference_ = -1.0;
  double hold_alpha_ = 1.0;            //!< T_s / (hold_filter + T_s)
  T filtered_error_ = 0;
  bool moved_ = false;                 //!< the step's move has been made (a valve opened and closed)
  bool opened_ = false;                //!< a valve has been opened for the present set point
  T offset_ = 0;                       //!< model end position minus the standing piston's, at rest [m]
  static constexpr std::size_t kRestWindow = 256;  //!< longest rest window in samples
  std::array<double, kRestWindow> rest_history_{};
  int rest_head_ = 0, rest_n_ = 50, resting_ = 0;
  double y_filtered_ = 0.0;
  bool have_y_ = false;
  int n_ = 1, k_max_ = 1, k_brake_ = 0, brake_after_ = 0, budget_ = 0;
  T arrive_tol_ = 0;  //!< the braking's arrival band [m]
  T h_ = 0, rt_ = 0, inv_mass_ = 0, coulomb_ = 0, z_rate_ = 0, p0_ = 0, ps_ = 0, viscous_ = 0, damping_ = 0;
  std::array<T, 4> theta_{};
  static constexpr int kLoadTable = 512;  //!< intervals of the load table over the stroke
  std::array<std::array<T, kLoadTable + 1>, physics::kMaxBasisFunctions> phi_table_{};
  std::array<T, kLoadTable + 1> force_table_{};
  T inv_dy_ = 0;
  bool have_table_ = false;
  std::array<T, kMaxSteps> base_supply_{}, base_exhaust_{};
  int n_base_supply_ = 0, n_base_exhaust_ = 0;
  std::array<X, kMaxSteps + 1> open_x_{};
  std::array<T, kMaxSteps + 1> open_cost_{};
  std::array<int, kMaxSteps + 1> open_outside_{};  //!< the open trajectory's last step outside the arrival band, + 1
  int open_n_ = 0;
  PredictiveDecisionInfo info_{};
};

using PredictiveController = BasicPredictiveController<double>;
using PredictiveControllerF = BasicPredictiveController<float>;

}  // namespace epclutch::control
