// SPDX-License-Identifier: Apache-2.0
// The campaign runner: a run is its scenario run alone, bit for bit; threads, order and resuming
// change nothing in runs.csv; failures are rows; the floor is computed once per plant.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "epclutch/app/campaign.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/sim/metrics.hpp"
#include "epclutch/sim/sampler.hpp"

using namespace epclutch;

namespace {
const std::string kFile = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/campaigns/test.toml";

// 2 s runs of the main job's two designs on clutches of varied wear, supply and valve delay
const std::string kCampaign = R"(base = "../thesis-ch6-observer-dual-mode.toml"
runs = 6
seed = 3
[vary]
"plant.theta" = { dist = "uniform", low = [2.4, 5.0], high = [4.0, 7.5] }
"plant.supply_pressure_pa" = { dist = "normal", mean = 9.0e5, std = 0.3e5, low = 8.0e5, high = 10.0e5 }
"valves.supply_delay_s" = { values = [0.002, 0.003] }
[[compare]]
name = "thesis"
set = ["simulation.duration_s=2.0"]
[[compare]]
name = "ours"
base = "../epclutch-predictive-ekf.toml"
set = ["simulation.duration_s=2.0"]
)";

app::CampaignRunner runner(const std::string& text = kCampaign, const std::vector<std::string>& sets = {}) {
  return app::CampaignRunner(io::read_campaign_text(text, kFile, sets));
}

//! The KEY=VALUE arguments of a reproduce command, and its seed.
std::pair<std::vector<std::string>, std::uint64_t> parse_command(const std::string& cmd) {
  std::vector<std::string> sets;
  std::uint64_t seed = 0;
  for (std::size_t at = cmd.find("--set "); at != std::string::npos; at = cmd.find("--set ", at + 1)) {
    std::size_t b = at + 6;
    std::string v;
    if (cmd[b] == '\'') {
      const auto e = cmd.find('\'', b + 1);
      v = cmd.substr(b + 1, e - b - 1);
    } else {
      v = cmd.substr(b, cmd.find(' ', b) - b);
    }
    sets.push_back(v);
  }
  const auto s = cmd.find("--seed ");
  seed = std::stoull(cmd.substr(s + 7));
  return {sets, seed};
}
}  // namespace

TEST(CampaignRunner, ARunIsItsReproduceCommandBitForBit) {
  const auto r = runner();
  const auto& c = r.campaign();
  for (long task : {0L, 3L, 11L}) {
    SCOPED_TRACE(task);
    const app::CampaignRow row = r.run(task);
    ASSERT_EQ(row.status, "ok") << row.reason;
    const std::string cmd = c.reproduce_command(row.config, row.run, row.values, "out");
    const auto [sets, seed] = parse_command(cmd);
    EXPECT_EQ(seed, row.seed);
    // what `epclutch simulate BASE --set ... --seed S` runs
    const io::Scenario s = app::load_scenario(c.configurations[static_cast<std::size_t>(row.config)].base, sets, seed);
    const sim::Metrics m = sim::run_metrics(s.config, app::run_checked(s)).record();
    for (const auto& [name, v] : row.metrics) {
      if (name.find("_per_step") != std::string::npos || name.rfind("theta_hat_final_", 0) == 0) continue;
      EXPECT_EQ(m.number(name), v) << name;
    }
    const auto& theta = std::get<std::vector<double>>(*m.find("theta_hat_final"));
    for (const auto& [name, v] : row.metrics) {
      if (name.rfind("theta_hat_final_", 0) == 0) {
        EXPECT_EQ(theta.at(std::stoul(name.substr(16)) - 1), v) << name;
      }
    }
  }
}

TEST(CampaignRunner, ThreadsAndOrderGiveTheSameRunsCsvAndTheFloorIsSharedByConfigurations) {
  const auto one = runner();
  app::CampaignRunOptions o;
  o.jobs = 1;
  const std::string serial = app::runs_csv(one.campaign(), app::run_campaign(one, {}, o));
  // the floor depends on the plant and reference: once per run, shared by both configurations
  EXPECT_EQ(one.cache_misses().first, 6);
  // the ECU's nominal models (observer.model and its two delays; the dual-mode controller's own
  // theta) for both, and the calibration (epsilon = "auto") once, for the dual-mode configuration
  EXPECT_EQ(one.campaign().configurations[0].resolved.size(), 5U);
  EXPECT_EQ(one.campaign().configurations[0].resolved.back().rfind("controller.epsilon=", 0), 0U);
  EXPECT_EQ(one.campaign().configurations[1].resolved.size(), 3U);
  const auto three = runner();
  o.jobs = 3;
  EXPECT_EQ(app::runs_csv(three.campaign(), app::run_campaign(three, {}, o)), serial);
  // 12 rows + header, every run of every configuration
  EXPECT_EQ(std::count(serial.begin(), serial.end(), '\n'), 13);
  // tasks run one by one in reverse order (an executor's order) give the same rows
  std::vector<app::CampaignRow> rows;
  for (long t = one.tasks(); t-- > 0;) rows.push_back(one.run(t));
  EXPECT_EQ(app::runs_csv(one.campaign(), rows), serial);
}

