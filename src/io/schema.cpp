// SPDX-License-Identifier: Apache-2.0
// The scenario schema (schema.hpp): one line per key.
#include "requirements.hpp"
#include "schema.hpp"

#include "kinds/observer_blocks.hpp"

#include <charconv>
#include <memory>
#include <sstream>
#include <vector>

namespace epclutch::io::schema {
namespace {

using detail::kNonNegative;
using detail::kPositive;
using detail::Range;
constexpr double kInf = std::numeric_limits<double>::infinity();
const Range kAny{};
const Range kDuty{0.0, 1.0};
const Range kFlowParameter{-1.0, 1.0};

// one numeric key: its name, the member of S it sets, range, unit, meaning
#define EPCLUTCH_KEY(name, member, range, unit, doc) \
  NumberKey<S> { name, [](S& s) -> double& { return s.member; }, range, unit, doc }
// the same with its default taken from elsewhere
#define EPCLUTCH_KEY_FROM(name, member, range, unit, doc, from) \
  NumberKey<S> { name, [](S& s) -> double& { return s.member; }, range, unit, doc, from }

}  // namespace

std::span<const NumberKey<plant::PlantParams>> plant() {
  using S = plant::PlantParams;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("mass_kg", mass, kPositive, "kg", "piston mass M"),
      EPCLUTCH_KEY("area_a_m2", chamber.area_a, kPositive, "m^2", "piston area of chamber A"),
      EPCLUTCH_KEY("area_b_m2", chamber.area_b, kPositive, "m^2", "piston area of chamber B (< A_A)"),
      EPCLUTCH_KEY("area_rod_m2", chamber.area_rod, kPositive, "m^2", "rod area A_0 = A_A - A_B (3.2)"),
      EPCLUTCH_KEY("volume_a0_m3", chamber.volume_a0, kPositive, "m^3", "dead volume of chamber A"),
      EPCLUTCH_KEY("volume_b0_m3", chamber.volume_b0, kPositive, "m^3", "volume of chamber B at y = 0 (> A_B stroke)"),
      EPCLUTCH_KEY("ambient_pressure_pa", chamber.ambient_pressure, kPositive, "Pa", "P_0"),
      EPCLUTCH_KEY("supply_pressure_pa", flow.supply_pressure, kPositive, "Pa", "P_S (> P_0)"),
      EPCLUTCH_KEY("temperature_k", chamber.temperature, kPositive, "K", "T_0 (isothermal chambers)"),
      EPCLUTCH_KEY("gas_constant", chamber.gas_constant, kPositive, "J/(kg K)", "R of air"),
      EPCLUTCH_KEY("density_kg_m3", flow.density, kPositive, "kg/m^3", "rho_0 of the orifice flow (3.18)"),
      EPCLUTCH_KEY("viscous_damping", friction.viscous, kNonNegative, "N s/m", "D"),
      EPCLUTCH_KEY("coulomb_friction_n", friction.coulomb, kPositive, "N", "F of LuGre"),
      EPCLUTCH_KEY("asperity_stiffness", friction.stiffness, kPositive, "N/m", "K_z of LuGre"),
      EPCLUTCH_KEY("deflection_damping", friction.deflection_damping, kNonNegative, "N s/m", "D_z of LuGre"),
      EPCLUTCH_KEY("conductance_supply", flow.conductance_supply, kNonNegative, "m^4 s/kg", "C of the supply valve"),
      EPCLUTCH_KEY("conductance_exhaust", flow.conductance_exhaust, kNonNegative, "m^4 s/kg", "C of the exhaust valve"),
      EPCLUTCH_KEY("conductance_restriction", flow.conductance_restriction, kPositive, "m^4 s/kg", "C of the restriction of chamber B (3.21)"),
      EPCLUTCH_KEY("flow_parameter_supply", flow.b_supply, kFlowParameter, "-", "B of the supply valve"),
      EPCLUTCH_KEY("flow_parameter_exhaust", flow.b_exhaust, kFlowParameter, "-", "B of the exhaust valve"),
      EPCLUTCH_KEY("flow_parameter_in", flow.b_in, kFlowParameter, "-", "B of the restriction, inflow"),
      EPCLUTCH_KEY("flow_parameter_out", flow.b_out, kFlowParameter, "-", "B of the restriction, outflow"),
      EPCLUTCH_KEY("critical_pressure_ratio", flow.critical_ratio, (Range{0.0, 1.0, true, true}), "-", "b of the pressure-ratio function (3.17)"),
      EPCLUTCH_KEY("duty_start_supply", flow.duty_start_supply, kDuty, "-", "R_0 of the supply valve (3.19)"),
      EPCLUTCH_KEY("duty_full_supply", flow.duty_full_supply, kDuty, "-", "R_1 of the supply valve (> R_0)"),
      EPCLUTCH_KEY("duty_start_exhaust", flow.duty_start_exhaust, kDuty, "-", "R_0 of the exhaust valve (3.20)"),
      EPCLUTCH_KEY("duty_full_exhaust", flow.duty_full_exhaust, kDuty, "-", "R_1 of the exhaust valve (> R_0)"),
      EPCLUTCH_KEY("stroke_m", stroke, (Range{0.0, 1.0, true, false}), "m", "end stop (the other is y = 0)"),
      EPCLUTCH_KEY("initial_position_m", initial_position, kNonNegative, "m", "y(0), within the stroke"),
  };
  return keys;
}

