// SPDX-License-Identifier: Apache-2.0
// The off-line load fit of Appendix A: recovery of known weights from synthetic logs, the
// partitioned method, starts on bounds and far off, identifiability, the Jacobian against
// finite differences, and the coarse (equation-error) stage.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "epclutch/identification/load_fit.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;
using identification::FitSettings;

namespace {

const std::string kScenario = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-appendix-a-log.toml";
// the weights stated in the scenario file (Appendix A Table 1, ballistic)
constexpr std::array<double, 3> kTheta{9.385e5, -0.5817e5, 0.3909e5};

struct Fixture {
  io::Scenario s;
  Log log;
};

// A log of the scenario (PD-PWM through the clutch sequence) of `seconds`, with overrides.
Fixture make_log(double seconds, std::vector<std::string> overrides = {}) {
  overrides.push_back("simulation.duration_s=" + std::to_string(seconds));
  Fixture f;
  f.s = app::load_scenario(kScenario, overrides);
  const auto run = sim::simulate(f.s.config);
  EXPECT_EQ(run.status, Status::Ok);
  f.log = app::log_from_columns(run.trace.names, run.trace.columns, "trace");
  return f;
}

const std::vector<std::string> kNoiseFree = {"sensors.position_noise_std_m=0", "sensors.position_noise_mean_m=0"};

FitSettings settings_from(const Fixture& f, double factor, bool two_stage) {
  FitSettings s = identification::default_settings(f.s.config.plant.load.basis);
  for (std::size_t i = 0; i < 3; ++i) s.theta0[i] = factor * kTheta[i];
  s.two_stage = two_stage;
  return s;
}

void expect_relative(const identification::FitResult& r, double tol) {
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.theta[i], kTheta[i], tol * std::abs(kTheta[i])) << "theta_" << i + 1 << "; " << r.report;
  }
}

}  // namespace

TEST(LoadFit, NoiseFreeBallisticRecoversThetaFromHalfOffInBothDirections) {
  const auto f = make_log(10.0, kNoiseFree);
  for (double factor : {0.5, 1.5}) {
    for (bool two_stage : {true, false}) {
      SCOPED_TRACE(testing::Message() << "start " << factor << " x theta, two-stage " << two_stage);
      const auto r = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, settings_from(f, factor, two_stage));
      EXPECT_TRUE(r.converged) << r.report;
      expect_relative(r, 1e-3);
      EXPECT_LT(r.position_rms, 1e-7);
      EXPECT_GT(r.condition, 1e-6);
    }
  }
}

// Zero-mean noise of the production variance (2.2.4): the weights within 4 standard errors
// (the standard errors from sigma^2 (J^T J)^-1 are those of white noise, which this is), and the
// standard errors shrinking with the length of the log.
TEST(LoadFit, NoisyBallisticIsWithinFourStandardErrors) {
  const auto f = make_log(20.0, {"sensors.position_noise_mean_m=0"});
  const auto r = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, settings_from(f, 1.5, true));
  ASSERT_TRUE(r.converged) << r.report;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GT(r.theta_std[i], 0.0);
    EXPECT_LT(std::abs(r.theta[i] - kTheta[i]), 4.0 * r.theta_std[i]) << "theta_" << i + 1 << " std " << r.theta_std[i];
  }
  EXPECT_LT(r.theta_std[0], 1e-3 * kTheta[0]);  // the main weight is known to 0.1 %
  // the residual is the sensor noise: rms within 5 % of its standard deviation
  const double sigma = std::sqrt(9.72e-9);
  EXPECT_NEAR(r.position_rms, sigma, 0.05 * sigma);
  const auto f_short = make_log(5.0, {"sensors.position_noise_mean_m=0"});
  const auto r_short = identification::fit_load(f_short.s.config.plant, f_short.s.config.valves, f_short.log, settings_from(f_short, 1.5, true));
  EXPECT_GT(r_short.theta_std[0], 1.5 * r.theta_std[0]);  // 4x shorter: about 2x larger
}

// The production sensor's mean offset (-0.0183 mm, 2.2.4) biases the fit; the load curve in
// the engagement region still comes out within 1 % (the force an offset of 0.0183 mm implies
// is f_l' * 0.0183 mm, under 1 % of f_l there).
TEST(LoadFit, ProductionNoiseWithOffsetKeepsTheEngagementLoadWithinOnePercent) {
  const auto f = make_log(20.0);
  const auto r = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, settings_from(f, 0.5, true));
  ASSERT_TRUE(r.converged) << r.report;
  const auto& load = f.s.config.plant.load;
  for (double y = 3e-3; y <= 8e-3; y += 0.5e-3) {
    const double truth = load.force(y), fitted = load.force_with(y, r.theta.data());
    EXPECT_NEAR(fitted, truth, 0.01 * truth) << "y = " << y;
  }
}