TEST(CampaignRunner, BatchedRunsGiveTheSameRunsCsvForEveryBatchAndResumeAndFailure) {
  const auto one = runner();
  app::CampaignRunOptions o;
  o.jobs = 1;
  const auto serial_rows = app::run_campaign(one, {}, o);
  const std::string serial = app::runs_csv(one.campaign(), serial_rows);
  for (const int batch : {2, 4, 8}) {
    for (const int jobs : {1, 2}) {
      SCOPED_TRACE(testing::Message() << "batch " << batch << ", jobs " << jobs);
      const auto r = runner();
      o.batch = batch;
      o.jobs = jobs;
      EXPECT_EQ(app::runs_csv(r.campaign(), app::run_campaign(r, {}, o)), serial);
    }
  }
  // resumed with every third row done: the batches are made of what is left
  std::vector<app::CampaignRow> partial;
  for (std::size_t i = 0; i < serial_rows.size(); i += 3) partial.push_back(serial_rows[i]);
  const auto fresh = runner();
  o.batch = 3;
  EXPECT_EQ(app::runs_csv(fresh.campaign(), app::run_campaign(fresh, partial, o)), serial);
  // run_batch of tasks of both configurations, in any order, gives run()'s rows
  const std::vector<long> tasks = {11, 0, 2, 7, 4};
  const auto rows = one.run_batch(tasks);
  ASSERT_EQ(rows.size(), tasks.size());
  std::vector<app::CampaignRow> alone;
  for (const long t : tasks) alone.push_back(one.run(t));
  EXPECT_EQ(app::runs_csv(one.campaign(), rows), app::runs_csv(one.campaign(), alone));
  // a failing run inside a batch is its row, and the other lanes go on
  const std::string text = R"(base = "../thesis-ch6-observer-dual-mode.toml"
runs = 6
[vary]
"observer.l_v" = { values = [2000.0, 1e8] }
"plant.theta" = { dist = "uniform", low = [2.4, 5.0], high = [4.0, 7.5] }
[[compare]]
name = "observer"
set = ["simulation.duration_s=0.5"]
)";
  const auto f1 = runner(text);
  o.batch = 1;
  const std::string failing = app::runs_csv(f1.campaign(), app::run_campaign(f1, {}, o));
  EXPECT_NE(failing.find("failed"), std::string::npos);
  const auto f6 = runner(text);
  o.batch = 6;
  EXPECT_EQ(app::runs_csv(f6.campaign(), app::run_campaign(f6, {}, o)), failing);
}

TEST(CampaignRunner, ResumingFromAPartialRunsCsvGivesTheUninterruptedOne) {
  const auto r = runner();
  app::CampaignRunOptions o;
  o.jobs = 2;
  const auto all = app::run_campaign(r, {}, o);
  const std::string full = app::runs_csv(r.campaign(), all);
  // a campaign stopped with every third task done, in any order
  std::vector<app::CampaignRow> partial;
  for (std::size_t i = 0; i < all.size(); i += 3) partial.push_back(all[i]);
  const std::string stopped = app::runs_csv(r.campaign(), partial);
  const auto back = app::parse_runs_csv(r.campaign(), stopped, "runs.csv");
  ASSERT_EQ(back.size(), partial.size());
  EXPECT_EQ(app::runs_csv(r.campaign(), back), stopped);
  const auto fresh = runner();
  EXPECT_EQ(app::runs_csv(fresh.campaign(), app::run_campaign(fresh, back, o)), full);
  // a stop flag already set runs nothing more
  std::atomic<int> stop{2};
  o.stop = &stop;
  EXPECT_EQ(app::run_campaign(fresh, back, o).size(), back.size());
  // another campaign's rows are refused
  const auto other = runner(kCampaign, {"seed=4"});
  EXPECT_THROW((void)app::parse_runs_csv(other.campaign(), stopped, "runs.csv"), io::InputError);
}

