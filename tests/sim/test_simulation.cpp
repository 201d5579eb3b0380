// SPDX-License-Identifier: Apache-2.0
// The loop: determinism, the valve delay seen in the loop, the reference generator, and the
// done-when check of the foundation issue (a 1.2 s replay with thesis-ch6 is physically sound).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/plant/presets.hpp"
#include "epclutch/sim/metrics.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {
sim::SimulationConfig validation_run() {
  sim::SimulationConfig c;
  c.plant = *plant::plant_preset("thesis-ch6");
  control::OpenLoopParams ol;
  ol.commands = io::read_commands(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/data/thesis-ch6-validation-commands.csv");
  c.duration = ol.commands.end();
  c.controller = ol;
  return c;
}
}  // namespace

TEST(Simulation, ReplayOfTheValidationProfileIsPhysicallySound) {
  const auto c = validation_run();
  const auto r = sim::simulate(c);
  ASSERT_EQ(r.status, Status::Ok);
  ASSERT_EQ(r.trace.rows(), 1201u);
  const double p0 = c.plant.chamber.ambient_pressure, ps = c.plant.flow.supply_pressure;
  const auto& pa = *r.trace.column("p_a_pa");
  const auto& y = *r.trace.column("y_m");
  double ymax = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_GE(pa[i], 0.9 * p0) << i;
    ASSERT_LE(pa[i], ps) << i;
    ASSERT_GE(y[i], 0.0);
    ASSERT_LE(y[i], c.plant.stroke);
    ymax = std::max(ymax, y[i]);
  }
  EXPECT_GT(ymax, 5e-3) << "the profile crosses the engagement zone";
  EXPECT_LT(y.back(), 0.5e-3) << "and vents back to engaged";
}

TEST(Simulation, SameSeedSameTraceDifferentSeedDifferentNoise) {
  auto c = validation_run();
  c.seed = 5;
  const auto a = sim::simulate(c), b = sim::simulate(c);
  c.seed = 6;
  const auto d = sim::simulate(c);
  ASSERT_EQ(a.trace.names, b.trace.names);
  for (std::size_t k = 0; k < a.trace.columns.size(); ++k) EXPECT_EQ(a.trace.columns[k], b.trace.columns[k]) << a.trace.names[k];
  EXPECT_NE(*a.trace.column("y_meas_m"), *d.trace.column("y_meas_m"));
  EXPECT_EQ(*a.trace.column("y_m"), *d.trace.column("y_m"));  // noise does not feed back in open loop
}

TEST(Simulation, SupplyDelayIsSeenInThePressure) {
  sim::SimulationConfig c;
  c.plant = *plant::plant_preset("thesis-ch6");
  control::OpenLoopParams ol;
  ol.commands.period = 1e-3;
  for (int k = 0; k < 20; ++k) {
    ol.commands.times.push_back(k * 1e-3);
    ol.commands.duties.push_back({k >= 5 ? 1.0 : 0.0, 0.0});
  }
  c.controller = ol;
  c.duration = 0.02;
  const auto r = sim::simulate(c);
  const auto& pa = *r.trace.column("p_a_pa");
  EXPECT_EQ(pa[7], c.plant.chamber.ambient_pressure);  // commanded at 5 ms, arrives at 7 ms
  EXPECT_GT(pa[8], c.plant.chamber.ambient_pressure);
}

TEST(Reference, ClutchSequenceOfTheContract) {
  const auto r = sim::ReferenceProfile::clutch_sequence(2);
  EXPECT_EQ(r.duration(), 5.0);
  EXPECT_EQ(r.value_at(0.1), 0.0);
  EXPECT_EQ(r.value_at(0.2), 20e-3);
  EXPECT_EQ(r.value_at(0.69), 20e-3);
  EXPECT_EQ(r.value_at(0.7), 8e-3);
  EXPECT_EQ(r.value_at(1.0), 6.5e-3);
  EXPECT_EQ(r.value_at(1.3), 5e-3);
  EXPECT_EQ(r.value_at(1.6), 3.5e-3);
  EXPECT_EQ(r.value_at(1.9), 0.0);
  EXPECT_EQ(r.value_at(2.7), 20e-3);  // second cycle
  EXPECT_EQ(r.value_at(4.4), 0.0);
}

TEST(Metrics, PositionErrorAndCountsOnAHandMadeTrace) {
  sim::SimulationResult r;
  r.trace.names = {"t_s", "ref_m", "y_m"};
  r.trace.columns = {{0.0, 0.001, 0.002, 0.003}, {0.0, 1e-3, 1e-3, 1e-3}, {0.0, 0.0, 0.5e-3, 1.5e-3}};
  r.input_switches = 3;
  r.valve_openings = 2;
  r.wall_time = 0.001;
  const auto m = sim::compute_metrics({}, r);
  EXPECT_DOUBLE_EQ(m.mean_abs_position_error_m.value(), (0 + 1e-3 + 0.5e-3 + 0.5e-3) / 4);
  EXPECT_DOUBLE_EQ(m.max_abs_position_error_m.value(), 1e-3);
  EXPECT_EQ(m.samples, 4);
  EXPECT_EQ(m.input_switches, 3);
  EXPECT_DOUBLE_EQ(m.realtime_factor, 3.0);
}

