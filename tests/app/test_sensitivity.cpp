// SPDX-License-Identifier: Apache-2.0
// What drives a campaign's metrics: Spearman's rank correlation against a hand computation, the
// binned means and the variance share of a relation made by construction, what the worst runs
// have in common, and, on a real fleet that varies the supply pressure strongly and two other
// keys weakly, the supply pressure ranking first.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "epclutch/app/campaign.hpp"
#include "epclutch/app/sensitivity.hpp"
#include "epclutch/io/campaign.hpp"

using namespace epclutch;

namespace {
const std::string kFile = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/campaigns/test.toml";

const std::string kThreeKeys = R"(base = "../thesis-ch6-observer-dual-mode.toml"
runs = 100
seed = 1
[vary]
"plant.supply_pressure_pa" = { dist = "uniform", low = 6e5, high = 10e5 }
"plant.temperature_k" = { dist = "uniform", low = 290.0, high = 300.0 }
"plant.mass_kg" = { dist = "uniform", low = 0.9, high = 1.1 }
[[compare]]
name = "a"
)";
}  // namespace

TEST(Sensitivity, SpearmansRankCorrelationAsComputedByHand) {
  // ranks x: 1 2 3 4 5; y: 2 1 4 3 5 -> d = -1 1 -1 1 0, rho = 1 - 6 * 4 / (5 * 24) = 0.8
  EXPECT_NEAR(app::rank_correlation({1, 2, 3, 4, 5}, {20, 10, 40, 30, 50}), 0.8, 1e-12);
  EXPECT_NEAR(app::rank_correlation({1, 2, 3, 4, 5}, {1, 4, 9, 16, 25}), 1.0, 1e-12) << "monotone: 1";
  EXPECT_NEAR(app::rank_correlation({1, 2, 3, 4, 5}, {5, 4, 3, 2, 1}), -1.0, 1e-12);
  EXPECT_EQ(app::rank_correlation({1, 2, 3}, {7, 7, 7}), 0.0) << "a constant sample";
  // ties share their mean rank: x ranks 1.5 1.5 3, y ranks 1 2 3
  EXPECT_NEAR(app::rank_correlation({1, 1, 2}, {1, 2, 3}), 0.8660254037844386, 1e-12);
}

TEST(Sensitivity, TheKeyThatDrivesAMetricByConstructionRanksFirstWithItsBinsAndShare) {
  const io::Campaign c = io::read_campaign_text(kThreeKeys, kFile, {});
  // rows by hand: the metric is the supply pressure's square, plus a small temperature term
  std::vector<io::CampaignRow> rows;
  for (long run = 0; run < 100; ++run) {
    io::CampaignRow r;
    r.run = run;
    const double ps = 6e5 + 4e5 * static_cast<double>((run * 37) % 100) / 99.0;
    const double temp = 290.0 + 10.0 * static_cast<double>((run * 53) % 100) / 99.0;
    const double mass = 0.9 + 0.2 * static_cast<double>((run * 71) % 100) / 99.0;
    r.values = {{ps}, {temp}, {mass}};
    r.metrics = {{"floor_ratio", 1.0 + 1e-12 * ps * ps + 1e-3 * temp}};
    if (run == 7) {
      r.status = "failed";
      r.metrics.clear();
    }
    rows.push_back(r);
  }
  const auto s = app::sensitivities(c, rows, 0);
  const app::MetricSensitivity* fr = nullptr;
  const app::MetricSensitivity* failed = nullptr;
  for (const auto& m : s) {
    if (m.metric == "floor_ratio") fr = &m;
    if (m.metric == "failed") failed = &m;
  }
  ASSERT_NE(fr, nullptr);
  ASSERT_NE(failed, nullptr) << "a failure is a metric of its own";
  ASSERT_EQ(fr->keys.size(), 3u);
  EXPECT_EQ(fr->keys[0].key, "plant.supply_pressure_pa");
  EXPECT_GT(fr->keys[0].rank_correlation, 0.95);
  EXPECT_LT(std::abs(fr->keys[2].rank_correlation), 0.3);
  EXPECT_EQ(fr->keys[0].n, 99);
  ASSERT_EQ(fr->keys[0].bins.size(), 5u);
  for (std::size_t b = 1; b < 5; ++b) {
    EXPECT_GT(fr->keys[0].bins[b].mean, fr->keys[0].bins[b - 1].mean) << "the binned means rise with the pressure";
    EXPECT_GE(fr->keys[0].bins[b].low, fr->keys[0].bins[b - 1].high);
  }
  EXPECT_GT(fr->keys[0].variance_share, 0.85);
  EXPECT_LT(fr->keys[2].variance_share, 0.15);
  // the worst runs (the highest floor ratio): the top of the pressure range
  std::vector<const io::CampaignRow*> worst;
  for (const auto& r : rows) {
    if (r.status == "ok" && r.values[0][0] > 9.5e5) worst.push_back(&r);
  }
  const auto common = app::worst_in_common(c, rows, 0, worst);
  ASSERT_FALSE(common.empty());
  EXPECT_EQ(common[0].key, "plant.supply_pressure_pa");
  EXPECT_GT(common[0].mean_percentile, 0.9);
  EXPECT_GT(common[0].worst_mean, common[0].fleet_mean);
}

TEST(Sensitivity, OnAFleetTheSupplyPressureThatVariesStronglyRanksFirst) {
  // 24 one-cycle runs of the main job: the supply pressure over 5.5-10 bar, the temperature and
  // the mass within 1 %
  const std::string text = R"(base = "../thesis-ch6-observer-dual-mode.toml"
runs = 24
seed = 5
[vary]
"plant.supply_pressure_pa" = { dist = "uniform", low = 5.5e5, high = 10e5 }
"plant.temperature_k" = { dist = "uniform", low = 292.0, high = 294.0 }
"plant.mass_kg" = { dist = "uniform", low = 0.99, high = 1.01 }
[[compare]]
name = "thesis"
set = ["reference.repeat=1"]
)";
  const app::CampaignRunner r(io::read_campaign_text(text, kFile, {}));
  app::CampaignRunOptions o;
  o.jobs = 2;
  const auto rows = app::run_campaign(r, {}, o);
  const auto j = nlohmann::json::parse(app::summary_json(r.campaign(), rows, true, 5, 0.0));
  const auto& sens = j["configurations"][0]["sensitivity"];
  ASSERT_TRUE(sens.contains("mean_abs_position_error_m")) << sens.dump();
  const auto& first = sens["mean_abs_position_error_m"][0];
  EXPECT_EQ(first["key"], "plant.supply_pressure_pa") << sens["mean_abs_position_error_m"].dump();
  EXPECT_GT(std::abs(first["rank_correlation"].get<double>()), 0.6) << sens["mean_abs_position_error_m"].dump();
  EXPECT_EQ(j["configurations"][0]["worst_in_common"][0]["key"], "plant.supply_pressure_pa") << j["configurations"][0]["worst_in_common"].dump();
  const auto full = nlohmann::json::parse(app::sensitivity_json(r.campaign(), rows));
  EXPECT_EQ(full["thesis"]["mean_abs_position_error_m"][0]["bins"].size(), 5u);
}