std::span<const NumberKey<plant::IntegratorSettings>> integrator() {
  using S = plant::IntegratorSettings;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("step_s", step, (Range{0.0, 1e-3, true, false}), "s", "plant step; divides the sample period"),
      EPCLUTCH_KEY("dopri5_rel_tol", dopri5.rel_tol, (Range{0.0, 1e-2, true, false}), "-", "relative tolerance of dopri5"),
      EPCLUTCH_KEY("dopri5_abs_tol", dopri5.abs_tol, (Range{0.0, 1e-2, true, false}), "-", "absolute tolerance of dopri5 (scaled per state)"),
  };
  return keys;
}

std::span<const NumberKey<plant::ValveSetParams>> valves() {
  using S = plant::ValveSetParams;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("supply_delay_s", supply_delay, (Range{0.0, 0.1}), "s", "transport delay of the supply valve (6.1.1)"),
      EPCLUTCH_KEY("exhaust_delay_s", exhaust_delay, (Range{0.0, 0.1}), "s", "transport delay of the exhaust valve"),
      EPCLUTCH_KEY("min_open_interval_s", min_open_interval, (Range{0.0, 1.0}), "s", "least time between two openings of a valve (2.2.2; 0 = off)"),
  };
  return keys;
}

std::span<const NumberKey<plant::SensorParams>> sensors() {
  using S = plant::SensorParams;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("sample_period_s", sample_period, (Range{0.0, 0.1, true, false}), "s", "sampling of sensors and controller (2.2)"),
      EPCLUTCH_KEY("position_noise_mean_m", position_noise_mean, (Range{-1e-3, 1e-3}), "m", "mean of the position noise (2.2.4)"),
      EPCLUTCH_KEY("position_noise_std_m", position_noise_std, (Range{0.0, 1e-3}), "m", "std of the position noise"),
      EPCLUTCH_KEY("position_noise_correlation_s", position_noise_correlation, (Range{0.0, 10.0}), "s", "correlation time of coloured noise (0 = white)"),
      EPCLUTCH_KEY("pressure_noise_std_pa", pressure_noise_std, (Range{0.0, 1e5}), "Pa", "std of the pressure sensor's noise"),
  };
  return keys;
}

