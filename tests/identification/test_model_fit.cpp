// SPDX-License-Identifier: Apache-2.0
// Identification of any parameter (model_fit.hpp): the keys of a worn clutch recovered from its
// log, the residuals' diagnosis (white noise explained, structure and excess not, the sensor noise
// estimated from the log), the check that warns when the load alone does not explain a worn
// clutch and names what would, several logs fitted as one cost, and the keys refused.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

#include "epclutch/app/commands.hpp"
#include "epclutch/identification/model_fit.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/sim/simulation.hpp"
#include "identification/fit_simulation.hpp"

using namespace epclutch;

namespace {

const std::string kScenario = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-appendix-a-log.toml";

// the worn clutch (worn_logs): friction 27 % up, damping 13 % down and (valve_and_load) the exhaust
// valve 20 % stronger, the load 15 % stiffer than the nominal model (thesis-appendix-a with the
// Table 1 weights)
//! A number as a scenario value, every digit kept.
std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

struct Logs {
  io::Scenario nominal, worn;
  std::vector<Log> logs;
};

//! The nominal model and `n` logs of the worn clutch, `seconds` each, seeds 1.. (production noise).
Logs worn_logs(double seconds, int n = 1, bool valve_and_load = true) {
  Logs l;
  l.nominal = app::load_scenario(kScenario, {"simulation.duration_s=" + std::to_string(seconds)});
  const auto& p = l.nominal.config.plant;
  std::vector<std::string> sets = {"simulation.duration_s=" + std::to_string(seconds),
                                   "plant.coulomb_friction_n=" + num(1.27 * p.friction.coulomb),
                                   "plant.viscous_damping=" + num(0.87 * p.friction.viscous)};
  if (valve_and_load) {
    sets.push_back("plant.conductance_exhaust=" + num(1.2 * p.flow.conductance_exhaust));
    sets.push_back("plant.theta=[" + num(1.15 * p.load.theta[0]) + "," + num(1.15 * p.load.theta[1]) + "," + num(1.15 * p.load.theta[2]) + "]");
  }
  for (int k = 0; k < n; ++k) {
    auto s = sets;
    s.push_back("simulation.seed=" + std::to_string(k + 1));
    l.worn = app::load_scenario(kScenario, s);
    const auto run = sim::simulate(l.worn.config);
    EXPECT_EQ(run.status, Status::Ok);
    l.logs.push_back(app::log_from_columns(run.trace.names, run.trace.columns, "trace"));
  }
  return l;
}

identification::ModelFitSettings settings(const plant::PlantParams& model, const std::vector<std::string>& keys, const plant::ValveSetParams& valves = {}) {
  identification::ModelFitSettings s;
  for (const auto& k : keys) s.parameters.push_back(identification::default_parameter(model, valves, k));
  s.threads = 2;
  return s;
}

const std::vector<std::string> kWornKeys = {"plant.theta_1", "plant.theta_2", "plant.theta_3", "plant.coulomb_friction_n",
                                            "plant.viscous_damping", "plant.conductance_exhaust", "sensor.offset_m"};

}  // namespace

TEST(ModelFit, RecoversFrictionDampingExhaustConductanceAndLoadOfAWornClutch) {
  const auto l = worn_logs(30.0);
  const auto& truth = l.worn.config.plant;
  const auto r = identification::fit_model(l.nominal.config.plant, l.nominal.config.valves, l.logs, settings(l.nominal.config.plant, kWornKeys));
  ASSERT_EQ(r.parameters.size(), kWornKeys.size());
  for (const auto& p : r.parameters) {
    EXPECT_GT(p.std_error, 0.0) << p.key;
    if (p.key == "sensor.offset_m") {
      // the production noise's mean (2.2.4), within four standard errors
      EXPECT_NEAR(p.value, l.worn.config.sensors.position_noise_mean, 4.0 * p.std_error) << r.report;
      continue;
    }
    const double want = identification::model_value(truth, p.key);
    EXPECT_NEAR(p.value, want, 0.05 * std::abs(want)) << p.key << " from " << p.start << "; " << r.report;
    EXPECT_NEAR(p.value, want, 4.0 * p.std_error + 0.01 * std::abs(want)) << p.key << ": the standard error is honest here";
  }
  EXPECT_TRUE(r.converged) << r.report;
  EXPECT_TRUE(r.residuals.explained) << "the right keys fitted: the residual is the sensor noise, " << r.residuals.ratio << "x";
  EXPECT_LT(r.residuals.ratio, 1.3);
  EXPECT_NEAR(r.residuals.noise, l.worn.config.sensors.position_noise_std, 0.1 * l.worn.config.sensors.position_noise_std)
      << "the noise estimated from the log's second differences";
}