// With the coarse stage (the default). Without it, Levenberg-Marquardt alone from 0.5 x theta
// ends in a local minimum for N = 16 (docs/identification.md): the coarse stage is what makes
// the partitioned fits robust.
// Fitting the sensor offset as a fourth parameter (not in the thesis) removes that bias: the
// weights within 4 standard errors of the truth, the offset within 4 of the scenario's.
TEST(LoadFit, FittedSensorOffsetRemovesTheBias) {
  const auto f = make_log(20.0);
  auto s = settings_from(f, 1.5, true);
  s.fit_offset = true;
  const auto r = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, s);
  ASSERT_TRUE(r.converged) << r.report;
  const double b = f.s.config.sensors.position_noise_mean;
  ASSERT_LT(b, 0.0);
  EXPECT_GT(r.offset_std, 0.0);
  EXPECT_LT(std::abs(r.offset - b), 4.0 * r.offset_std) << r.offset << " +- " << r.offset_std;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(r.theta[i] - kTheta[i]), 4.0 * r.theta_std[i]) << "theta_" << i + 1 << " std " << r.theta_std[i];
  }
  // without it, theta_3 is many standard errors off on the same log
  s.fit_offset = false;
  const auto biased = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, s);
  EXPECT_GT(std::abs(biased.theta[2] - kTheta[2]), 4.0 * biased.theta_std[2]);
}

TEST(LoadFit, PartitionedFitsConvergeFromHalfOffForEveryN) {
  const auto f = make_log(10.0, kNoiseFree);
  for (int n : {2, 4, 8, 16, 32}) {
    for (double factor : {0.5, 1.5}) {
      SCOPED_TRACE(testing::Message() << "N = " << n << ", start " << factor << " x theta");
      auto s = settings_from(f, factor, true);
      s.method = identification::Method::Partitioned;
      s.partitions = n;
      const auto r = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, s);
      EXPECT_TRUE(r.converged) << r.report;
      // noise-free and re-initialised from the true position: the truth is the exact optimum
      expect_relative(r, 1e-3);
    }
  }
}

// Ceres 2.1: with a parameter exactly on its bound the projected step can vanish and the fit
// stop where it started. The start is moved inside; every weight starts on a bound here.
TEST(LoadFit, StartOnBoundsDoesNotStall) {
  const auto f = make_log(10.0, kNoiseFree);
  auto s = settings_from(f, 0.6, false);
  for (std::size_t i = 0; i < 3; ++i) {
    s.lower[i] = std::min(0.6 * kTheta[i], 1.4 * kTheta[i]);
    s.upper[i] = std::max(0.6 * kTheta[i], 1.4 * kTheta[i]);
  }
  const auto r = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, s);
  EXPECT_TRUE(r.converged) << r.report;
  EXPECT_GT(r.iterations, 1);
  expect_relative(r, 1e-3);
  // an optimum outside the box: the fit ends on the bound, not beyond it
  auto tight = s;
  tight.upper[0] = 0.9 * kTheta[0];
  tight.theta0[0] = 0.9 * kTheta[0];
  const auto rt = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, tight);
  EXPECT_LE(rt.theta[0], tight.upper[0]);
  EXPECT_GT(rt.theta[0], 0.85 * kTheta[0]);
}

TEST(LoadFit, BadLogsAreRefusedWithAReason) {
  const auto& model = make_log(3.0).s.config.plant;
  {
    const auto f = make_log(0.5);
    EXPECT_NE(identification::check_log(f.log, model).find("too short"), std::string::npos);
  }
  {  // the controller never asked to move: the valves stay shut, the piston rests
    const auto f = make_log(5.0, {"reference.kind=\"steps\"", "reference.steps=[[0.0, 0.0]]", "reference.length_s=5.0"});
    const std::string why = identification::check_log(f.log, model);
    EXPECT_TRUE(why.find("moves less") != std::string::npos || why.find("no valve") != std::string::npos) << why;
  }
  {  // valve commands present but all zero: no valve activity
    auto f = make_log(5.0);
    for (auto& u : f.log.u) u = {0.0, 0.0};
    EXPECT_NE(identification::check_log(f.log, model).find("no valve"), std::string::npos);
  }
  {  // the piston moves, but never beyond 2 mm: phi_2 and phi_3 are never excited
    const auto f = make_log(10.0, {"reference.kind=\"steps\"", "reference.steps=[[0.0, 0.0], [0.5, 0.0015], [1.5, 0.0005]]",
                                   "reference.length_s=2.5", "reference.repeat=4"});
    ASSERT_EQ(identification::check_log(f.log, model), "");
    try {
      (void)identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, settings_from(f, 1.0, true));
      FAIL() << "a fit of weights the log does not excite must be refused";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("not identifiable"), std::string::npos) << what;
      EXPECT_TRUE(what.find("theta_2") != std::string::npos || what.find("theta_3") != std::string::npos) << what;
    }
  }
}

