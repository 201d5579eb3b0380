// SPDX-License-Identifier: Apache-2.0
// The predictive on/off controller (control/predictive.hpp): on its own model it reaches every
// set point with one valve opening and holds it; it commands nothing while its prediction stays
// in the hold band; random set points and starts end within tolerance with a bounded number of
// openings; it is deterministic for a seed; the same law survives model errors without a limit
// cycle; in float it tracks as in double; sub-sample closing lands the same wherever the set
// point falls between two samples; the learned landing removes a model's error of the travel;
// braking brings a slow release into the band within the time of 2.2.1.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/controllers.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/bound.hpp"
#include "epclutch/sim/loop.hpp"
#include "epclutch/sim/metrics.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {

const std::string kDir = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/";

io::Scenario true_state(std::vector<std::string> overrides) {
  return app::load_scenario(kDir + "epclutch-predictive-true-state.toml", overrides);
}

struct Outcome {
  sim::SimulationResult result;
  sim::RunMetrics metrics;
  std::vector<sim::StepResponse> steps;
};

Outcome run(const io::Scenario& sc) {
  Outcome o;
  o.result = sim::simulate(sc.config);
  EXPECT_EQ(o.result.status, Status::Ok) << status_name(o.result.status) << " at " << o.result.fail_time;
  o.metrics = sim::run_metrics(sc.config, o.result);
  o.steps = sim::step_responses(sc.config.metrics, o.result.trace);
  return o;
}

//! Valve openings (a valve going from closed to open) in samples [a, b) of a trace.
long openings_in(const sim::Trace& t, std::size_t a, std::size_t b) {
  const auto& s = *t.column("u_supply");
  const auto& e = *t.column("u_exhaust");
  long n = 0;
  for (std::size_t k = std::max<std::size_t>(a, 1); k < b; ++k) n += (s[k] > 0 && s[k - 1] == 0) + (e[k] > 0 && e[k - 1] == 0);
  return n;
}

//! Where the move of the step at sample `from` lands: the position minus the set point once the
//! piston has come to a stop (|v| < 1 mm/s, from 30 ms after the step on).
double landing_error(const sim::Trace& t, std::size_t from) {
  const auto& y = *t.column("y_m");
  const auto& v = *t.column("v_m_s");
  const auto& r = *t.column("ref_m");
  std::size_t k = from + 30;
  while (k + 1 < y.size() && std::abs(v[k]) > 1e-3) ++k;
  return y[k] - r[from];
}

}  // namespace

// Sub-sample closing: a fast release moves about 0.25 mm per sample, so on whole samples where
// it lands depends on where the set point falls between two closings (up to the 0.2 mm of
// 2.2.1); with the last sample a PWM duty (3.19)/(3.20) the landing is the same for every set
// point (what is left is the prediction's own error, the same for all).
TEST(Predictive, SubSampleClosingLandsTheSameWhereverTheSetPointFallsBetweenSamples) {
  const auto spread = [&](const std::string& closing) {
    double lo = 1e9, hi = -1e9;
    for (double r : {7.9e-3, 7.95e-3, 8.0e-3, 8.05e-3, 8.1e-3, 8.15e-3}) {
      const auto sc = true_state({"sensors.position_noise_std_m=0", "sensors.position_noise_mean_m=0", "reference.kind=steps",
                                  "reference.steps=[[0.0, 0.02], [0.3, " + std::to_string(r) + "]]", "reference.length_s=0.7",
                                  "reference.repeat=1", "controller.model=\"plant\"", "controller.closing=\"" + closing + "\""});
      const auto res = sim::simulate(sc.config);
      EXPECT_EQ(res.status, Status::Ok);
      const double e = landing_error(res.trace, 300);
      lo = std::min(lo, e), hi = std::max(hi, e);
    }
    return hi - lo;
  };
  const double whole = spread("on-sample"), sub = spread("sub-sample");
  EXPECT_GT(whole, 0.1e-3);  // measured 0.17 mm
  EXPECT_LT(sub, 0.02e-3);   // measured 0.001 mm
}