TEST(ModelFit, TheLoadAloneDoesNotExplainAWornClutchAndTheCheckNamesFrictionOrDamping) {
  const auto l = worn_logs(30.0, 1, false);
  const auto& model = l.nominal.config.plant;
  const std::vector<std::string> theta = {"plant.theta_1", "plant.theta_2", "plant.theta_3"};
  const auto r = identification::fit_model(model, l.nominal.config.valves, l.logs, settings(model, theta));
  EXPECT_FALSE(r.residuals.explained) << "ratio " << r.residuals.ratio << ", p " << r.residuals.p_value;
  EXPECT_GT(r.residuals.ratio, 1.1);
  plant::PlantParams fitted = model;
  for (const auto& p : r.parameters) identification::set_model_value(fitted, p.key, p.value);
  const auto missing = identification::rank_missing(fitted, l.nominal.config.valves, l.logs, theta, 0.0,
                                                    {"plant.coulomb_friction_n", "plant.viscous_damping", "plant.conductance_supply", "plant.temperature_k"});
  ASSERT_EQ(missing.size(), 4u);
  EXPECT_TRUE(missing[0].key == "plant.coulomb_friction_n" || missing[0].key == "plant.viscous_damping") << missing[0].key;
  EXPECT_GT(missing[0].share, 0.05);
  for (std::size_t i = 1; i < missing.size(); ++i) EXPECT_LE(missing[i].share, missing[i - 1].share);
  // with friction, damping and the sensor offset fitted too, the weights come within 2 %
  const auto full = identification::fit_model(model, l.nominal.config.valves, l.logs,
                                              settings(model, {"plant.theta_1", "plant.theta_2", "plant.theta_3", "plant.coulomb_friction_n",
                                                               "plant.viscous_damping", "sensor.offset_m"}));
  EXPECT_TRUE(full.residuals.explained) << full.residuals.ratio;
  // the load within 2 % of its largest force over the stroke (theta_3, the weight the log excites
  // least, within four of its standard errors)
  plant::PlantParams est = model;
  for (std::size_t i = 0; i < 3; ++i) est.load.theta[i] = full.parameters[i].value;
  double worst = 0.0, largest = 0.0;
  for (int k = 0; k <= 100; ++k) {
    const double y = model.stroke * k / 100.0;
    worst = std::max(worst, std::abs(est.load.force(y) - model.load.force(y)));
    largest = std::max(largest, std::abs(model.load.force(y)));
  }
  EXPECT_LT(worst, 0.02 * largest);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_NEAR(full.parameters[i].value, model.load.theta[i], 0.02 * std::abs(model.load.theta[i])) << i;
  EXPECT_NEAR(full.parameters[2].value, model.load.theta[2], 4.0 * full.parameters[2].std_error);
}

TEST(ModelFit, SeveralLogsAreOneCostWithOneParameterSet) {
  const auto l = worn_logs(12.0, 2, false);
  const auto& model = l.nominal.config.plant;
  const std::vector<std::string> keys = {"plant.coulomb_friction_n", "plant.viscous_damping"};
  const auto both = identification::fit_model(model, l.nominal.config.valves, l.logs, settings(model, keys));
  ASSERT_EQ(both.y_sim.size(), 2u);
  // the cost is half the sum of both logs' squared residuals (mm), each log from its own start
  double ss = 0.0;
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(both.y_sim[k][0], l.logs[k].y[0], 1e-12) << "log " << k << " starts at its own measured position";
    for (std::size_t i = 0; i < l.logs[k].y.size(); ++i) ss += std::pow(1e3 * (both.y_sim[k][i] - l.logs[k].y[i]), 2);
  }
  EXPECT_NEAR(both.cost, 0.5 * ss, 1e-9 * ss);
  // and at its minimum: each log alone gives a joint cost no lower
  for (std::size_t k = 0; k < 2; ++k) {
    const auto one = identification::fit_model(model, l.nominal.config.valves, {l.logs[k]}, settings(model, keys));
    auto at = settings(model, keys);
    for (std::size_t i = 0; i < keys.size(); ++i) at.parameters[i].start = one.parameters[i].value;
    at.max_iterations = 0;
    const auto joint_at_single = identification::fit_model(model, l.nominal.config.valves, l.logs, at);
    EXPECT_GE(joint_at_single.cost, both.cost * (1.0 - 1e-9)) << "log " << k;
  }
}