TEST(CampaignRunner, AFailedRunIsARowWithItsReasonAndTheCampaignGoesOn) {
  const std::string text = R"(base = "../thesis-ch6-observer-dual-mode.toml"
runs = 4
[vary]
"observer.l_v" = { values = [2000.0, 1e8] }
[[compare]]
name = "observer"
set = ["simulation.duration_s=0.5"]
)";
  const auto r = runner(text);
  app::CampaignRunOptions o;
  o.jobs = 2;
  const auto rows = app::run_campaign(r, {}, o);
  ASSERT_EQ(rows.size(), 4U);
  for (const auto& row : rows) {
    EXPECT_EQ(row.status, row.run % 2 == 0 ? "ok" : "failed") << row.run;
    if (row.status == "failed") {
      EXPECT_EQ(row.reason, "non-finite state in the observer");
    }
  }
  const auto j = nlohmann::json::parse(app::summary_json(r.campaign(), rows, true, 5, 0.0));
  const auto& conf = j["configurations"][0];
  EXPECT_EQ(conf["failed"], 2);
  EXPECT_EQ(conf["failures_by_reason"]["non-finite state in the observer"], 2);
  EXPECT_EQ(conf["finished"], 2);
  EXPECT_EQ(conf["failed_runs"].size(), 2U);
  EXPECT_NE(conf["failed_runs"][0]["command"].get<std::string>().find("observer.l_v=1e+08"), std::string::npos);
}

TEST(CampaignRunner, SummaryStatisticsAreThoseOfTheRows) {
  const auto r = runner();
  app::CampaignRunOptions o;
  o.jobs = 2;
  const auto rows = app::run_campaign(r, {}, o);
  const auto j = nlohmann::json::parse(app::summary_json(r.campaign(), rows, true, 3, 0.0));
  for (int k = 0; k < 2; ++k) {
    std::vector<double> fr;
    long meeting = 0;
    for (const auto& row : rows) {
      if (row.config != k) continue;
      for (const auto& [n, v] : row.metrics) {
        if (n == "floor_ratio") fr.push_back(v);
        if (n == "engagement_steps_meeting_requirement" && v >= 1.0) ++meeting;
      }
    }
    std::sort(fr.begin(), fr.end());
    const auto& m = j["configurations"][k]["metrics"]["floor_ratio"];
    double mean = 0.0;
    for (double x : fr) mean += x / static_cast<double>(fr.size());
    EXPECT_NEAR(m["mean"].get<double>(), mean, 1e-12);
    EXPECT_EQ(m["max"].get<double>(), fr.back());
    EXPECT_EQ(m["min"].get<double>(), fr.front());
    // 6 values: the median halfway between the 3rd and 4th, P95 at 4.75 of 5 intervals
    EXPECT_NEAR(m["p50"].get<double>(), 0.5 * (fr[2] + fr[3]), 1e-15);
    EXPECT_NEAR(m["p95"].get<double>(), fr[4] + 0.75 * (fr[5] - fr[4]), 1e-15);
    EXPECT_NEAR(j["configurations"][k]["share_meeting_2_2_1_on_every_engagement_step"].get<double>(), static_cast<double>(meeting) / 6.0, 1e-15);
    // the worst runs, largest floor ratio first
    const auto& w = j["configurations"][k]["worst"];
    ASSERT_EQ(w.size(), 3U);
    EXPECT_EQ(w[0]["floor_ratio"].get<double>(), fr.back());
    EXPECT_GE(w[1]["floor_ratio"].get<double>(), w[2]["floor_ratio"].get<double>());
  }
}

TEST(CampaignRunner, AnInvalidSampledValueIsRefusedBeforeAnyRunNamingTheKey) {
  // a normal supply pressure that reaches below the ambient one for some runs
  const std::string text = R"(base = "../thesis-ch6-observer-dual-mode.toml"
runs = 50
[vary]
"plant.mass_kg" = { dist = "uniform", low = 9.0, high = 11.0 }
"valves.exhaust_delay_s" = { dist = "uniform", low = 0.09, high = 0.2 }
)";
  try {
    (void)runner(text);
    FAIL() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.file(), kFile);
    EXPECT_EQ(e.key(), "valves.exhaust_delay_s");
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(e.message().find("run "), std::string::npos) << e.message();
  }
  // a distribution on a string key: the scenario's own message, at the [vary] line
  try {
    (void)runner("base = \"../thesis-ch6-observer-dual-mode.toml\"\nruns = 2\n[vary]\n\"plant.preset\" = { dist = \"uniform\", low = 1.0, high = 2.0 }\n");
    FAIL() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.key(), "plant.preset");
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(e.message().find("must be a string"), std::string::npos) << e.message();
  }
}

