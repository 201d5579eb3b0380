// SPDX-License-Identifier: Apache-2.0
// (3.17)-(3.23): mean opening, valve and restriction flows, monotonicity (3.22)/(3.23).
#include <gtest/gtest.h>

#include "epclutch/plant/presets.hpp"

using namespace epclutch;
using namespace epclutch::physics;

namespace {
struct Case {
  const char* preset;
};
class FlowTest : public ::testing::TestWithParam<const char*> {};
}  // namespace

TEST(MeanOpening, SaturatedLinearMap) {
  // (3.19): sat((u - R0)/(R1 - R0)) with Table 5.1's R0 = 0.07, R1 = 0.93
  EXPECT_EQ(mean_valve_opening(0.0, 0.07, 0.93), 0.0);
  EXPECT_EQ(mean_valve_opening(0.07, 0.07, 0.93), 0.0);
  EXPECT_DOUBLE_EQ(mean_valve_opening(0.5, 0.07, 0.93), 0.5);
  EXPECT_EQ(mean_valve_opening(0.93, 0.07, 0.93), 1.0);
  EXPECT_EQ(mean_valve_opening(1.0, 0.07, 0.93), 1.0);
  double prev = 0.0;
  for (double u = 0.0; u <= 1.0; u += 1e-3) {
    const double y = mean_valve_opening(u, 0.07, 0.93);
    EXPECT_GE(y, prev);
    prev = y;
  }
}

TEST_P(FlowTest, ValveFlowMatchesHandFormulaForBZero) {
  auto p = *plant::plant_preset(GetParam());
  if (p.flow.b_supply != 0.0) GTEST_SKIP() << "B-valued preset";
  const double p0 = p.chamber.ambient_pressure, ps = p.flow.supply_pressure;
  for (double pa = p0; pa <= ps; pa += 1e4) {
    const double supply = p.flow.density * p.flow.conductance_supply * std::sqrt(1 - (pa / ps) * (pa / ps)) * ps;
    const double exhaust = p.flow.density * p.flow.conductance_exhaust * std::sqrt(1 - (p0 / pa) * (p0 / pa)) * pa;
    EXPECT_NEAR(valve_flow(p.flow, p0, pa, 1.0, 0.0), supply, 1e-15);
    EXPECT_NEAR(valve_flow(p.flow, p0, pa, 0.0, 1.0), -exhaust, 1e-15);
    EXPECT_EQ(valve_flow(p.flow, p0, pa, 0.0, 0.0), 0.0);
  }
}

TEST_P(FlowTest, ValveFlowSignsAndEndpoints) {
  auto p = *plant::plant_preset(GetParam());
  const double p0 = p.chamber.ambient_pressure, ps = p.flow.supply_pressure;
  EXPECT_GT(valve_flow(p.flow, p0, p0, 1.0, 0.0), 0.0);          // supply fills
  EXPECT_LT(valve_flow(p.flow, p0, 0.5 * ps, 0.0, 1.0), 0.0);    // exhaust empties
  EXPECT_EQ(valve_flow(p.flow, p0, ps, 1.0, 0.0), 0.0);          // no flow at equal pressures
  EXPECT_EQ(valve_flow(p.flow, p0, p0, 0.0, 1.0), 0.0);
  EXPECT_EQ(restriction_flow(p.flow, p0, p0), 0.0);
  EXPECT_GT(restriction_flow(p.flow, p0, 0.9 * p0), 0.0);
  EXPECT_LT(restriction_flow(p.flow, p0, 1.1 * p0), 0.0);
}

// (3.22): dw_v/dp_A <= 0 for p_A in [P0, P_S] and every opening pair in [0, 1]^2.
TEST_P(FlowTest, ValveFlowNonIncreasingInPressure) {
  auto p = *plant::plant_preset(GetParam());
  const double p0 = p.chamber.ambient_pressure, ps = p.flow.supply_pressure;
  const int n = 4000;
  for (double os = 0.0; os <= 1.0; os += 0.125) {
    for (double oe = 0.0; oe <= 1.0; oe += 0.125) {
      double prev = valve_flow(p.flow, p0, p0, os, oe);
      for (int i = 1; i <= n; ++i) {
        const double pa = p0 + (ps - p0) * i / n;
        const double w = valve_flow(p.flow, p0, pa, os, oe);
        ASSERT_LE(w, prev + 1e-18) << "os=" << os << " oe=" << oe << " pa=" << pa;
        prev = w;
      }
    }
  }
}

// (3.23): dw_r/dp_B < 0 for p_B in (0, inf) (strict; at p_B = 0 the slope is 0).
TEST_P(FlowTest, RestrictionFlowStrictlyDecreasing) {
  auto p = *plant::plant_preset(GetParam());
  const double p0 = p.chamber.ambient_pressure;
  double prev = restriction_flow(p.flow, p0, 100.0);
  for (int i = 1; i <= 20000; ++i) {
    const double pb = 100.0 + i * 50.0;  // up to 1e6 Pa
    const double w = restriction_flow(p.flow, p0, pb);
    ASSERT_LT(w, prev) << "pb=" << pb;
    prev = w;
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, FlowTest, ::testing::Values("thesis-ch4", "thesis-ch5", "thesis-ch6", "thesis-appendix-a"));