std::span<const NumberKey<control::LocalGains>> local_gains() {
  using S = control::LocalGains;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("k", k, kPositive, "1/s", "virtual-control gain of the local controller (4.8)"),
      EPCLUTCH_KEY("alpha1", alpha1, kPositive, "-", "alpha_1 of U_1 (4.9)"),
      EPCLUTCH_KEY("beta1", beta1, kPositive, "-", "beta_1 of U_2 (4.12)"),
      EPCLUTCH_KEY("lambda1", lambda1, kPositive, "-", "lambda_1 of V_1 (4.16)"),
      EPCLUTCH_KEY("b", b, kPositive, "1/s", "b of (4.18), the attraction analysis only"),
  };
  return keys;
}

std::span<const NumberKey<control::GlobalGains>> global_gains() {
  using S = control::GlobalGains;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("alpha2", alpha2, kPositive, "-", "alpha_2 of V_2 (4.28)"),
      EPCLUTCH_KEY("lambda2", lambda2, kPositive, "-", "lambda_2 of V_2 (4.28)"),
  };
  return keys;
}

std::span<const NumberKey<control::ControlModelParams>> control_model() {
  using S = control::ControlModelParams;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("viscous_damping", viscous, kNonNegative, "N s/m", "D of the control model (replaced by D_hat with an adaptive observer)"),
      EPCLUTCH_KEY("conductance", conductance, kPositive, "m^4 s/kg", "C of U_max = rho_0 C P_S (4.1.1)"),
  };
  return keys;
}

std::span<const NumberKey<control::PdPwmParams>> pd_pwm() {
  using S = control::PdPwmParams;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("kp", kp, kNonNegative, "1/m", "proportional gain (full opening at 1/kp error)"),
      EPCLUTCH_KEY("kd", kd, kNonNegative, "s/m", "derivative gain, on the measurement"),
      EPCLUTCH_KEY("derivative_tau_s", derivative_tau, kNonNegative, "s", "low-pass time constant of the derivative"),
      EPCLUTCH_KEY_FROM("duty_start", duty_start, (Range{0.0, 1.0, false, true}), "-", "R_0 the duty map starts at", "the plant's duty_start_supply"),
      EPCLUTCH_KEY_FROM("duty_full", duty_full, (Range{0.0, 1.0, true, false}), "-", "R_1 of full opening (> duty_start)", "the plant's duty_full_supply"),
  };
  return keys;
}

std::span<const NumberKey<physics::ExponentialLoadParams>> exponential_load() {
  using E = physics::ExponentialLoadParams;
  static const NumberKey<E> keys[] = {
      {"load_exp_k_n", [](E& e) -> double& { return e.k; }, Range{}, "N", "K_l of the exponential load (4.2)"},
      {"load_exp_l_per_m", [](E& e) -> double& { return e.l; }, kPositive, "1/m", "L_l of the exponential load (4.2)"},
      {"load_exp_m_n_per_m", [](E& e) -> double& { return e.m; }, Range{}, "N/m", "M_l of the exponential load (4.2)"},
  };
  return keys;
}

std::span<const PairKey<sim::MetricsSettings>> metrics_pairs() {
  using S = sim::MetricsSettings;
  static const PairKey<S> keys[] = {
      {"engage_zone_m", [](S& m) -> double& { return m.engage_zone_low; }, [](S& m) -> double& { return m.engage_zone_high; }, false,
       kNonNegative, "m", "the engagement zone of 2.2.1"},
  };
  return keys;
}

std::span<const NumberKey<double>> deadband() {
  using S = double;
  static const NumberKey<S> keys[] = {
      NumberKey<S>{"deadband_m", [](S& d) -> double& { return d; }, Range{0.0, 5e-3}, "m", "valves closed while |ref - y| is below it (4.5.3)",
                   "the controller preset (4e-4); pd-pwm: 2e-4"},
  };
  return keys;
}

