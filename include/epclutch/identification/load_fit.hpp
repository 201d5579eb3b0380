// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Off-line estimation of the clutch load characteristic (Appendix A, Section 3.1): the weights
//! theta of a spline basis fitted by nonlinear least squares (Ceres) to a log, on positions
//! simulated by the Appendix A model (ballistic, or partitioned ballistic re-initialised from
//! the measured position at the start of each of N partitions, (A.24) for the first), in two
//! stages (coarse, then fine), with parameter bounds; the pressure estimate (A.26) from the fit.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "epclutch/plant/model.hpp"
#include "epclutch/plant/valves.hpp"
#include "epclutch/log.hpp"

namespace epclutch::identification {

enum class Method { Ballistic, Partitioned };

struct FitSettings {
  Method method = Method::Ballistic;
  int partitions = 1;                   //!< N of the partitioned method
  std::array<double, 4> theta0{};       //!< start [-]
  std::array<double, 4> lower{}, upper{};  //!< bounds of each theta_i
  double step = 1e-4;                   //!< Euler step of the simulation inside the fit [s]
  double pressure_weight = 0.0;         //!< > 0 adds (p_A,sim - p_A,meas) * weight to the residuals [m/Pa]
  bool two_stage = true;                //!< the coarse (equation-error) stage before the fine one
  //! Also fit a constant position-sensor offset b (y_meas = y + b, |b| <= 1 mm), which the
  //! thesis does not: a sensor offset otherwise biases the weights (docs/thesis-comparison.md).
  bool fit_offset = false;
  int max_iterations = 50;              //!< per stage
  //! Ceres' relative cost change to stop. At the noise floor a one-sigma change of the weights
  //! changes the cost by sigma^2 / 2 against a cost of rows sigma^2 / 2, i.e. by 1/rows
  //! relative (7e-6 for 150 s at 1 ms): 1e-6 stops within a fraction of a sigma.
  double function_tolerance = 1e-6;
  //! Called at the start and after every accepted iterate of the solver (the fine stage) with the
  //! iteration number and the cost (a progress display); false stops the fit (FitResult::stopped).
  //! Empty: none.
  std::function<bool(int iterations, double cost)> progress;
};

struct FitResult {
  std::array<double, 4> theta{};
  int n = 0;                            //!< basis size
  int iterations = 0;                   //!< both stages
  double cost = 0.0;                    //!< final Ceres cost (1/2 sum of squared residuals)
  double position_error = 0.0;          //!< sum of squared position errors [m^2] (Appendix A Table 2)
  double position_rms = 0.0;            //!< [m]
  double pressure_error = -1.0;         //!< sum of squared errors of the simulated p_A against the log [Pa^2] (Table 2); < 0 without p_a_pa
  double pressure_rms = -1.0;           //!< [Pa]
  double pressure_error_a26 = -1.0;     //!< the same for the static estimate (A.26) [Pa^2]
  double pressure_rms_a26 = -1.0;       //!< [Pa]
  double offset = 0.0;                  //!< fitted sensor offset b [m] (0 unless fit_offset)
  double offset_std = 0.0;              //!< its standard error [m]
  std::array<double, 4> theta_std{};    //!< standard errors of theta from sigma^2 (J^T J)^-1 (white noise assumed)
  std::array<double, 4> theta_coarse{}; //!< the equation-error estimate of the coarse stage (0 without it)
  std::array<double, 4> theta_start{};  //!< where the fine stage started
  std::string start;                    //!< "equation-error" or "theta0": which start simulated the log better
  double regressor_condition = 0.0;     //!< condition of the coarse stage's column-scaled regressor
  double condition = 0.0;               //!< smallest over largest singular value of the column-normalised position Jacobian
  bool converged = false;
  bool stopped = false;                 //!< the progress callback stopped the fit
  std::string report;                   //!< Ceres' brief report of the last stage
  double wall_time = 0.0;               //!< [s]
  std::vector<double> y_sim, p_a_sim, p_a_est;  //!< the fitted simulation and (A.26), per log row
};

//! Why a log cannot be fitted, or "" when it can: too short, no motion, no valve activity.
std::string check_log(const Log& log, const plant::PlantParams& model);

//! The default start and bounds for a basis: the Appendix A Table 1 ballistic weights or
//! thesis-ch3's [4, 5]; bounds of +-10 times the start's scale.
FitSettings default_settings(const physics::LoadBasis& basis);

//! Fits the load weights of model.load.basis: the coarse stage (equation_error_estimate, or
//! theta0 where that simulates the log better), then Levenberg-Marquardt on the simulated
//! positions within the bounds. Throws std::invalid_argument when the log does not excite a
//! weight (rank-deficient regressor), naming it. `converged` is false when Ceres stopped without
//! convergence or the Jacobian at the end has a flat direction.
FitResult fit_load(const plant::PlantParams& model, const plant::ValveSetParams& valves, const Log& log,
                   const FitSettings& s);

//! The simulated positions and pressures of the model with weights theta over the log
//! (ballistic, or partitioned into `partitions`), the same simulation the fit uses.
//! `offset` is a sensor offset b to take off the measured positions (start, re-initialisations).
void simulate_log(const plant::PlantParams& model, const plant::ValveSetParams& valves, const Log& log, double step,
                  int partitions, const double* theta, std::vector<double>& y, std::vector<double>& p_a, double offset = 0.0);

//! The coarse stage alone: theta by linear least squares on the force balance (6.1b), with the
//! pressures and friction integrated along the measured motion (no start needed). `condition`
//! receives the condition of the column-scaled regressor. Throws std::invalid_argument when the
//! log does not excite a weight.
std::array<double, 4> equation_error_estimate(const plant::PlantParams& model, const plant::ValveSetParams& valves,
                                              const Log& log, double step = 1e-4, double* condition = nullptr);

//! The same simulation with weights theta and the sensitivities of its positions to the weights,
//! dy_k/dtheta_i in dy_dtheta[k * n + i] (n = basis size), by forward-mode differentiation
//! (ceres::Jet) through every Euler step: the Jacobian the fit uses.
void position_sensitivities(const plant::PlantParams& model, const plant::ValveSetParams& valves, const Log& log,
                            double step, int partitions, const double* theta, std::vector<double>& y,
                            std::vector<double>& dy_dtheta);

}  // namespace epclutch::identification