// The learned landing: on a clutch whose exhaust passes 20 % less air than the controller's
// model says, every 20 -> 8 mm release stops 0.27 mm short (beyond the 0.2 mm of 2.2.1); with
// the learned landing the second release lands within 0.1 mm and every later one too, the gains
// bounded; without it each release stops as short as the first.
TEST(Predictive, TheLearnedLandingRemovesTheModelsErrorOfTheTravel) {
  const auto landings = [&](const std::string& rate) {
    const auto sc = true_state({"sensors.position_noise_std_m=0", "sensors.position_noise_mean_m=0", "reference.kind=steps",
                                "reference.steps=[[0.0, 0.02], [0.3, 0.008]]", "reference.length_s=0.8", "reference.repeat=6",
                                "controller.model=thesis-ch6", "plant.conductance_exhaust=2.6e-8", "controller.closing=\"sub-sample\"",
                                "controller.landing_rate=" + rate});
    const auto res = sim::simulate(sc.config);
    EXPECT_EQ(res.status, Status::Ok);
    std::vector<double> e;
    for (std::size_t k = 0; k < 6; ++k) e.push_back(landing_error(res.trace, 300 + 800 * k));
    return e;
  };
  const auto off = landings("0.0"), on = landings("1.0");
  for (std::size_t k = 0; k < off.size(); ++k) {
    SCOPED_TRACE("release " + std::to_string(k));
    EXPECT_GT(off[k], 0.2e-3);  // measured 0.27 mm every time
    if (k == 0) {
      EXPECT_NEAR(on[k], off[k], 1e-6);  // nothing learned yet
    } else {
      EXPECT_LT(std::abs(on[k]), 0.1e-3);  // measured 0.06 mm, the creep to rest
    }
  }
}

// Braking: on a clutch whose exhaust passes less air (cold, a narrow exhaust) a 20 -> 8 mm
// release closes late and coasts into the band after the 0.1 s of 2.2.1; with braking the
// exhaust stays open a little longer and a short supply pulse stops the piston, and every
// release enters the band within 0.1 s and stays there, with one opening of each valve (the
// true state and clutch model, so what is measured is the move, not the estimate).
TEST(Predictive, BrakingBringsASlowReleaseIntoTheBandWithinTheRequirementsTime) {
  struct Release {
    sim::StepResponse step;
    long openings = 0, supply_samples = 0;
  };
  const auto releases = [&](const std::string& brake) {
    const auto sc = true_state({"sensors.position_noise_std_m=0", "sensors.position_noise_mean_m=0", "reference.kind=steps",
                                "reference.steps=[[0.0, 0.02], [0.3, 0.008]]", "reference.length_s=0.8", "reference.repeat=3",
                                "controller.model=\"plant\"", "plant.conductance_exhaust=2.9e-8", "plant.temperature_k=250",
                                "controller.prediction_step_s=1e-3", "controller.budget_steps=4000", "controller.closing=\"sub-sample\"",
                                "controller.max_brake_s=" + brake});
    const auto o = run(sc);
    const auto& us = *o.result.trace.column("u_supply");
    std::vector<Release> out;
    for (const auto& st : o.steps) {
      if (std::abs(st.ref - 0.008) > 1e-9) continue;
      Release rel;
      rel.step = st;
      const auto a = static_cast<std::size_t>(std::lround(st.t_start * 1e3)), b = a + 500;
      rel.openings = openings_in(o.result.trace, a, b);
      for (std::size_t j = a; j < b; ++j) rel.supply_samples += us[j] > 0;
      out.push_back(rel);
    }
    return out;
  };
  const auto off = releases("0.0"), on = releases("0.014");
  ASSERT_EQ(off.size(), 3u);
  ASSERT_EQ(on.size(), 3u);
  for (std::size_t k = 0; k < off.size(); ++k) {
    SCOPED_TRACE("release " + std::to_string(k));
    const auto &a = off[k].step, &b = on[k].step;
    EXPECT_GT(a.reach_time, 0.1);  // measured 0.103 s: it misses 2.2.1
    EXPECT_EQ(off[k].supply_samples, 0);
    EXPECT_LE(b.reach_time, 0.098);  // measured 0.092-0.096 s
    EXPECT_LT(b.settle_time, a.settle_time - 0.004);  // and it stays in the band from then on
    EXPECT_LT(b.steady_error, 0.1e-3);
    EXPECT_EQ(on[k].openings, 2);  // the exhaust, then one supply pulse
    EXPECT_GE(on[k].supply_samples, 1);
    EXPECT_LE(on[k].supply_samples, 14);
  }
}

// On the controller's own model (no noise, no model error, the delays known): every step of the
// clutch sequence is reached within its tolerance and held, with at most one opening per step.
TEST(Predictive, OnItsOwnModelEveryStepIsReachedAndHeldWithOneOpening) {
  const auto sc = true_state({"sensors.position_noise_std_m=0", "sensors.position_noise_mean_m=0", "reference.repeat=4"});
  const auto o = run(sc);
  ASSERT_EQ(o.steps.size(), 24u);
  for (const auto& st : o.steps) {
    SCOPED_TRACE("step at " + std::to_string(st.t_start) + " s to " + std::to_string(st.ref * 1e3) + " mm");
    EXPECT_TRUE(st.reached);
    EXPECT_TRUE(st.settled);
    EXPECT_LT(st.steady_error, st.tolerance);
    if (st.in_zone) {
      EXPECT_LE(st.reach_time, 0.1);  // 2.2.1
    }
  }
  EXPECT_LE(o.result.valve_openings, static_cast<long>(o.steps.size()));
  EXPECT_GE(o.result.valve_openings, static_cast<long>(o.steps.size()) - 4);  // the steps to 0 mm: 4 of them may start at the stop
  // near the floor: only the delays and the coast to rest above it
  EXPECT_LT(o.metrics.floor_ratio.value(), 1.10);
}

