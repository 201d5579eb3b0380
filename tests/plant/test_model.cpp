// SPDX-License-Identifier: Apache-2.0
// The 5-state model (6.1): rest at y = 0, conservation of air in a closed chamber A,
// force balance, end stops, the numerical guard.
#include <gtest/gtest.h>

#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/presets.hpp"

using namespace epclutch;
using namespace epclutch::plant;

namespace {
class ModelTest : public ::testing::TestWithParam<const char*> {};

double air_mass_a(const PlantParams& p, const PlantState& x) {
  return physics::mass_from_pressure(p.chamber, x.p_a, physics::volume_a(p.chamber, x.y));
}
// p_A balancing the load at y with p_B = P_0, v = 0, z = 0 (from (6.1b) = 0).
double balancing_pressure(const PlantParams& p, double y) {
  const auto& c = p.chamber;
  return (p.load.force(y) + c.area_b * c.ambient_pressure + c.area_rod * c.ambient_pressure) / c.area_a;
}
}  // namespace

TEST_P(ModelTest, AtRestAtZeroWithAmbientPressures) {
  const PlantParams p = *plant_preset(GetParam());
  const PlantState x = initial_state(p);
  const auto d = plant_derivative(p, x, 0.0, 0.0);
  EXPECT_EQ(d.y, 0.0);
  EXPECT_NEAR(d.v, 0.0, 1e-12);
  EXPECT_EQ(d.p_a, 0.0);
  EXPECT_EQ(d.p_b, 0.0);
  EXPECT_EQ(d.z, 0.0);
  for (Integrator k : {Integrator::Euler, Integrator::Rk4, Integrator::Dopri5}) {
    Plant pl(p, {k, 1e-4, {}});
    for (int i = 0; i < 10000; ++i) ASSERT_EQ(pl.step({0.0, 0.0}), Status::Ok);
    EXPECT_NEAR(pl.state().y, 0.0, 1e-15);
    EXPECT_NEAR(pl.state().v, 0.0, 1e-15);
    EXPECT_NEAR(pl.state().p_a, p.chamber.ambient_pressure, 1e-9);
  }
}

TEST_P(ModelTest, ClosedValvesConserveAirInChamberA) {
  const PlantParams p = *plant_preset(GetParam());
  PlantState x{5e-3, 0.0, 0.0, p.chamber.ambient_pressure, 0.0};
  x.p_a = balancing_pressure(p, x.y) + 30e3;  // out of balance: the piston moves
  Plant pl(p, {Integrator::Rk4, 1e-5, {}});
  pl.reset(x);
  const double m0 = air_mass_a(p, x);
  double travel = 0.0;
  for (int i = 0; i < 20000; ++i) {  // 0.2 s
    ASSERT_EQ(pl.step({0.0, 0.0}), Status::Ok);
    ASSERT_GT(pl.state().y, 0.0);
    ASSERT_LT(pl.state().y, p.stroke);  // away from the stops, which would clamp y
    travel = std::max(travel, std::abs(pl.state().y - x.y));
  }
  EXPECT_GT(travel, 1e-4) << "the test needs motion";
  EXPECT_NEAR(air_mass_a(p, pl.state()), m0, 1e-9 * m0);
}

TEST_P(ModelTest, BalancingPressureIsAnEquilibrium) {
  const PlantParams p = *plant_preset(GetParam());
  for (double y : {1e-3, 4e-3, 6e-3, 12e-3}) {
    const PlantState x{y, 0.0, balancing_pressure(p, y), p.chamber.ambient_pressure, 0.0};
    const auto d = plant_derivative(p, x, 0.0, 0.0);
    EXPECT_NEAR(d.v * p.mass, 0.0, 1e-9 * p.load.force(y) + 1e-9);
    EXPECT_EQ(d.p_a, 0.0);
  }
}

TEST_P(ModelTest, SupplyFillsAndMovesThePistonWithinPhysicalBounds) {
  const PlantParams p = *plant_preset(GetParam());
  Plant pl(p, {Integrator::Euler, 1e-4, {}});
  double pa_max = 0.0;
  for (int i = 0; i < 3000; ++i) {
    ASSERT_EQ(pl.step({1.0, 0.0}), Status::Ok);
    pa_max = std::max(pa_max, pl.state().p_a);
    ASSERT_GE(pl.state().y, 0.0);
    ASSERT_LE(pl.state().y, p.stroke);
    ASSERT_LE(std::abs(pl.state().z), 1.0 + 1e-9);
  }
  EXPECT_GT(pl.state().y, 5e-3);
  // Euler may overshoot P_S by a fraction of a pascal where omega(p_A / P_S) ~ sqrt(1 - r) has
  // its infinite slope; the flow then stops (omega = 0 for r > 1)
  EXPECT_LE(pa_max, p.flow.supply_pressure * (1 + 1e-6));
  // venting brings it back to the stop at 0 and to ambient pressure
  for (int i = 0; i < 20000; ++i) ASSERT_EQ(pl.step({0.0, 1.0}), Status::Ok);
  EXPECT_LT(pl.state().y, 0.5e-3);
  EXPECT_NEAR(pl.state().p_a, p.chamber.ambient_pressure, 0.05 * p.chamber.ambient_pressure);
}

INSTANTIATE_TEST_SUITE_P(Presets, ModelTest, ::testing::Values("thesis-ch4", "thesis-ch5", "thesis-ch6", "thesis-appendix-a"));

TEST(EndStops, ClampPositionAndStopVelocityIntoTheStop) {
  PlantState x{-1e-6, -0.1, 1e5, 1e5, 0};
  apply_end_stops(x, 0.025);
  EXPECT_EQ(x.y, 0.0);
  EXPECT_EQ(x.v, 0.0);
  x = {0.0251, 0.2, 1e5, 1e5, 0};
  apply_end_stops(x, 0.025);
  EXPECT_EQ(x.y, 0.025);
  EXPECT_EQ(x.v, 0.0);
  x = {0.0, 0.1, 1e5, 1e5, 0};  // leaving the stop is allowed
  apply_end_stops(x, 0.025);
  EXPECT_EQ(x.v, 0.1);
}

TEST(Guard, DetectsNonFiniteAndOutOfRangePressures) {
  const PlantParams p = *plant_preset("thesis-ch6");
  EXPECT_EQ(check_state(p, {0, 0, 1e5, 1e5, 0}), Status::Ok);
  EXPECT_EQ(check_state(p, {0, std::nan(""), 1e5, 1e5, 0}), Status::NonFinite);
  EXPECT_EQ(check_state(p, {0, 0, -1.0, 1e5, 0}), Status::PressureOutOfRange);
  EXPECT_EQ(check_state(p, {0, 0, 2.0 * p.flow.supply_pressure, 1e5, 0}), Status::PressureOutOfRange);
}

TEST(Guard, TooLargeEulerStepIsReportedNotCarriedOn) {
  PlantParams p = *plant_preset("thesis-ch6");
  p.mass = 1e-3;  // D dt / M = 250: explicit Euler at the thesis's 0.1 ms step diverges
  Plant pl(p, {Integrator::Euler, 1e-4, {}});
  Status s = Status::Ok;
  for (int i = 0; i < 2000 && s == Status::Ok; ++i) s = pl.step({1.0, 0.0});
  EXPECT_NE(s, Status::Ok);
}
