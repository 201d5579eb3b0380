// SPDX-License-Identifier: Apache-2.0
// epclutch ecu-config: every member of every parameter struct written, the JSON holding the
// values simulate runs, the designs that cannot run on an ECU refused. (The header against
// simulate, bit for bit, is the ecu.replay.* tests: ecu/replay.cpp.)
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "epclutch/app/commands.hpp"
#include "epclutch/app/ecu_config.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::app {
namespace {

const std::string kScenarios = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/";

TEST(EcuConfig, WritesEveryMemberOfEveryParameterStruct) {
  const auto counts = detail::ecu_field_counts();
  ASSERT_GT(counts.size(), 30u);
  for (const auto& c : counts) {
    EXPECT_GT(c.members, 0u) << c.type;
    EXPECT_EQ(c.described, c.members) << c.type << ": a member the ECU configuration does not write (src/app/ecu_config.cpp)";
  }
}

TEST(EcuConfig, LoadBasisFromItsPartsIsTheSameBasis) {
  for (const auto& b : {physics::LoadBasis::thesis_ch3(), physics::LoadBasis::appendix_a(), physics::LoadBasis::exponential({})}) {
    const physics::LoadBasis c(b.parts());
    ASSERT_EQ(c.size(), b.size());
    EXPECT_EQ(c.kind(), b.kind());
    for (double y = -1e-3; y < 30e-3; y += 0.37e-3) {
      std::array<double, 4> p{}, q{};
      b.evaluate(y, p.data());
      c.evaluate(y, q.data());
      EXPECT_EQ(p, q) << "y = " << y;
    }
  }
}

TEST(EcuConfig, JsonHoldsTheValuesSimulateRuns) {
  const io::Scenario s = load_scenario(kScenarios + "epclutch-recommended.toml", {"controller.budget_steps=3210"});
  EcuConfigOptions o;
  o.format = EcuConfigFormat::Json;
  o.scenario = "epclutch-recommended";
  const auto j = nlohmann::json::parse(ecu_config(s, o));
  EXPECT_EQ(j["format"], "epclutch-ecu-config");
  EXPECT_EQ(j["estimator"]["kind"], "ekf");
  EXPECT_EQ(j["controller"]["kind"], "predictive");
  const auto& cp = std::get<control::PredictiveControllerParams>(s.config.controller);
  EXPECT_EQ(j["controller"]["params"]["settings"]["budget"].get<double>(), 3210.0);
  EXPECT_EQ(j["controller"]["params"]["settings"]["landing_lead"].get<double>(), cp.settings.landing_lead);
  EXPECT_EQ(j["controller"]["params"]["prediction_valves"]["exhaust_delay"].get<double>(), cp.prediction_valves.exhaust_delay);
  // the filter's parameters are its base's, merged: no "base" of the C++ inheritance in JSON
  const auto& ep = std::get<estimation::ExtendedKalmanFilterParams>(s.config.estimator);
  const auto& je = j["estimator"]["params"];
  EXPECT_EQ(je["noise"]["flow_scale0_std"].get<double>(), ep.noise.flow_scale0_std);
  const auto& fn = je["base"]["model"]["load"]["basis"]["fn"];
  const auto parts = ep.base.model.load.basis.parts();
  ASSERT_EQ(fn.size(), parts.fn.size());
  for (std::size_t i = 0; i < parts.fn.size(); ++i) {
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(fn[i]["c"][1][k].get<double>(), parts.fn[i].c[1][k]);
  }
  EXPECT_EQ(j["supervision"]["monitor"]["stroke"].get<double>(), s.config.plant.stroke);
}

TEST(EcuConfig, CppNamesTheKindsAndWritesExactDecimals) {
  const io::Scenario s = load_scenario(kScenarios + "thesis-ch6-observer-dual-mode.toml", {"observer.l_y=0.1"});
  EcuConfigOptions o;
  o.scenario = "ch6";
  o.name_space = "truck_a";
  const std::string h = ecu_config(s, o);
  EXPECT_NE(h.find("namespace truck_a {"), std::string::npos);
  EXPECT_NE(h.find("using EstimatorParams = epclutch::estimation::FullOrderObserverParams;"), std::string::npos);
  EXPECT_NE(h.find("using ControllerParams = epclutch::control::DualModeControllerParams;"), std::string::npos);
  EXPECT_NE(h.find(".l_y = 0.1,"), std::string::npos);
  // the computed epsilon, as simulate runs it, to the last bit
  const double eps = std::get<control::DualModeControllerParams>(s.config.controller).epsilon;
  EXPECT_NE(h.find(fmt::format(".epsilon = {},", eps)), std::string::npos) << eps;
}

TEST(EcuConfig, RefusesWhatCannotRunOnAnEcu) {
  const io::Scenario s = load_scenario(kScenarios + "thesis-ch6-observer-dual-mode.toml", {"observer.kind=\"true-state\""});
  EXPECT_NE(ecu_config_problem(s).find("true-state"), std::string::npos);
  try {
    (void)ecu_config(s, {});
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("observer.kind"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace epclutch::app