std::span<const NumberKey<control::PredictiveSettings>> predictive() {
  using S = control::PredictiveSettings;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("horizon_s", horizon, (Range{0.0, 0.5, true, false}), "s", "prediction horizon (at most 256 prediction steps)"),
      EPCLUTCH_KEY("max_hold_s", max_hold, (Range{0.0, 0.5, true, false}), "s", "longest valve opening considered (< horizon_s)"),
      EPCLUTCH_KEY("prediction_step_s", step, (Range{0.0, 0.01, true, false}), "s", "step of the prediction model"),
      EPCLUTCH_KEY("band_m", band, (Range{0.0, 5e-3}), "m", "no valve opens while the predicted end position is this close to the set point"),
      EPCLUTCH_KEY("opening_price_m_s", opening_price, kNonNegative, "m s", "price of one valve opening in the cost int |y - r| dt"),
      EPCLUTCH_KEY("terminal_weight_s", terminal_weight, kNonNegative, "s", "the end error counts as if it lasted this long after the horizon"),
      EPCLUTCH_KEY("hold_filter_s", hold_filter, (Range{0.0, 1.0}), "s", "time constant of the low-pass of the predicted end error while the valves rest (0 = none)"),
      EPCLUTCH_KEY("rest_window_s", rest_window, (Range{0.0, 0.25, true, false}), "s", "once the valves rest and the low-passed measured position stands still this long, its error decides (at most 255 samples)"),
      EPCLUTCH_KEY("budget_steps", budget, (Range{1.0, 1e6}), "-", "most model steps of one decision (at least horizon_s / prediction_step_s)"),
      EPCLUTCH_KEY("landing_rate", landing_rate, (Range{0.0, 1.0}), "-", "learned landing, the rate at which a long move's measured over predicted travel corrects the next long move the same way (0 = off)"),
      EPCLUTCH_KEY("landing_min_travel_m", landing_min_travel, (Range{0.0, 0.1, true, true}), "m", "learned landing, the shortest move that learns and is corrected"),
      EPCLUTCH_KEY("landing_lead_m", landing_lead, (Range{0.0, 1e-3}), "m", "learned landing, a long move aims this far past the set point (into the tolerance band: it enters the band sooner)"),
      EPCLUTCH_KEY("max_brake_s", max_brake, (Range{0.0, 0.05}), "s", "braking, the longest pulse of the other valve after a step's long move, a candidate the law may choose (0 = no braking)"),
      EPCLUTCH_KEY("brake_min_travel_m", brake_min_travel, (Range{0.0, 0.1, true, true}), "m", "braking, the shortest step's move that may brake"),
      EPCLUTCH_KEY("brake_band_m", brake_band, (Range{0.0, 5e-3, true, false}), "m", "braking is taken where the prediction settles into this band around the aim (enters it and stays) sooner than without"),
      EPCLUTCH_KEY("brake_after_s", brake_after, (Range{0.0, 0.5}), "s", "... and only where without it the move would settle into that band later than this (0 = wherever braking settles sooner)"),
  };
  return keys;
}

std::span<const NumberKey<plant::ValveSetParams>> predictive_valves() {
  using S = plant::ValveSetParams;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY_FROM("supply_delay_s", supply_delay, (Range{0.0, 0.1}), "s", "the supply delay the prediction assumes", "the observer's, else [valves]"),
      EPCLUTCH_KEY_FROM("exhaust_delay_s", exhaust_delay, (Range{0.0, 0.1}), "s", "the exhaust delay the prediction assumes", "the observer's, else [valves]"),
  };
  return keys;
}

// the [observer] table's blocks (kinds/observer_blocks.hpp)
std::span<const NumberKey<double>> ModelBlock::d0() {
  using S = double;
  static const NumberKey<S> keys[] = {
      NumberKey<S>{"d0", [](S& s) -> double& { return s; }, kNonNegative, "N s/m", "initial D_hat (reduced-order: the fixed D)", "the model's D"},
  };
  return keys;
}