TEST(ModelFit, TheResidualsAreJudgedAgainstTheSensorNoise) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<double> white(20000), structured(20000), y(20000);
  double ar = 0.0;
  for (std::size_t k = 0; k < white.size(); ++k) {
    white[k] = noise(rng);
    ar = 0.9 * ar + noise(rng);
    structured[k] = white[k] + 1e-3 * std::sin(2.0 * M_PI * static_cast<double>(k) / 2500.0);
    y[k] = 0.01 * std::sin(2.0 * M_PI * static_cast<double>(k) / 2500.0) + noise(rng);  // a slow motion and the noise
  }
  EXPECT_NEAR(identification::sensor_noise_of(y), 1e-4, 5e-6) << "the motion barely touches the second differences";
  const auto w = identification::diagnose_residuals(white, {0}, 1e-4, false);
  EXPECT_TRUE(w.explained);
  EXPECT_NEAR(w.ratio, 1.0, 0.03);
  EXPECT_GT(w.p_value, 1e-3);
  EXPECT_LT(std::abs(w.lag1), 0.03);
  const auto s = identification::diagnose_residuals(structured, {0}, 1e-4, false);
  EXPECT_FALSE(s.explained);
  EXPECT_GT(s.ratio, 5.0);
  EXPECT_LT(s.p_value, 1e-6);
  EXPECT_GT(s.lag1, 0.9);
  // autocorrelated but at the noise's size: explained (a model error below the noise is no finding)
  std::vector<double> small(20000);
  for (std::size_t k = 0; k < small.size(); ++k) small[k] = white[k] + 2e-5 * std::sin(2.0 * M_PI * static_cast<double>(k) / 2500.0);
  EXPECT_TRUE(identification::diagnose_residuals(small, {0}, 1e-4, false).explained);
}

