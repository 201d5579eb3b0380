// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Identification of any of the actuator's parameters from one or several logs: the load weights
//! theta, the friction, the damping, the valves' and the restriction's conductances, the
//! temperature, the supply pressure, the mass, the chamber volumes, the valves' delays and a
//! sensor offset, fitted
//! together by nonlinear least squares (Ceres, Levenberg-Marquardt within bounds) on the positions
//! the Appendix A model simulates over each log from its own start (A.24), the derivatives by
//! forward-mode differentiation (ceres::Jet) through every Euler step of the plant (a delay: the
//! delay-free command interpolated between the steps). With the
//! Jacobian's standard errors and correlations, and a diagnosis of the residuals against the
//! log's sensor noise: whether the model explains the log.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "epclutch/log.hpp"
#include "epclutch/plant/model.hpp"
#include "epclutch/plant/valves.hpp"

namespace epclutch::identification {

//! A parameter the fit can move: its scenario key, what it is, its unit.
struct FitKey {
  std::string_view key;   //!< "plant.coulomb_friction_n"; "plant.theta_1".. for the weights; "sensor.offset_m"
  std::string_view unit;
  std::string_view what;
};
//! Every key `fit_model` takes (the weights as plant.theta_1 .. plant.theta_3).
const std::vector<FitKey>& fit_keys();
//! The key's entry, or none.
std::optional<FitKey> fit_key(std::string_view key);

//! One fitted parameter: its key, where the fit starts and the box it stays in.
struct FitParameter {
  std::string key;
  double start = 0.0;
  double lower = 0.0, upper = 0.0;
};

//! The model's value of a key (theta_i the load's weight i; the offset 0). Throws
//! std::invalid_argument for a valve's key (the overload with the valves takes them).
double model_value(const plant::PlantParams& p, std::string_view key);
double model_value(const plant::PlantParams& p, const plant::ValveSetParams& v, std::string_view key);
//! Sets it.
void set_model_value(plant::PlantParams& p, std::string_view key, double value);
void set_model_value(plant::PlantParams& p, plant::ValveSetParams& v, std::string_view key, double value);
//! The default box of a key around the model's value: for a positive physical constant
//! [v / 4, 4 v] (friction and damping from 0), the weights +-10 times their scale, the offset
//! +-1 mm; a valve's delay [0, max(4 v, 10 ms)] (at most 0.1 s).
FitParameter default_parameter(const plant::PlantParams& p, std::string_view key);
FitParameter default_parameter(const plant::PlantParams& p, const plant::ValveSetParams& v, std::string_view key);

struct ModelFitSettings {
  std::vector<FitParameter> parameters;   //!< what is fitted (at most 8)
  double step = 1e-4;                     //!< Euler step [s]; divides every log's period
  int max_iterations = 60;
  double function_tolerance = 1e-7;
  double sensor_noise = 0.0;              //!< the logs' position-sensor noise std [m]; 0: estimated from the logs
  int threads = 1;                        //!< logs (and the Jacobian's columns) evaluated on threads
  //! After every accepted iterate: its number and cost; false stops the fit.
  std::function<bool(int iteration, double cost)> progress;
};

//! What the residuals say: their rms against the logs' sensor noise and their whiteness.
struct ResidualDiagnosis {
  double rms = 0.0;                 //!< of y_sim - (y_meas - offset) over every row [m]
  double noise = 0.0;               //!< the sensor noise std [m]
  bool noise_estimated = true;      //!< from the logs' second differences (else given)
  double ratio = 0.0;               //!< rms / noise (0 where the noise is 0)
  double lag1 = 0.0;                //!< autocorrelation of the residuals at lag 1
  int lags = 20;                    //!< of the Ljung-Box statistic
  double ljung_box = 0.0;           //!< Q = n (n + 2) sum_k r_k^2 / (n - k) over the lags
  double p_value = 1.0;             //!< of Q for white residuals (chi-square, `lags` degrees of freedom)
  bool explained = true;            //!< false: the rms is over 1.1 times the noise and the residuals are autocorrelated (p < 1e-3)
};

//! The sensor noise std of a position log: the median absolute second difference / 0.6745 /
//! sqrt(6), which the motion barely touches at a millisecond's sampling (for white noise the
//! second difference has variance 6 sigma^2; the median ignores the rare jolts of the motion).
double sensor_noise_of(const std::vector<double>& y);

//! The diagnosis of residuals `r` (the rows of every log, one after another; `starts` where each
//! log begins, so that the lags do not cross from one log to the next) against `noise` (> 0;
//! else only the autocorrelation is judged).
ResidualDiagnosis diagnose_residuals(const std::vector<double>& r, const std::vector<std::size_t>& starts, double noise, bool estimated);

struct FittedParameter {
  std::string key;
  double value = 0.0, start = 0.0, lower = 0.0, upper = 0.0;
  double std_error = 0.0;           //!< sqrt of the diagonal of sigma^2 (J^T J)^-1 (white residuals assumed)
  bool at_bound = false;            //!< ends within 1e-6 of the box's range on a bound
};

struct ModelFitResult {
  std::vector<FittedParameter> parameters;
  std::vector<std::vector<double>> correlation;  //!< of the estimates, from (J^T J)^-1
  double condition = 0.0;           //!< smallest over largest singular value of the column-normalised Jacobian
  int iterations = 0;
  double cost = 0.0;
  bool converged = false;
  bool stopped = false;
  std::string report;
  ResidualDiagnosis residuals;
  std::vector<std::vector<double>> y_sim, p_a_sim;  //!< per log, the fitted simulation
  std::vector<double> position_rms;                 //!< per log [m]
  double wall_time = 0.0;
};

//! Fits the parameters to the logs (each simulated from its own measured start, the parameters
//! shared). Throws std::invalid_argument for an unknown key, a start outside its box, a box that
//! is empty or more than 8 parameters.
ModelFitResult fit_model(const plant::PlantParams& model, const plant::ValveSetParams& valves, const std::vector<Log>& logs,
                         const ModelFitSettings& s);

//! A block bootstrap of a fit: the logs cut into blocks (a clutch sequence each), resampled with
//! replacement as weights on their residuals, refitted from the solution.
struct BootstrapSettings {
  int resamples = 50;
  double block_s = 2.5;       //!< the benchmark clutch sequence (CONTRACT.md) [s]
  std::uint64_t seed = 1;
  int threads = 2;            //!< resamples on threads (the same result with any number)
  int max_iterations = 10;    //!< of each refit, from the solution
};
struct BootstrapInterval {
  std::string key;
  double low = 0.0, high = 0.0;  //!< the 2.5 and 97.5 percentiles of the resamples
  double std = 0.0;              //!< their standard deviation
};
struct BootstrapResult {
  std::vector<BootstrapInterval> intervals;
  int resamples = 0, failed = 0, blocks = 0;
  std::string trusted;   //!< "jacobian" or "bootstrap": whose intervals to use
  std::string why;
  double wall_time = 0.0;
};
//! The bootstrap of `fit` (fit_model's result with settings `s` on `logs`).
BootstrapResult bootstrap(const plant::PlantParams& model, const plant::ValveSetParams& valves, const std::vector<Log>& logs,
                          const ModelFitSettings& s, const ModelFitResult& fit, const BootstrapSettings& b = {});

//! The profile of the cost in a fitted key: the key held at each of `points` values across its
//! Jacobian interval widened `span` times (value +- span 1.96 standard errors, within its box),
//! the other keys refitted from their neighbour's solution, walking out from the solution. Its
//! interval is where the cost has risen by chi-square(1, 0.95) / 2 times the residuals' variance
//! (the likelihood-ratio interval: no linearisation of the model).
struct ProfileSettings {
  std::vector<std::string> keys;  //!< one or two of the fit's keys
  int points = 11;                //!< odd: the solution in the middle
  double span = 1.5;
  int threads = 2;                //!< the walks (two a key) on threads
  int max_iterations = 15;        //!< of each refit
};
struct ProfilePoint {
  double value = 0.0;
  double cost = 0.0;              //!< the refitted cost at the held value (Ceres' 1/2 sum r^2, r in mm)
  bool ok = false;                //!< false: the refit failed (a model out of range there)
};
struct CostProfile {
  std::string key;
  std::vector<ProfilePoint> points;   //!< by value, the solution among them
  double value = 0.0;                 //!< the fit's
  double threshold = 0.0;             //!< the cost's rise at the interval's ends
  double low = 0.0, high = 0.0;       //!< the profile interval (the rise reached between two points, interpolated)
  bool low_open = false, high_open = false;  //!< the rise not reached within the points: the interval reaches at least there
  double jacobian_low = 0.0, jacobian_high = 0.0;  //!< value -+ 1.96 standard errors
  bool agrees = true;                 //!< both ends within 30 % of the Jacobian's half-widths (the cost quadratic over the interval)
  double wall_time = 0.0;
};
//! The profiles of `p.keys` for `fit` (fit_model's result with settings `s` on `logs`). Throws
//! std::invalid_argument for a key not fitted, fewer than 3 points or more than two keys.
std::vector<CostProfile> profile(const plant::PlantParams& model, const plant::ValveSetParams& valves, const std::vector<Log>& logs,
                                 const ModelFitSettings& s, const ModelFitResult& fit, const ProfileSettings& p);

//! A parameter not fitted that would explain part of what the fit leaves: the share of the
//! residuals' sum of squares one linearised step with it added would remove.
struct MissingParameter {
  std::string key;
  double share = 0.0;
};

//! The `candidates` not among `fitted_keys`, ranked by that share at the fitted model (`offset`
//! the fitted sensor offset): what to fit next when the residuals say the model misses something.
//! At most 8 keys in all are weighed (the candidates beyond are left out).
std::vector<MissingParameter> rank_missing(const plant::PlantParams& fitted, const plant::ValveSetParams& valves, const std::vector<Log>& logs,
                                           const std::vector<std::string>& fitted_keys, double offset, const std::vector<std::string>& candidates,
                                           double step = 1e-4);

}  // namespace epclutch::identification