// The headline share of engagement steps meeting 2.2.1 counts a failed run and a run that lost
// track (floor ratio above 2) as meeting none; the finished runs' own figure stands beside it,
// and both kinds are counted and listed. Rows made by hand: a design that fails on a third of the
// fleet must not look better than one that never fails.
TEST(CampaignRunner, TheHeadlineShareCountsFailedAndLostRunsAsZero) {
  const auto r = runner();
  auto row = [](int config, long run, const char* status, double share, double floor_ratio) {
    app::CampaignRow x;
    x.config = config;
    x.run = run;
    x.values = {{3.0, 6.0}, {9.0e5}, {0.002}};
    x.status = status;
    if (std::string(status) == "ok") x.metrics = {{"engagement_steps_meeting_requirement", share}, {"floor_ratio", floor_ratio}};
    else x.reason = "non-finite state";
    return x;
  };
  const std::vector<app::CampaignRow> rows = {row(0, 0, "ok", 0.5, 1.1), row(0, 1, "failed", 0, 0), row(0, 2, "ok", 1.0, 3.0),
                                              row(1, 0, "ok", 0.8, 1.1), row(1, 1, "ok", 0.8, 1.2), row(1, 2, "ok", 0.8, 1.3)};
  auto with_loss = rows;
  with_loss.back().metrics.emplace_back("longest_estimate_loss_s", 0.6);  // the estimate 5 mm off for 0.6 s
  const auto j = nlohmann::json::parse(app::summary_json(r.campaign(), rows, true, 3, 0.0));
  const auto jl = nlohmann::json::parse(app::summary_json(r.campaign(), with_loss, true, 3, 0.0));
  EXPECT_EQ(jl["configurations"][1]["lost_track"].get<long>(), 1);
  EXPECT_NEAR(jl["configurations"][1]["engagement_steps_meeting_2_2_1"].get<double>(), 1.6 / 3.0, 1e-15);
  const auto& a = j["configurations"][0];
  EXPECT_NEAR(a["engagement_steps_meeting_2_2_1"].get<double>(), 0.5 / 3.0, 1e-15) << "the failed and the lost run count 0";
  EXPECT_NEAR(a["engagement_steps_meeting_2_2_1_finished_only"].get<double>(), 0.75, 1e-15);
  EXPECT_EQ(a["failed"].get<long>(), 1);
  EXPECT_EQ(a["lost_track"].get<long>(), 1);
  ASSERT_EQ(a["lost_runs"].size(), 1U);
  EXPECT_EQ(a["lost_runs"][0]["run"].get<long>(), 2);
  EXPECT_EQ(a["share_meeting_2_2_1_on_every_engagement_step"].get<double>(), 0.0) << "the lost run met every step, and counts 0";
  EXPECT_NEAR(j["configurations"][1]["engagement_steps_meeting_2_2_1"].get<double>(), 0.8, 1e-15);
  EXPECT_GT(j["configurations"][1]["engagement_steps_meeting_2_2_1"].get<double>(), a["engagement_steps_meeting_2_2_1"].get<double>());
  const std::string text = app::summary_text(r.campaign(), rows);
  EXPECT_NE(text.find("1 failed, 1 lost track; engagement steps meeting 2.2.1: 16.7 %"), std::string::npos) << text;
}