std::span<const NumberKey<estimation::ObserverModel>> ModelBlock::timing() {
  // the observer-design model's timing and its copy of the valve delays
  using S = estimation::ObserverModel;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("step_s", step, (Range{0.0, 1e-3, true, false}), "s", "Euler step of the observer; divides the sample period"),
      EPCLUTCH_KEY_FROM("supply_delay_s", valves.supply_delay, (Range{0.0, 0.1}), "s", "the observer's copy of the supply delay", "[valves]"),
      EPCLUTCH_KEY_FROM("exhaust_delay_s", valves.exhaust_delay, (Range{0.0, 0.1}), "s", "the observer's copy of the exhaust delay", "[valves]"),
      EPCLUTCH_KEY("reject_margin_m", y_reject, kPositive, "m", "a reading further outside [0, stroke] is rejected"),
  };
  return keys;
}

std::span<const NumberKey<estimation::ObserverModel>> InjectionBlock::numbers() {
  // the injection gains of (5.6)
  using S = estimation::ObserverModel;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("l_v", l_v, kNonNegative, "N s/m", "velocity injection (5.6a)"),
      EPCLUTCH_KEY("l_m", l_m, kNonNegative, "kg m", "mass injection (5.6d)"),
  };
  return keys;
}

std::span<const NumberKey<double>> PositionFilterBlock::numbers() {
  // the position filter of (5.23a)
  using S = double;
  static const std::string deflt = "`" + toml_number(estimation::FullOrderObserverParams{}.l_y) + "`";
  static const NumberKey<S> keys[] = {
      NumberKey<S>{"l_y", [](S& s) -> double& { return s; }, kNonNegative, "1/s", "position filter gain (5.23a), full-order and full-order-filtered", deflt},
  };
  return keys;
}

std::span<const NumberKey<estimation::LoadAdaptation>> AdaptationBlock::numbers() {
  // the load adaptation (5.14), (5.17)
  using S = estimation::LoadAdaptation;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("gamma", gamma, kNonNegative, "-", "Gamma = gamma I of (5.14)"),
      EPCLUTCH_KEY("gamma_boost", gamma_boost, kPositive, "-", "Gamma times this inside boost_zone_m (6.1.1)"),
      EPCLUTCH_KEY("gamma_d", gamma_d, kNonNegative, "-", "gamma_D of (5.17)"),
  };
  return keys;
}

std::span<const NumberKey<estimation::FreezeRule>> FreezeBlock::numbers() {
  // the freeze rule (5.3.3)
  using S = estimation::FreezeRule;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("freeze_threshold_m", threshold, (Range{0.0, 0.01}), "m", "adaptation only after the position moved this far over freeze_window_s (5.3.3)"),
      EPCLUTCH_KEY("freeze_window_s", window, (Range{0.0, 0.25, true, false}), "s", "window of the freeze rule (at most 255 samples)"),
  };
  return keys;
}

std::span<const NumberKey<double>> GradientBlock::f0() {
  using S = double;
  static const NumberKey<S> keys[] = {
      NumberKey<S>{"f0", [](S& s) -> double& { return s; }, kPositive, "N", "initial F_hat (gradient)", "the model's F"},
  };
  return keys;
}

std::span<const NumberKey<estimation::GradientGains>> GradientBlock::numbers() {
  // the gradient method (Figure 5.7)
  using S = estimation::GradientGains;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("t_d_s", t_d, (Range{0.0, 1.0, true, false}), "s", "filter time constant of the gradient method (Figure 5.7)"),
      EPCLUTCH_KEY("lambda_theta", lambda_theta, kNonNegative, "-", "lambda_1 of (5.20)"),
      EPCLUTCH_KEY("lambda_d", lambda_d, kNonNegative, "-", "lambda_2 of (5.21)"),
      EPCLUTCH_KEY("lambda_f", lambda_f, kNonNegative, "-", "lambda_3 of (5.22)"),
  };
  return keys;
}

std::span<const NumberKey<estimation::NoiseRobustAdaptation>> RobustBlock::numbers() {
  // the noise-robust adaptation (full-order-filtered)
  using S = estimation::NoiseRobustAdaptation;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("dead_zone_m", dead_zone, (Range{0.0, 0.01}), "m", "no adaptation while |y - y_hat| is below it"),
      EPCLUTCH_KEY("stop_band_m", stop_band, (Range{0.0, 0.01}), "m", "within this of an end stop the position error drives neither the mass injection nor the adaptation"),
      EPCLUTCH_KEY("leakage_per_s", leakage, (Range{0.0, 1e3}), "1/s", "leakage of theta_hat and D_hat towards theta0, d0"),
  };
  return keys;
}