TEST(ModelFit, KeysAndBoxesAreChecked) {
  const auto l = worn_logs(3.0);
  const auto& model = l.nominal.config.plant;
  auto bad = [&](identification::ModelFitSettings s) {
    try {
      (void)identification::fit_model(model, l.nominal.config.valves, l.logs, s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(bad(settings(model, {})).find("nothing to fit"), std::string::npos);
  auto s = settings(model, {"plant.coulomb_friction_n"});
  s.parameters[0].key = "plant.stroke_m";
  EXPECT_NE(bad(s).find("plant.stroke_m: not a key the fit can move"), std::string::npos);
  s = settings(model, {"plant.coulomb_friction_n"});
  s.parameters[0].lower = s.parameters[0].upper;
  EXPECT_NE(bad(s).find("is empty"), std::string::npos);
  s = settings(model, {"plant.coulomb_friction_n"});
  s.parameters[0].start = 2.0 * s.parameters[0].upper;
  EXPECT_NE(bad(s).find("outside its box"), std::string::npos);
  s = settings(model, {"plant.coulomb_friction_n", "plant.coulomb_friction_n"});
  EXPECT_NE(bad(s).find("given twice"), std::string::npos);
  EXPECT_THROW((void)identification::model_value(model, "plant.mass"), std::invalid_argument);
  for (const auto& k : identification::fit_keys()) {
    plant::PlantParams p = model;
    plant::ValveSetParams v;
    identification::set_model_value(p, v, k.key, 1.5);
    if (k.key != "sensor.offset_m") {
      EXPECT_EQ(identification::model_value(p, v, k.key), 1.5) << k.key;
    }
  }
  // a valve's key needs the valves
  EXPECT_THROW((void)identification::model_value(model, "valves.supply_delay_s"), std::invalid_argument);
  const auto delay = identification::default_parameter(model, l.nominal.config.valves, "valves.exhaust_delay_s");
  EXPECT_EQ(delay.start, l.nominal.config.valves.exhaust_delay);
  EXPECT_EQ(delay.lower, 0.0);
  EXPECT_EQ(delay.upper, 0.014);
}

// The block bootstrap over clutch sequences: the same intervals on any number of threads, around
// the estimate, agreeing with the Jacobian's where the model explains the log (so those are
// trusted), and trusted itself where the model does not.
TEST(ModelFit, TheBlockBootstrapIsDeterministicAndSaysWhoseIntervalsToTrust) {
  const auto l = worn_logs(12.0, 1, false);
  const auto& model = l.nominal.config.plant;
  const auto s = settings(model, {"plant.coulomb_friction_n", "plant.viscous_damping", "sensor.offset_m"});
  const auto fit = identification::fit_model(model, l.nominal.config.valves, l.logs, s);
  ASSERT_TRUE(fit.residuals.explained);
  identification::BootstrapSettings b;
  b.resamples = 16;
  b.threads = 1;
  const auto one = identification::bootstrap(model, l.nominal.config.valves, l.logs, s, fit, b);
  b.threads = 2;
  const auto two = identification::bootstrap(model, l.nominal.config.valves, l.logs, s, fit, b);
  ASSERT_EQ(one.intervals.size(), 3u);
  EXPECT_EQ(one.blocks, 5) << "12 s in clutch sequences of 2.5 s";
  EXPECT_EQ(one.failed, 0);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(one.intervals[i].low, two.intervals[i].low) << i;
    EXPECT_EQ(one.intervals[i].high, two.intervals[i].high) << i;
    EXPECT_LT(one.intervals[i].low, one.intervals[i].high);
    EXPECT_GT(one.intervals[i].std, 0.2 * fit.parameters[i].std_error) << fit.parameters[i].key;
    EXPECT_LT(one.intervals[i].std, 3.0 * fit.parameters[i].std_error) << fit.parameters[i].key;
  }
  EXPECT_EQ(one.trusted, "jacobian") << one.why;
  // the load alone on the worn clutch: the residuals are not white, the bootstrap's intervals hold
  const auto theta = settings(model, {"plant.theta_1", "plant.theta_2", "plant.theta_3"});
  const auto wrong = identification::fit_model(model, l.nominal.config.valves, l.logs, theta);
  ASSERT_FALSE(wrong.residuals.explained);
  b.resamples = 4;
  EXPECT_EQ(identification::bootstrap(model, l.nominal.config.valves, l.logs, theta, wrong, b).trusted, "bootstrap");
}

// A fitted delay's command (fit_simulation.hpp): on whole steps the delay-free openings shifted
// are exactly the plant's delay line's; between steps they are interpolated, so that the positions
// have a derivative in the delay (the difference of the neighbours, the earlier minus the later).
TEST(ModelFit, AFittedDelayOnWholeStepsIsThePlantsDelayLine) {
  const auto model = app::load_scenario(kScenario, {}).config.plant;
  Log log;
  log.period = 1e-3;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> duty(0.0, 1.0);
  std::bernoulli_distribution on(0.3);
  for (int k = 0; k < 300; ++k) {
    log.t.push_back(k * log.period);
    log.y.push_back(0.0);
    log.u.push_back({on(rng) ? duty(rng) : 0.0, on(rng) ? duty(rng) : 0.0});
  }
  const double step = 1e-4;
  plant::ValveSetParams valves;
  valves.supply_delay = 23 * step;
  valves.exhaust_delay = 37 * step;
  const auto delayed = identification::detail::openings(model, valves, log, step);
  const auto free = identification::detail::openings(model, valves, log, step, true, true);
  ASSERT_EQ(free.supply.size(), delayed.supply.size());
  ASSERT_TRUE(free.shift_supply && free.shift_exhaust);
  int moving = 0;
  for (std::size_t i = 0; i < free.supply.size(); ++i) {
    EXPECT_EQ(identification::detail::shifted(free.supply, free.before_supply, i, 23.0), delayed.supply[i]) << i;
    EXPECT_EQ(identification::detail::shifted(free.exhaust, free.before_exhaust, i, 37.0), delayed.exhaust[i]) << i;
    // half a step further: the mean of the neighbours, and the derivative their difference
    ceres::Jet<double, 1> d(23.5, 0);
    const auto half = identification::detail::shifted(free.supply, free.before_supply, i, d);
    const double a = i >= 23 ? free.supply[i - 23] : free.before_supply, b = i >= 24 ? free.supply[i - 24] : free.before_supply;
    EXPECT_DOUBLE_EQ(half.a, 0.5 * (a + b)) << i;
    EXPECT_DOUBLE_EQ(half.v[0], b - a) << i;  // a later command: the earlier opening
    moving += a != b ? 1 : 0;
  }
  EXPECT_GT(moving, 50) << "the commands switch often enough to test the derivative";
}

// Both valves' delays fitted with the load, the friction and the offset, from the nominal 2 and
// 3.5 ms, on a log whose valves are slower (3 and 5 ms): each within a step of the truth and
// within its interval, the model explaining the log.
TEST(ModelFit, FitsTheValvesDelaysThroughTheInterpolatedCommand) {
  const auto nominal = app::load_scenario(kScenario, {"simulation.duration_s=20"});
  const auto slow = app::load_scenario(kScenario, {"simulation.duration_s=20", "valves.supply_delay_s=0.003", "valves.exhaust_delay_s=0.005",
                                                   "plant.coulomb_friction_n=254"});
  const auto run = sim::simulate(slow.config);
  ASSERT_EQ(run.status, Status::Ok);
  const std::vector<Log> logs = {app::log_from_columns(run.trace.names, run.trace.columns, "trace")};
  const auto s = settings(nominal.config.plant,
                          {"plant.theta_1", "plant.theta_2", "plant.theta_3", "plant.coulomb_friction_n", "valves.supply_delay_s", "valves.exhaust_delay_s",
                           "sensor.offset_m"},
                          nominal.config.valves);
  const auto r = identification::fit_model(nominal.config.plant, nominal.config.valves, logs, s);
  EXPECT_TRUE(r.converged) << r.report;
  EXPECT_TRUE(r.residuals.explained) << r.residuals.ratio;
  for (const auto& p : r.parameters) {
    if (p.key.rfind("valves.", 0) != 0) continue;
    const double want = identification::model_value(slow.config.plant, slow.config.valves, p.key);
    EXPECT_NEAR(p.value, want, 1e-4) << p.key << " from " << p.start;
    EXPECT_NEAR(p.value, want, 2.5 * p.std_error + 1e-6) << p.key;
    EXPECT_GT(p.std_error, 0.0);
  }
  // not fitted, the nominal delays leave autocorrelated residuals (7 % above the noise: below the
  // warning's 1.1x), a cost the likelihood ratio rejects, and what the check ranks a delay first to explain
  const auto wrong = identification::fit_model(nominal.config.plant, nominal.config.valves, logs,
                                               settings(nominal.config.plant, {"plant.theta_1", "plant.theta_2", "plant.theta_3", "plant.coulomb_friction_n",
                                                                               "sensor.offset_m"}));
  EXPECT_LT(wrong.residuals.p_value, 1e-3) << wrong.residuals.ratio;
  EXPECT_GT(wrong.residuals.ratio, 1.03);
  const double sigma2 = 2.0 * r.cost / static_cast<double>(logs[0].t.size() - r.parameters.size());
  EXPECT_GT(2.0 * (wrong.cost - r.cost) / sigma2, 13.8) << "chi-square(2) at 0.999";
  plant::PlantParams fitted = nominal.config.plant;
  double offset = 0.0;
  for (const auto& p : wrong.parameters) {
    if (p.key == "sensor.offset_m") offset = p.value;
    identification::set_model_value(fitted, p.key, p.value);
  }
  const auto missing = identification::rank_missing(fitted, nominal.config.valves, logs,
                                                    {"plant.theta_1", "plant.theta_2", "plant.theta_3", "plant.coulomb_friction_n", "sensor.offset_m"}, offset,
                                                    {"plant.viscous_damping", "valves.supply_delay_s", "valves.exhaust_delay_s"});
  ASSERT_EQ(missing.size(), 3u);
  EXPECT_EQ(missing[0].key.rfind("valves.", 0), 0u) << missing[0].key << " " << missing[0].share;
}

// The profile of the cost (the likelihood-ratio interval): on a correct model with white noise it
// is lowest at the fit, rises outward on both sides, and its interval agrees with the Jacobian's;
// the keys not profiled are refused.
TEST(ModelFit, TheProfileOfTheCostRisesFromTheFitAndAgreesWithTheJacobianOnACorrectModel) {
  const auto l = worn_logs(20.0, 1, false);
  const auto& model = l.worn.config.plant;  // the right model: only its load and friction moved off
  auto s = settings(l.nominal.config.plant, {"plant.theta_1", "plant.theta_2", "plant.theta_3", "plant.coulomb_friction_n", "plant.viscous_damping",
                                             "sensor.offset_m"});
  const auto fit = identification::fit_model(l.nominal.config.plant, l.nominal.config.valves, l.logs, s);
  ASSERT_TRUE(fit.residuals.explained);
  identification::ProfileSettings p;
  p.keys = {"plant.coulomb_friction_n", "plant.theta_3"};
  p.points = 7;
  const auto profiles = identification::profile(l.nominal.config.plant, l.nominal.config.valves, l.logs, s, fit, p);
  ASSERT_EQ(profiles.size(), 2u);
  for (const auto& c : profiles) {
    SCOPED_TRACE(c.key);
    ASSERT_EQ(c.points.size(), 7u);
    const auto centre = static_cast<std::size_t>(3);
    EXPECT_EQ(c.points[centre].value, c.value);
    EXPECT_EQ(c.points[centre].cost, fit.cost);
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      EXPECT_TRUE(c.points[i].ok) << i;
      EXPECT_GE(c.points[i].cost, fit.cost * (1.0 - 1e-6)) << "the fit is the profile's lowest point: " << i;
      if (i < centre) {
        EXPECT_GT(c.points[i].cost, c.points[i + 1].cost) << "falls towards the fit: " << i;
      }
      if (i > centre) {
        EXPECT_GT(c.points[i].cost, c.points[i - 1].cost) << "rises away from it: " << i;
      }
    }
    EXPECT_TRUE(c.agrees) << "[" << c.low << ", " << c.high << "] against [" << c.jacobian_low << ", " << c.jacobian_high << "]";
    EXPECT_FALSE(c.low_open || c.high_open);
    EXPECT_LT(c.low, c.value);
    EXPECT_GT(c.high, c.value);
    EXPECT_GT(c.threshold, 0.0);
  }
  const double truth = model.friction.coulomb;
  EXPECT_LT(profiles[0].low, truth);
  EXPECT_GT(profiles[0].high, truth);
  p.keys = {"plant.conductance_supply"};
  EXPECT_THROW((void)identification::profile(l.nominal.config.plant, l.nominal.config.valves, l.logs, s, fit, p), std::invalid_argument);
}

// The Jacobian's intervals over sixteen noise seeds of a short log (friction, damping and the
// sensor offset fitted from 10 % off): each key's 95 % interval covers the truth on at least 12
// of 16 (95 % would miss fewer than 4 times but once in 140), and the errors in standard errors
// have a mean |z| of about 0.8 (0.55 to 1.1): intervals neither too narrow nor too wide.
TEST(ModelFit, TheIntervalsCoverTheTruthOverSeeds) {
  const auto base = app::load_scenario(kScenario, {"reference.repeat=2"});
  const std::vector<std::string> keys = {"plant.coulomb_friction_n", "plant.viscous_damping", "sensor.offset_m"};
  std::map<std::string, int> covered;
  double sum_z = 0.0;
  int n = 0;
  for (int seed = 1; seed <= 16; ++seed) {
    auto truth = app::load_scenario(kScenario, {"reference.repeat=2", "simulation.seed=" + std::to_string(seed)});
    const auto run = sim::simulate(truth.config);
    ASSERT_EQ(run.status, Status::Ok);
    const std::vector<Log> logs = {app::log_from_columns(run.trace.names, run.trace.columns, "trace")};
    plant::PlantParams start = base.config.plant;
    start.friction.coulomb *= 1.1;
    start.friction.viscous *= 0.9;
    auto s = settings(start, keys);
    s.threads = 1;
    const auto r = identification::fit_model(start, base.config.valves, logs, s);
    ASSERT_TRUE(r.converged) << seed << ": " << r.report;
    for (const auto& p : r.parameters) {
      const double want = p.key == "sensor.offset_m" ? truth.config.sensors.position_noise_mean : identification::model_value(truth.config.plant, p.key);
      const double z = (p.value - want) / p.std_error;
      covered[p.key] += std::abs(z) <= 1.96 ? 1 : 0;
      sum_z += std::abs(z);
      ++n;
    }
  }
  for (const auto& k : keys) EXPECT_GE(covered[k], 12) << k;
  EXPECT_GT(sum_z / n, 0.55) << covered["plant.coulomb_friction_n"] << " " << covered["plant.viscous_damping"] << " " << covered["sensor.offset_m"];
  EXPECT_LT(sum_z / n, 1.1);
}