// The ECU's models in a campaign are the configuration's nominal clutch, resolved before [vary]:
// a sampled clutch changes the plant, never the observer's or the predictive controller's model
// or the delays they assume; a configuration that asks for model = "plant" gets the oracle that
// follows every clutch. Without the pinning the observer's model would be the sampled plant.
TEST(CampaignRunner, TheEcuKeepsTheNominalModelUnlessAConfigurationAsksForThePlant) {
  const std::string text = R"(base = "../epclutch-predictive-ekf.toml"
runs = 3
seed = 5
[vary]
"plant.temperature_k" = { dist = "uniform", low = 240.0, high = 260.0 }
"valves.exhaust_delay_s" = { values = [0.004, 0.005] }
[[compare]]
name = "nominal"
set = ["simulation.duration_s=0.5"]
[[compare]]
name = "oracle"
set = ["simulation.duration_s=0.5", "observer.model=\"plant\""]
[[compare]]
name = "true-state"
base = "../epclutch-predictive-true-state.toml"
set = ["simulation.duration_s=0.5"]
)";
  {  // a switched controller's own spline theta stays the nominal one too
    const auto dm = runner(R"(base = "../thesis-ch6-observer-dual-mode.toml"
runs = 2
seed = 1
[vary]
"plant.theta" = { dist = "uniform", low = [2.0, 4.0], high = [2.5, 4.5] }
[[compare]]
name = "dm"
set = ["simulation.duration_s=0.2"]
)");
    const io::Scenario s = dm.scenario(1);
    const auto& c = std::get<control::DualModeControllerParams>(s.config.controller);
    EXPECT_LT(s.config.plant.load.theta[0], 2.6);
    EXPECT_EQ(c.model.load.theta[0], 3.0) << "Table 6.1's, not the sampled clutch's";
    EXPECT_EQ(c.model.load.theta[1], 6.0);
  }
  const auto r = runner(text);
  for (long run = 0; run < 3; ++run) {
    const io::Scenario nominal = r.scenario(run * 3), oracle = r.scenario(run * 3 + 1), truth = r.scenario(run * 3 + 2);
    SCOPED_TRACE("run " + std::to_string(run));
    EXPECT_LT(nominal.config.plant.chamber.temperature, 261.0) << "the clutch is sampled";
    const auto* ecu = estimation::observer_model(nominal.config.estimator);
    const auto* follows = estimation::observer_model(oracle.config.estimator);
    ASSERT_TRUE(ecu != nullptr && follows != nullptr);
    EXPECT_EQ(ecu->model.chamber.temperature, 293.0) << "the ECU keeps Table 6.1's";
    EXPECT_EQ(ecu->valves.exhaust_delay, 0.0035);
    const auto& pred = std::get<control::PredictiveControllerParams>(nominal.config.controller);
    EXPECT_EQ(pred.prediction_model.chamber.temperature, 293.0);
    EXPECT_EQ(pred.prediction_valves.exhaust_delay, 0.0035);
    EXPECT_EQ(follows->model.chamber.temperature, oracle.config.plant.chamber.temperature) << "the oracle follows the clutch";
    const auto& tp = std::get<control::PredictiveControllerParams>(truth.config.controller);
    EXPECT_EQ(tp.prediction_model.chamber.temperature, 293.0) << "the true state's controller keeps the nominal model too";
    EXPECT_EQ(tp.prediction_valves.exhaust_delay, 0.0035);
    // the run is its reproduce command: the pinned model travels in it
    EXPECT_NE(r.campaign().reproduce_command(0, run, sim::sample_run(r.campaign().vary, r.campaign().seed, run), "x").find("observer.model="),
              std::string::npos);
  }
}

// a configuration that switches the kinds of its base file drops the keys the new kinds do not
// have, and says so once per configuration (not once per run)
TEST(Campaign, AConfigurationSwitchingTheKindsNamesTheKeysItDrops) {
  const std::string text = R"(base = "../thesis-ch6-observer-dual-mode.toml"
runs = 3
seed = 1
[vary]
"plant.supply_pressure_pa" = { dist = "normal", mean = 9.0e5, std = 0.3e5, low = 8.0e5, high = 10.0e5 }
[[compare]]
name = "thesis"
set = ["simulation.duration_s=1.0"]
[[compare]]
name = "kalman"
set = ["simulation.duration_s=1.0", "observer.kind=\"ekf\"", "controller.kind=\"predictive\""]
)";
  const auto r = runner(text);
  ASSERT_EQ(r.notes().size(), 1u);
  EXPECT_NE(r.notes()[0].find("configuration \"kalman\": controller.kind = \"predictive\""), std::string::npos) << r.notes()[0];
  EXPECT_NE(r.notes()[0].find("deadband_m, epsilon, load_basis, preset, viscous_damping"), std::string::npos) << r.notes()[0];
  EXPECT_EQ(r.scenario(1).controller_kind(), "predictive");
  EXPECT_EQ(r.scenario(0).controller_kind(), "dual-mode");
}