std::span<const NumberKey<estimation::KalmanNoise>> KalmanBlock::numbers() {
  // the noise the Kalman filters assume
  using S = estimation::KalmanNoise;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("measurement_std_m", measurement_std, (Range{0.0, 0.01, true, false}), "m", "std of the position noise (2.2.4: variance 9.72e-3 mm^2)"),
      EPCLUTCH_KEY("measurement_bias_m", measurement_bias, (Range{-1e-3, 1e-3}), "m", "mean of the position noise, subtracted (2.2.4)"),
      EPCLUTCH_KEY("process_position_std_m", position_std, kNonNegative, "m", "unmodelled change of the position per sample"),
      EPCLUTCH_KEY("process_force_std_n", force_std, kNonNegative, "N", "unmodelled force on the piston, std per sample"),
      EPCLUTCH_KEY("process_flow_std_kg_s", flow_std, kNonNegative, "kg/s", "unmodelled mass flow into each chamber (a leak), std per sample"),
      EPCLUTCH_KEY("process_flow_relative_std", flow_relative_std, kNonNegative, "-", "error of the modelled flow into each chamber, relative, std per sample"),
      EPCLUTCH_KEY("process_deflection_std", deflection_std, kNonNegative, "-", "unmodelled change of the friction state z per sample, while the freeze rule says the position moves"),
      EPCLUTCH_KEY("process_theta_std_per_sqrt_s", theta_rate_std, kNonNegative, "1/sqrt(s)", "random walk of each theta_i while the freeze rule lets it adapt"),
      EPCLUTCH_KEY("process_d_std_per_sqrt_s", d_rate_std, kNonNegative, "N s/m/sqrt(s)", "random walk of D while the freeze rule lets it adapt"),
      EPCLUTCH_KEY("theta0_std", theta0_std, kPositive, "-", "initial std of each theta_i, and the most it grows to"),
      EPCLUTCH_KEY("d0_std", d0_std, kPositive, "N s/m", "initial std of D_hat, and the most it grows to"),
      EPCLUTCH_KEY("innovation_gate", innovation_gate, (Range{0.0, 1e3}), "std", "a reading this many predicted stds off is an outlier, taken with its variance inflated onto the gate (0: none); 10 in a row re-initialise y and v from the readings"),
      EPCLUTCH_KEY("adaptive_noise_max", adaptive_noise_max, (Range{1.0, 1e4}), "-", "most inflation of the process noise of v, m_A, m_B while the mean normalised innovation squared is above 2 (1: off)"),
      EPCLUTCH_KEY("nis_window_s", nis_window, (Range{1e-3, 10.0}), "s", "averaging window of the normalised innovation squared"),
      EPCLUTCH_KEY("flow_scale0_std", flow_scale0_std, (Range{0.0, 1.0}), "-", "initial std (and cap) of each valve's flow-capacity scale c_s, c_e (0: not estimated)"),
      EPCLUTCH_KEY("process_flow_scale_std_per_sqrt_s", flow_scale_rate_std, kNonNegative, "1/sqrt(s)", "random walk of each flow scale while its valve is open"),
      EPCLUTCH_KEY("flow_scale_min", flow_scale_min, (Range{0.05, 1.0}), "-", "lower bound of each flow scale"),
      EPCLUTCH_KEY("flow_scale_max", flow_scale_max, (Range{1.0, 20.0}), "-", "upper bound of each flow scale"),
  };
  return keys;
}

std::span<const NumberKey<sim::MetricsSettings>> metrics() {
  using S = sim::MetricsSettings;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("tolerance_engage_m", tolerance_engage, kPositive, "m", "position tolerance inside the engagement zone (2.2.1)"),
      EPCLUTCH_KEY("tolerance_other_m", tolerance_other, kPositive, "m", "position tolerance elsewhere"),
  };
  return keys;
}

