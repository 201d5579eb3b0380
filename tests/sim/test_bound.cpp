// SPDX-License-Identifier: Apache-2.0
// The physical floor (epclutch bound): a step with constant (choked) supply flow against a linear
// spring, whose quasi-static reach time has a closed form; the floor is below achieved errors.
#include <gtest/gtest.h>

#include "epclutch/plant/presets.hpp"
#include "epclutch/sim/bound.hpp"
#include "epclutch/sim/metrics.hpp"

using namespace epclutch;

TEST(Bound, ChokedFillAgainstASpringMatchesTheClosedForm) {
  // Plant: Table 6.1 with a linear spring f_l = k y (exponential basis with K_l = 0, M_l = -k),
  // a light piston (M = 0.1 kg: overdamped, mechanical time constant D/k = 2.5 ms), and an
  // isentropic supply valve (B = 1): for p_A <= B0 P_S the flow is constant, w = rho0 C_s P_S.
  // Quasi-statically, sliding (z = 1), A_A (p_A - P_0) = k y + F, so the air in A is
  // m(y) = (P_0 + (k y + F) / A_A) V_A(y) / (R T0), and the step 0 -> y1 takes
  // (m(y1 - tol) - m(0)) / w after the supply delay, m(0) at P_0. The simulated reach may exceed it
  // by about the time constant (and the pre-sliding deflection F/K_z = 0.2 mm).
  sim::SimulationConfig c;
  c.plant = *plant::plant_preset("thesis-ch6");
  const double k = 2e5, D = 500.0;
  c.plant.mass = 0.1;
  c.plant.friction.viscous = D;
  c.plant.load.basis = physics::LoadBasis::exponential({0.0, 500.0, -k});
  c.plant.load.theta = {1.0, 0, 0, 0};
  c.plant.flow.b_supply = 1.0;
  c.valves = {2e-3, 3.5e-3, 0.0};
  c.reference = sim::ReferenceProfile{"steps", {0.0, 0.05}, {0.0, 0.02}, 0.5, 1};
  c.duration = 0.5;
  const auto b = sim::physical_floor(c);
  ASSERT_EQ(b.steps.size(), 1u);
  const auto& st = b.steps[0];
  ASSERT_TRUE(st.reached);
  const auto& ch = c.plant.chamber;
  const double rt = ch.gas_constant * ch.temperature;
  const double F = c.plant.friction.coulomb;
  auto m = [&](double y, double f) { return (ch.ambient_pressure + (k * y + f) / ch.area_a) * (ch.volume_a0 + ch.area_a * y) / rt; };
  const double y1 = 0.02 - st.tolerance;
  ASSERT_LT(ch.ambient_pressure + (k * 0.02 + F) / ch.area_a, 0.528 * c.plant.flow.supply_pressure) << "the flow stays choked";
  const double w = c.plant.flow.density * c.plant.flow.conductance_supply * c.plant.flow.supply_pressure;
  const double closed = c.valves.supply_delay + (m(y1, F) - m(0.0, 0.0)) / w;
  const double tau = D / k;
  RecordProperty("closed_form_s", std::to_string(closed));
  RecordProperty("bound_s", std::to_string(st.reach_time));
  EXPECT_GE(st.reach_time, closed - 1e-4);
  EXPECT_LE(st.reach_time, closed + 1.5 * tau) << "closed form " << closed << " s, bound " << st.reach_time << " s";
}

TEST(Bound, FloorOfTheClutchSequenceAndItsLargestStep) {
  sim::SimulationConfig c;
  c.plant = *plant::plant_preset("thesis-ch6");
  c.reference = sim::ReferenceProfile::clutch_sequence(2);
  c.duration = 5.0;
  const auto b = sim::physical_floor(c);
  ASSERT_EQ(b.steps.size(), 12u);
  // 6.1.1 / issue: the 0 -> 20 mm step alone needs about 0.12 s with these valves
  EXPECT_NEAR(b.steps[0].reach_time, 0.12, 0.01);
  EXPECT_GT(b.steps[0].reach_time, 0.1) << "so 2.2.1's 0.1 s applies to the engagement-zone steps";
  for (const auto& st : b.steps) EXPECT_TRUE(st.reached);
  EXPECT_GT(b.floor_mean_abs_error, 0.0);
  // the two cycles contribute the same
  EXPECT_DOUBLE_EQ(b.steps[1].error_integral, b.steps[7].error_integral);
}

TEST(Bound, RestStateIsAnEquilibrium) {
  const auto p = *plant::plant_preset("thesis-ch6");
  for (double y : {2e-3, 5e-3, 8e-3, 20e-3}) {
    const auto x = sim::rest_state(p, y);
    const auto d = plant::plant_derivative(p, x, 0.0, 0.0);
    EXPECT_NEAR(d.v * p.mass, 0.0, 1e-9 * p.load.force(y));
  }
}

// A set point at t = 0 away from the start position is a step, for the floor and for the step
// metrics alike (before, a one-value cycle had no change and the floor came out 0).
TEST(Bound, ASetPointAtTimeZeroAwayFromTheStartIsAStep) {
  sim::SimulationConfig c;
  c.plant = *plant::plant_preset("thesis-ch6");
  c.reference = sim::ReferenceProfile{"steps", {0.0}, {0.01}, 1.0, 2};
  c.duration = 2.0;
  const auto b = sim::physical_floor(c);
  ASSERT_EQ(b.steps.size(), 1u) << "the second cycle starts on its set point";
  EXPECT_EQ(b.steps[0].from, 0.0);
  EXPECT_EQ(b.steps[0].to, 0.01);
  EXPECT_GT(b.steps[0].reach_time, 0.05);
  EXPECT_GT(b.floor_mean_abs_error, 0.0);
  // the same reference starting on its set point has no step
  c.plant.initial_position = 0.01;
  EXPECT_TRUE(sim::physical_floor(c).steps.empty());
  // the step metrics count it: a trace that starts 10 mm away and arrives
  sim::Trace t;
  t.names = {"t_s", "ref_m", "y_m"};
  t.columns.resize(3);
  for (int k = 0; k < 1000; ++k) {
    t.columns[0].push_back(k * 1e-3);
    t.columns[1].push_back(0.01);
    t.columns[2].push_back(k < 100 ? 1e-4 * k : 0.01);
  }
  const auto steps = sim::step_responses(sim::MetricsSettings{}, t);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_TRUE(steps[0].reached);
  EXPECT_NEAR(steps[0].reach_time, 0.1, 0.01);
  t.columns[2].assign(1000, 0.01);  // starting on it: none
  EXPECT_TRUE(sim::step_responses(sim::MetricsSettings{}, t).empty());
}