// It commands nothing while the prediction stays within the hold band, and opens the right
// valve when it does not.
TEST(Predictive, CommandsNothingWhileThePredictionStaysInTheHoldBand) {
  const auto sc = true_state({});
  const auto& p = std::get<control::PredictiveControllerParams>(sc.config.controller);
  const plant::PlantState rest = sim::rest_state(sc.config.plant, 5e-3);
  ControlInput in;
  in.estimate.y = rest.y;
  in.estimate.p_a = rest.p_a;
  in.estimate.p_b = rest.p_b;
  in.y_measured = rest.y;
  const auto decide_at = [&](double ref, int samples) {
    control::PredictiveController c(p);
    std::vector<int> u;
    for (int k = 0; k < samples; ++k) {
      in.t = k * 1e-3;
      in.reference = ref;
      u.push_back(c.decide(in).u);
    }
    return u;
  };
  // at rest in equilibrium, the set point inside the band: never a command
  for (double d : {0.0, 0.5 * p.settings.band, -0.9 * p.settings.band}) {
    const auto u = decide_at(5e-3 + d, 300);
    EXPECT_TRUE(std::all_of(u.begin(), u.end(), [](int v) { return v == 0; })) << d;
  }
  // beyond it, the valve towards the set point, at once
  EXPECT_EQ(decide_at(5.5e-3, 1).front(), 1);
  EXPECT_EQ(decide_at(4.5e-3, 1).front(), -1);
  // in the loop: a set point the piston rests on (the end stop at 0 mm) for 2 s: no opening
  const auto still = run(true_state({"reference.kind=steps", "reference.steps=[[0.0, 0.0]]", "reference.length_s=2.0",
                                     "simulation.duration_s=2.0"}));
  EXPECT_EQ(still.result.valve_openings, 0);
  EXPECT_EQ(still.result.input_switches, 0);
}

// Random set points and starts: the position ends within tolerance, the openings per step are bounded.
RC_GTEST_PROP(Predictive, RandomSetPointsEndWithinToleranceWithBoundedOpenings, ()) {
  const double y0 = *rc::gen::inRange(0, 200) * 0.1e-3;  // 0 .. 19.9 mm
  const double r = *rc::gen::inRange(10, 210) * 0.1e-3;   // 1 .. 20.9 mm
  RC_PRE(std::abs(r - y0) > 0.5e-3);
  const std::string steps = "reference.steps=[[0.0, " + std::to_string(y0) + "], [0.5, " + std::to_string(r) + "]]";
  const auto sc = true_state({"sensors.position_noise_std_m=0", "sensors.position_noise_mean_m=0", "reference.kind=steps", steps,
                              "reference.length_s=1.2", "reference.repeat=1"});
  const auto res = sim::simulate(sc.config);
  RC_ASSERT(res.status == Status::Ok);
  const auto& y = *res.trace.column("y_m");
  const double tol = (r >= sc.config.metrics.engage_zone_low && r <= sc.config.metrics.engage_zone_high) ? sc.config.metrics.tolerance_engage
                                                                                                           : sc.config.metrics.tolerance_other;
  RC_ASSERT(std::abs(y.back() - r) <= tol);
  const long per_step_bound = 3;  // a set point where chamber B creeps on past the horizon takes a correction pair
  RC_ASSERT(res.valve_openings <= 2 * per_step_bound);
  // the second step's own openings
  RC_ASSERT(openings_in(res.trace, 500, y.size()) <= per_step_bound);
}

// Deterministic for a seed: the same run twice is the same trace; another seed is another run.
TEST(Predictive, DeterministicForASeed) {
  const auto a = sim::simulate(app::load_scenario(kDir + "epclutch-predictive-observer.toml", {"reference.repeat=2"}).config);
  const auto b = sim::simulate(app::load_scenario(kDir + "epclutch-predictive-observer.toml", {"reference.repeat=2"}).config);
  const auto c = sim::simulate(app::load_scenario(kDir + "epclutch-predictive-observer.toml", {"reference.repeat=2"}, 2).config);
  EXPECT_EQ(a.trace.columns, b.trace.columns);
  EXPECT_EQ(a.valve_openings, b.valve_openings);
  EXPECT_NE(a.trace.columns, c.trace.columns);
}