namespace {
// A trace with a reference step at 0.1 s from 0 to 5 mm (engagement zone) and one at 0.4 s to
// 20 mm, sampled at 10 ms, with y made by hand.
sim::SimulationResult hand_made() {
  sim::SimulationResult r;
  r.trace.names = {"t_s", "ref_m", "y_m", "mode"};
  r.trace.columns.resize(4);
  for (int k = 0; k < 70; ++k) {
    const double t = k * 0.01;
    const double ref = t < 0.1 - 1e-12 ? 0.0 : (t < 0.4 - 1e-12 ? 5e-3 : 20e-3);
    double y = 0.0;
    if (t >= 0.1 - 1e-12 && t < 0.4 - 1e-12) y = t < 0.15 - 1e-12 ? 2e-3 : (t < 0.2 - 1e-12 ? 4.9e-3 : (t < 0.25 - 1e-12 ? 5.5e-3 : 5.05e-3));
    if (t >= 0.4 - 1e-12) y = t < 0.6 - 1e-12 ? 19e-3 : 19.7e-3;  // reaches at 0.6 s, stays
    r.trace.columns[0].push_back(t);
    r.trace.columns[1].push_back(ref);
    r.trace.columns[2].push_back(y);
    r.trace.columns[3].push_back(k < 20 ? 2.0 : (k < 30 ? 0.0 : (k < 40 ? 1.0 : 2.0)));
  }
  return r;
}
}  // namespace

TEST(Metrics, StepResponsesOfAHandMadeTrace) {
  const auto steps = sim::step_responses({}, hand_made().trace);
  ASSERT_EQ(steps.size(), 2u);
  // step 1 (5 mm, in zone, tolerance 0.2 mm): within band from 0.15 s, out at 0.20-0.24, back at 0.25
  EXPECT_TRUE(steps[0].in_zone);
  EXPECT_TRUE(steps[0].reached);
  EXPECT_NEAR(steps[0].reach_time, 0.05, 1e-12);
  EXPECT_TRUE(steps[0].settled);
  EXPECT_NEAR(steps[0].settle_time, 0.15, 1e-12);
  EXPECT_NEAR(steps[0].steady_error, 0.05e-3, 1e-12);  // last 100 ms at 5.05 mm
  // step 2 (20 mm, tolerance 0.5 mm): reached at 0.6 s (0.2 s after the change), settled
  EXPECT_FALSE(steps[1].in_zone);
  EXPECT_NEAR(steps[1].reach_time, 0.2, 1e-12);
  EXPECT_NEAR(steps[1].settle_time, 0.2, 1e-12);
}

TEST(Metrics, CountsAndShares) {
  auto r = hand_made();
  r.input_switches = 7;
  r.valve_openings = 4;
  const auto m = sim::compute_metrics({}, r);
  EXPECT_EQ(m.steps.value(), 2);
  EXPECT_EQ(m.unsettled_steps.value(), 0);
  EXPECT_NEAR(m.reach_time_mean_s.value(), 0.125, 1e-12);
  EXPECT_NEAR(m.reach_time_max_s.value(), 0.2, 1e-12);
  EXPECT_NEAR(m.steady_state_error_mean_m.value(), 0.05e-3, 1e-12);
  EXPECT_EQ(m.engagement_steps_meeting_requirement.value(), 1.0);
  EXPECT_EQ(m.controller_switches.value(), 2);  // global -> (off) -> local -> global
  // an unsettled step: keep the last 20 mm samples outside the band
  auto u = hand_made();
  u.trace.columns[2].back() = 18e-3;
  const auto mu = sim::compute_metrics({}, u);
  EXPECT_EQ(mu.unsettled_steps.value(), 1);
  EXPECT_NEAR(mu.settle_time_mean_s.value(), 0.15, 1e-12);  // only the settled step is averaged
}

