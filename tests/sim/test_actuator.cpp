// SPDX-License-Identifier: Apache-2.0
// The actuator alone, sample by sample (sim/actuator.hpp): driven by the commands a simulate run
// gave its valves, it is that run's plant bit for bit (one implementation checked against the
// loop); its measurements are the run's; reset repeats a run and another seed changes the noise only.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/actuator.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {
const std::string kDir = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/";

const std::vector<double>& col(const sim::Trace& t, const char* name) {
  const auto* c = t.column(name);
  EXPECT_NE(c, nullptr) << name;
  static const std::vector<double> none;
  return c != nullptr ? *c : none;
}
}  // namespace

class ActuatorReplaysTheLoop : public ::testing::TestWithParam<const char*> {};

TEST_P(ActuatorReplaysTheLoop, TheRunsCommandsGiveTheRunsPlantBitForBit) {
  const auto s = app::load_scenario(kDir + GetParam() + ".toml", {"simulation.duration_s=3"});
  const auto r = app::run_checked(s);
  const auto& us = col(r.trace, "u_supply");
  const auto& ue = col(r.trace, "u_exhaust");
  sim::Actuator a(s.config);
  ASSERT_EQ(a.samples() + 1, static_cast<long>(r.trace.rows()));
  const bool pressure = s.config.sensors.pressure;
  for (std::size_t k = 0; k < r.trace.rows(); ++k) {
    const auto& m = a.sense();
    ASSERT_EQ(m.t, col(r.trace, "t_s")[k]) << k;
    ASSERT_EQ(m.y, col(r.trace, "y_meas_m")[k]) << "measurement at sample " << k;
    if (pressure) {
      ASSERT_EQ(m.p_a, col(r.trace, "p_a_meas_pa")[k]) << k;
    }
    ASSERT_EQ(a.state().y, col(r.trace, "y_m")[k]) << "position at sample " << k;
    ASSERT_EQ(a.state().p_a, col(r.trace, "p_a_pa")[k]) << "p_A at sample " << k;
    ASSERT_EQ(a.state().p_b, col(r.trace, "p_b_pa")[k]) << k;
    if (k + 1 < r.trace.rows()) {
      ASSERT_EQ(a.actuate({us[k], ue[k]}), Status::Ok) << k;
    }
  }
  EXPECT_EQ(a.driver().input_switches(), r.input_switches);
  EXPECT_EQ(a.driver().valve_openings(), r.valve_openings);
  // reset: the same run again; another seed: the same plant under the same commands, other noise
  a.reset(s.config.seed);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(a.actuate({us[k], ue[k]}), Status::Ok);
  EXPECT_EQ(a.state().y, col(r.trace, "y_m")[100]);
  a.reset(s.config.seed + 1);
  EXPECT_NE(a.sense().y, col(r.trace, "y_meas_m")[0]);
  EXPECT_EQ(a.state().y, col(r.trace, "y_m")[0]);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ActuatorReplaysTheLoop,
                         ::testing::Values("thesis-ch6-observer-dual-mode", "thesis-ch6-pressure-sensor", "epclutch-predictive-ekf",
                                           "thesis-ch4-pd-pwm"));

TEST(Actuator, AnInvalidCommandOrAFailingPlantIsReported) {
  const auto s = app::load_scenario(kDir + "thesis-ch6-observer-dual-mode.toml", {"simulation.duration_s=1"});
  sim::Actuator a(s.config);
  EXPECT_FALSE(sim::Actuator::valid({1.5, 0.0})) << "a duty above 1";
  EXPECT_FALSE(sim::Actuator::valid({0.0, std::nan("")}));
  EXPECT_TRUE(sim::Actuator::valid({1.0, 0.0}));
  EXPECT_EQ(a.sample(), 0);
  // the supply valve held open: the piston reaches the stroke and stays within it (the state check holds)
  for (int k = 0; k < 500; ++k) ASSERT_EQ(a.actuate({1.0, 0.0}), Status::Ok) << k;
  EXPECT_GT(a.state().y, 0.9 * s.config.plant.stroke);
  EXPECT_LE(a.state().y, s.config.plant.stroke);
  EXPECT_GT(a.state().p_a, 2e5);
}