// The same law, unchanged (its model stays Table 6.1 with the 6.1.1 delays), on a lower supply,
// valve delays 50 % longer than its model's, coloured noise and another reference with the true
// state, and on a worn clutch with the adaptive gradient observer (a load 30 % heavier than its
// model's is what adaptation is for): near the floor, at most three openings per step, and never
// a limit cycle (every hold settles within its tolerance, with at most four openings once two
// sequences have passed).
TEST(Predictive, TheSameLawSurvivesModelErrorsWithoutALimitCycle) {
  const std::vector<std::string> model = {"controller.model=thesis-ch6", "controller.supply_delay_s=0.002",
                                          "controller.exhaust_delay_s=0.0035", "reference.repeat=8"};
  struct Case {
    std::string name, scenario;
    std::vector<std::string> overrides;
    double floor_ratio;
    bool every_hold_settles = true;
  };
  const std::vector<Case> cases = {
      {"lower supply", "epclutch-predictive-true-state.toml", {"plant.supply_pressure_pa=8e5"}, 1.20},
      {"slower valves", "epclutch-predictive-true-state.toml", {"valves.supply_delay_s=0.003", "valves.exhaust_delay_s=0.00525"}, 1.20},
      {"coloured noise", "epclutch-predictive-true-state.toml", {"sensors.position_noise_correlation_s=0.005"}, 1.20},
      {"another reference", "epclutch-predictive-true-state.toml",
       {"reference.kind=steps", "reference.steps=[[0.0, 0.0], [0.3, 0.012], [0.9, 0.004], [1.5, 0.015], [2.1, 0.007], [2.6, 0.0]]",
        "reference.length_s=3.0"},
       1.20},
      // measured 1.28: the 1.20 of the target is missed (docs/thesis-comparison.md)
      // and the 8 mm holds (0.3 s) end outside their 0.2 mm while theta_hat is still wrong there
      {"worn clutch, gradient observer", "epclutch-predictive-gradient.toml", {"plant.theta=[3.9, 7.8]", "observer.model=thesis-ch6"}, 1.35,
       false},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    auto overrides = model;
    overrides.insert(overrides.end(), c.overrides.begin(), c.overrides.end());
    const auto o = run(app::load_scenario(kDir + c.scenario, overrides));
    ASSERT_FALSE(o.steps.empty());
    EXPECT_LE(o.metrics.floor_ratio.value(), c.floor_ratio);
    EXPECT_LE(o.result.valve_openings, 3 * static_cast<long>(o.steps.size()));
    for (const auto& st : o.steps) {
      const auto a = static_cast<std::size_t>(std::lround(st.t_start / 1e-3));
      const auto b = std::min(static_cast<std::size_t>(std::lround(st.t_end / 1e-3)), o.result.trace.rows());
      if (st.t_start >= 5.0) {  // after two sequences (an adaptive observer's first transient)
        EXPECT_LE(openings_in(o.result.trace, a, b), 4) << "the hold at " << st.t_start << " s";
      }
      if (c.every_hold_settles) {
        EXPECT_TRUE(st.settled) << "the hold at " << st.t_start << " s";
      }
    }
  }
}

// The float build (single-precision ECU) tracks as the double one in the loop with the full-order observer.
TEST(Predictive, InFloatItTracksAsInDouble) {
  const auto sc = app::load_scenario(kDir + "epclutch-predictive-observer.toml", {"reference.repeat=4"});
  const auto& ep = std::get<estimation::FullOrderObserverParams>(sc.config.estimator);
  const auto& cp = std::get<control::PredictiveControllerParams>(sc.config.controller);
  const auto mean_error = [&](auto* tag) {
    using Loop = std::remove_pointer_t<decltype(tag)>;
    sim::Trace trace;
    sim::TraceRecorder rec(trace);
    Loop loop(sc.config, ep, cp, rec);
    while (loop.step()) {
    }
    EXPECT_EQ(loop.failure().status, Status::Ok);
    const auto& y = *trace.column("y_m");
    const auto& r = *trace.column("ref_m");
    double sum = 0.0;
    for (std::size_t k = 0; k < y.size(); ++k) sum += std::abs(y[k] - r[k]);
    return std::pair{sum / static_cast<double>(y.size()), loop.driver().valve_openings()};
  };
  const auto [ed, od] = mean_error(static_cast<sim::Loop<estimation::FullOrderObserver, control::PredictiveController, sim::TraceRecorder>*>(nullptr));
  const auto [ef, of] = mean_error(static_cast<sim::Loop<estimation::FullOrderObserverF, control::PredictiveControllerF, sim::TraceRecorder>*>(nullptr));
  EXPECT_NEAR(ef, ed, 0.05 * ed);
  EXPECT_LE(of, od * 3 / 2 + 10);
}