// The Jacobian the fit uses (forward-mode through every Euler step) against central
// differences of the double simulation.
TEST(LoadFit, SensitivitiesMatchCentralDifferences) {
  const auto f = make_log(5.0, kNoiseFree);
  const auto& p = f.s.config.plant;
  std::vector<double> y, dy;
  identification::position_sensitivities(p, f.s.config.valves, f.log, 1e-4, 1, kTheta.data(), y, dy);
  const std::size_t rows = f.log.t.size();
  for (std::size_t i = 0; i < 3; ++i) {
    std::array<double, 3> up = kTheta, dn = kTheta;
    const double h = 1e-4 * std::abs(kTheta[i]);
    up[i] += h;
    dn[i] -= h;
    std::vector<double> yu, yd, pu, pd;
    identification::simulate_log(p, f.s.config.valves, f.log, 1e-4, 1, up.data(), yu, pu);
    identification::simulate_log(p, f.s.config.valves, f.log, 1e-4, 1, dn.data(), yd, pd);
    double err = 0.0, norm = 0.0;
    for (std::size_t k = 0; k < rows; ++k) {
      const double fd = (yu[k] - yd[k]) / (2.0 * h);
      err += std::pow(dy[k * 3 + i] - fd, 2);
      norm += fd * fd;
    }
    EXPECT_GT(norm, 0.0);
    EXPECT_LT(std::sqrt(err / norm), 0.02) << "theta_" << i + 1;
  }
  for (std::size_t k = 0; k < rows; ++k) ASSERT_DOUBLE_EQ(y[k], y[k]);
}

// The coarse stage alone: no start needed; on a noise-free log within 20 % on the main two
// weights (it smooths and differentiates the position), and it refuses the same bad logs.
TEST(LoadFit, EquationErrorStageNeedsNoStart) {
  const auto f = make_log(10.0, kNoiseFree);
  double cond = 0.0;
  const auto th = identification::equation_error_estimate(f.s.config.plant, f.s.config.valves, f.log, 1e-4, &cond);
  EXPECT_NEAR(th[0], kTheta[0], 0.05 * kTheta[0]);
  EXPECT_NEAR(th[1], kTheta[1], 0.2 * std::abs(kTheta[1]));
  EXPECT_GT(cond, 1e-6);
}

TEST(LoadFit, TwoSplineBasisIsFittedToo) {
  // the thesis-ch3 basis in the Appendix A plant, weights of the same load scale
  const auto f = make_log(10.0, {"sensors.position_noise_std_m=0", "sensors.position_noise_mean_m=0", "plant.load_basis=\"thesis-ch3\"",
                                 "plant.theta=[6.0, 3.0]"});
  ASSERT_EQ(f.s.config.plant.load.basis.size(), 2);
  auto s = identification::default_settings(f.s.config.plant.load.basis);
  s.theta0 = {3.0, 4.5, 0.0, 0.0};
  const auto r = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, s);
  EXPECT_TRUE(r.converged) << r.report;
  EXPECT_NEAR(r.theta[0], 6.0, 6e-3);
  EXPECT_NEAR(r.theta[1], 3.0, 3e-3);
}

// The progress hook sees the solver's accepted iterates, in order, with a cost that does not
// increase (a trust-region method accepts only decreasing steps) and ends at the final cost.
TEST(LoadFit, ProgressSeesTheAcceptedIteratesWithANonIncreasingCost) {
  const auto f = make_log(10.0, kNoiseFree);
  auto s = settings_from(f, 1.5, false);
  std::vector<std::pair<int, double>> seen;
  s.progress = [&](int it, double cost) {
    seen.emplace_back(it, cost);
    return true;
  };
  const auto r = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, s);
  EXPECT_FALSE(r.stopped);
  ASSERT_GE(seen.size(), 2u);
  ASSERT_LE(static_cast<int>(seen.size()), r.iterations);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(seen[i].first, seen[i - 1].first);
    }
    if (i > 0) {
      EXPECT_LE(seen[i].second, seen[i - 1].second * (1 + 1e-12));
    }
  }
  EXPECT_DOUBLE_EQ(seen.back().second, r.cost);
  // false stops the fit at that iterate: stopped, not converged, the cost of that iterate
  auto stop = s;
  int calls = 0;
  stop.progress = [&](int, double) { return ++calls < 2; };
  const auto halted = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, stop);
  EXPECT_TRUE(halted.stopped);
  EXPECT_FALSE(halted.converged);
  EXPECT_EQ(calls, 2);
  EXPECT_GT(halted.cost, r.cost);
}