std::span<const NumberKey<sim::FaultSettings>> faults() {
  using S = sim::FaultSettings;
  static const NumberKey<S> keys[] = {
      EPCLUTCH_KEY("start_s", start, kNonNegative, "s", "when the fault begins"),
      EPCLUTCH_KEY("drift_m_per_s", drift_rate, (Range{-1.0, 1.0}), "m/s", "sensor = drift: its rate"),
      EPCLUTCH_KEY("spike_m", spike, (Range{-0.025, 0.025}), "m", "sensor = spike: its height"),
      EPCLUTCH_KEY("spike_period_s", spike_period, (Range{0.0, 100.0, true, false}), "s", "sensor = spike: every this long"),
      EPCLUTCH_KEY("supply_pressure_pa", supply_pressure, (Range{0.0, 2e6}), "Pa", "P_S from start_s on (0: unchanged; else above P_0)"),
      EPCLUTCH_KEY("noise_factor", noise_factor, (Range{1.0, 100.0}), "-", "position noise std times this from start_s on"),
  };
  return keys;
}

#undef EPCLUTCH_KEY
#undef EPCLUTCH_KEY_FROM

std::string toml_number(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

namespace {

template <std::size_t N>
std::string choices(const std::array<std::string_view, N>& names) {
  std::string s;
  for (auto n : names) s += (s.empty() ? "`" : ", `") + std::string(n) + "`";
  return s;
}

//! The keys that are not plain numbers, per table.
struct Table {
  std::string_view name;
  std::vector<OtherKey> others;
};
const std::vector<Table>& tables() {
  static const std::vector<Table> t = {
      {"plant",
       {{"preset", "name", "required: the parameter set"},
        {"load_basis", "name", "the load model; its defaults come with it"},
        {"load_knots_m", "array of numbers", "knots of a spline basis (3.25), (A.14)"},
        {"theta", "array of numbers", "the load weights, one per basis function"},
        {"load_table", "[[y_m, f_n], ...]", "a measured release-force table, fitted to the basis (theta >= 0); replaces theta"},
        {"load_table_file", "file", "the same as a CSV y_m,f_n (a units row allowed), relative to the scenario"},
        {"integrator", "name", "the plant's integration method"}}},
      {"valves", {{"preset", "name", "a valve set (Tables 2.1/2.2); without one the delays of 6.1.1"}}},
      {"sensors",
       {{"pressure", "true or false", "a chamber-A pressure sensor is present"},
        {"velocity_filter_pole_rad_s", "number", "pole a of the velocity filter of 4.1.1 [rad/s], > 0"}}},
      {"reference",
       {{"kind", "name", "the set-point profile"},
        {"repeat", "integer", "cycles"},
        {"steps", "[[t_s, ref_m], ...]", "kind = steps: the steps of one cycle"},
        {"length_s", "number", "kind = steps or csv: the length of one cycle [s]"},
        {"file", "file", "kind = csv: t_s,ref_m"}}},
      {"metrics", {}},
      {"requirements", {}},
      {"faults",
       {{"sensor", "name", "the sensor fault"},
        {"valve", "name", "the valve fault"},
        {"safe_action", "name", "what the loop does once a fault is latched"}}},
      {"simulation",
       {{"duration_s", "number", "simulated time [s] (default: the reference's or the commands' length)"},
        {"seed", "integer >= 0", "the noise seed: every sensor draws its own stream of it"}}},
  };
  return t;
}

template <class S>
void numbers_markdown(std::ostringstream& o, std::span<const NumberKey<S>> keys, std::string_view preset = {}) {
  for (const auto& row : rows(keys, preset)) o << "| `" << row.key << "` | " << row.type << " | " << row.deflt << " | " << row.doc << " |\n";
}

}  // namespace

std::string markdown() {
  std::ostringstream o;
  o << "Choices: plant presets " << choices(kPlantPresets) << "; valve presets " << choices(kValvePresets)
    << "; controller presets " << choices(kControllerPresets) << "; load bases " << choices(kLoadBases) << "; integrators "
    << choices(kIntegrators) << "; controller kinds " << choices(kind_names<control::ControllerParams>()) << "; observer kinds "
    << choices(kind_names<estimation::EstimatorParams>()) << "; reference kinds " << choices(kReferenceKinds) << "; sensor faults "
    << choices(kSensorFaults) << "; valve faults " << choices(kValveFaults) << "; safe actions " << choices(kSafeActions) << ".\n";
  for (const auto& t : tables()) {
    o << "\n### [" << t.name << "]\n\n| key | type, range | default | meaning |\n|---|---|---|---|\n";
    for (const auto& k : t.others) o << "| `" << k.key << "` | " << k.type << " | - | " << k.doc << " |\n";
    if (t.name == "plant") {
      numbers_markdown(o, exponential_load(), "the plant preset (load_basis = \"exponential\")");
      numbers_markdown(o, plant(), "the plant preset");
      numbers_markdown(o, integrator());
    }
    if (t.name == "valves") numbers_markdown(o, valves());  // without a valve preset
    if (t.name == "sensors") {
      numbers_markdown(o, sensors());
      kind_tables_markdown(o);  // [observer] and [controller] follow [sensors]
    }
    if (t.name == "metrics") {
      for (const auto& row : rows(metrics_pairs())) o << "| `" << row.key << "` | " << row.type << " | " << row.deflt << " | " << row.doc << " |\n";
      numbers_markdown(o, metrics());
    }
    if (t.name == "requirements") {
      for (const auto& row : requirement_rows()) o << "| `" << row.key << "` | " << row.type << " | " << row.deflt << " | " << row.doc << " |\n";
    }
    if (t.name == "faults") numbers_markdown(o, faults());
  }
  return o.str();
}

bool describes(std::string_view table, std::string_view key) {
  for (const auto& t : tables()) {
    if (t.name != table) continue;
    for (const auto& k : t.others) {
      if (k.key == key) return true;
    }
  }
  auto in = [&](auto keys) {
    for (const auto& k : keys) {
      if (k.key == key) return true;
    }
    return false;
  };
  if (table == "plant") return in(plant()) || in(integrator()) || in(exponential_load());
  if (table == "valves") return in(valves());
  if (table == "sensors") return in(sensors());
  if (table == "observer" || table == "controller") return !kinds_of(table, key).empty() || key == "kind";
  if (table == "metrics") return in(metrics()) || in(metrics_pairs());
  if (table == "faults") return in(faults());
  if (table == "requirements") return in(requirement_numbers()) || in(requirement_flags()) || key == "reach_time_by_step";
  return false;
}

}  // namespace epclutch::io::schema

namespace epclutch::io {
std::string scenario_keys_markdown() { return schema::markdown(); }
std::string scenario_kind_keys_markdown(const std::string& kind) {
  const auto dot = kind.find('.');
  const std::string table = kind.substr(0, dot), name = dot == std::string::npos ? "" : kind.substr(dot + 1);
  const bool known = table == "observer"     ? kind_by_name<estimation::EstimatorParams>(name).has_value()
                     : table == "controller" ? kind_by_name<control::ControllerParams>(name).has_value()
                                             : false;
  if (!known) {
    std::string choices;
    for (auto n : kind_names<estimation::EstimatorParams>()) choices += (choices.empty() ? "observer." : ", observer.") + std::string(n);
    for (auto n : kind_names<control::ControllerParams>()) choices += ", controller." + std::string(n);
    throw InputError("keys", 0, 0, kind, "not a kind; one of " + choices);
  }
  std::ostringstream o;
  schema::kind_tables_markdown(o, kind);
  return o.str();
}
bool scenario_key_described(std::string_view table, std::string_view key) { return schema::describes(table, key); }
}  // namespace epclutch::io