// The recorder policies: keeping only the metrics' columns (campaigns) gives the same metrics as
// the full trace, from fewer columns.
TEST(Simulation, MetricsOnlyRecordingGivesTheSameMetrics) {
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                    {"controller.epsilon=1.2e-6", "reference.repeat=4"});
  const auto full = sim::simulate(sc.config);
  const auto lean = sim::simulate(sc.config, {}, sim::Recording::MetricsOnly);
  ASSERT_EQ(full.status, Status::Ok);
  ASSERT_EQ(lean.status, Status::Ok);
  EXPECT_LE(2 * lean.trace.names.size(), full.trace.names.size()) << "at most half the columns";
  EXPECT_EQ(lean.trace.rows(), full.trace.rows());
  const auto a = sim::compute_metrics(sc.config.metrics, full).record();
  const auto b = sim::compute_metrics(sc.config.metrics, lean).record();
  int compared = 0;
  for (const auto& [key, value] : a.items) {
    if (key == "wall_time_s" || key == "realtime_factor") continue;
    const auto* other = b.find(key);
    ASSERT_NE(other, nullptr) << key;
    EXPECT_EQ(value, *other) << key;
    ++compared;
  }
  EXPECT_GT(compared, 15);
  EXPECT_EQ(a.items.size(), b.items.size());
}

// The work budget is known before the run: the estimated columns and samples are the run's, and a
// run that cannot fit in the given memory is refused with the numbers, before any work.
TEST(Budget, TheEstimateIsTheRunAndTooLargeIsRefusedUpFront) {
  const std::string dir = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/";
  for (const char* name : {"thesis-ch4-pd-pwm.toml", "thesis-ch6-observer-dual-mode.toml", "epclutch-predictive-ekf.toml",
                           "thesis-ch6-pressure-sensor.toml", "faults/sensor-spike.toml"}) {
    SCOPED_TRACE(name);
    const io::Scenario s = app::load_scenario(dir + name, {"simulation.duration_s=0.5"});
    const sim::RunCost c = sim::estimate_cost(s.config);
    const auto full = sim::simulate(s.config);
    const auto lean = sim::simulate(s.config, {}, sim::Recording::MetricsOnly);
    EXPECT_EQ(c.columns, static_cast<int>(full.trace.names.size()));
    EXPECT_EQ(c.metrics_columns, static_cast<int>(lean.trace.names.size()));
    EXPECT_EQ(c.samples, static_cast<long>(full.trace.rows()));
    EXPECT_DOUBLE_EQ(c.plant_steps, static_cast<double>(c.samples - 1) * sim::steps_per_sample(s.config));
    EXPECT_NO_THROW(app::check_budget(s, sim::Recording::Trace, 1e12));
    // 0.5 s x 1 kHz x ~20 columns is ~0.2 MB: refused with 100 kB, taken metrics-only with 1 MB
    try {
      app::check_budget(s, sim::Recording::Trace, 1e5);
      ADD_FAILURE() << "no refusal";
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.key(), "simulation.duration_s");
      EXPECT_NE(e.message().find(std::to_string(c.columns) + " columns"), std::string::npos) << e.message();
      EXPECT_NE(e.message().find("100 kB is available"), std::string::npos) << e.message();
    }
    EXPECT_NO_THROW(app::check_budget(s, sim::Recording::MetricsOnly, 1e6));
  }
}

// The metrics are structs walked into the record: each walks every key once, the record of a run
// holds the present ones in the walk's order, and every key is in docs/metrics.md.
TEST(Metrics, EveryKeyIsDocumented) {
  std::ifstream in(std::string(EPCLUTCH_SOURCE_DIR) + "/docs/metrics.md");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  ASSERT_FALSE(doc.empty());
  auto keys_of = [](const auto& m) {
    std::vector<std::string> keys;
    m.walk([&](const char* key, const sim::MetricValue*) { keys.emplace_back(key); });
    return keys;
  };
  const auto run_keys = keys_of(sim::RunMetrics{});
  const auto observe_keys = keys_of(sim::ObserveMetrics{});
  EXPECT_GE(run_keys.size(), 27u);
  EXPECT_GE(observe_keys.size(), 13u);
  for (const auto* keys : {&run_keys, &observe_keys}) {
    for (std::size_t i = 0; i < keys->size(); ++i) {
      const std::string& k = (*keys)[i];
      EXPECT_NE(doc.find("| `" + k + "` |"), std::string::npos) << k << " is not in docs/metrics.md";
      for (std::size_t j = 0; j < i; ++j) EXPECT_NE((*keys)[j], k) << "walked twice";
    }
  }
  // a run with a reference, an observer and faults: its record is the walk's present keys, in order
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/faults/supply-6-bar.toml", {"reference.repeat=1"});
  const auto m = sim::run_metrics(sc.config, app::run_checked(sc));
  const auto record = m.record();
  std::size_t at = 0;
  for (const auto& [key, value] : record.items) {
    while (at < run_keys.size() && run_keys[at] != key) ++at;
    ASSERT_LT(at, run_keys.size()) << key << " out of the walk's order";
  }
  for (const char* k : {"floor_ratio", "theta_hat_final", "fault_detection_delay_s", "engagement_steps_meeting_requirement"}) {
    EXPECT_NE(record.find(k), nullptr) << k;
  }
  EXPECT_EQ(record.number("floor_ratio"), m.floor_ratio.value());
  EXPECT_EQ(record.number("valve_openings"), static_cast<double>(m.valve_openings));
}
