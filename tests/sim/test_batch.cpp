// SPDX-License-Identifier: Apache-2.0
// Batched rollouts give the scalar numbers: the batched plant against plant::Plant lane by lane
// (the two- and three-spline loads and the exponential one, the B-valued flows and PWM thresholds,
// the deflection damping, Euler and RK4, random clutches,
// random duties), and simulate_batch against simulate() for every estimator with every
// controller on random clutches of unequal run lengths, a supply fault and a failing lane: every
// trace cell, counter and failure equal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "epclutch/plant/presets.hpp"
#include "epclutch/sim/batch.hpp"
#include "epclutch/sim/batch_plant.hpp"
#include "epclutch/sim/simulation.hpp"
#include "kinds_fixture.hpp"

using namespace epclutch;

namespace {

//! The same bits, or two zeros of either sign (a selection may give -0 where the scalar skipped a
//! term and kept +0: equal in every later operation but a sign test).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (a == b); }

//! A clutch around `base`: load weights, temperature, supply, conductances, friction, mass and
//! stroke drawn anew (the shared structure kept).
plant::PlantParams random_clutch(const plant::PlantParams& base, std::mt19937& g) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  plant::PlantParams p = base;
  for (int i = 0; i < p.load.basis.size(); ++i) p.load.theta[static_cast<std::size_t>(i)] *= 0.6 + 0.8 * u(g);
  p.chamber.temperature = 240.0 + 80.0 * u(g);
  p.flow.supply_pressure = 7.8e5 + 2.4e5 * u(g);
  p.flow.conductance_supply *= 0.7 + 0.6 * u(g);
  p.flow.conductance_exhaust *= 0.7 + 0.6 * u(g);
  p.flow.conductance_restriction *= 0.7 + 0.6 * u(g);
  p.friction.coulomb = 150.0 + 250.0 * u(g);
  p.friction.viscous *= 0.5 + u(g);
  p.mass *= 0.8 + 0.4 * u(g);
  return p;
}

void expect_same_results(const sim::SimulationResult& a, const sim::SimulationResult& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.status, b.status);
  EXPECT_TRUE(same_bits(a.fail_time, b.fail_time)) << a.fail_time << " against " << b.fail_time;
  EXPECT_EQ(a.input_switches, b.input_switches);
  EXPECT_EQ(a.valve_openings, b.valve_openings);
  EXPECT_EQ(a.fault, b.fault);
  EXPECT_EQ(a.fail_state.y, b.fail_state.y);
  EXPECT_EQ(a.fail_state.p_a, b.fail_state.p_a);
  ASSERT_EQ(a.trace.names, b.trace.names);
  ASSERT_EQ(a.trace.rows(), b.trace.rows());
  long differing = 0;
  for (std::size_t c = 0; c < a.trace.columns.size(); ++c) {
    for (std::size_t r = 0; r < a.trace.rows(); ++r) {
      const double x = a.trace.columns[c][r], y = b.trace.columns[c][r];
      if (!(same_bits(x, y) || (std::isnan(x) && std::isnan(y)))) {
        if (differing++ == 0) ADD_FAILURE() << a.trace.names[c] << " row " << r << ": " << x << " against " << y;
      }
    }
  }
  EXPECT_EQ(differing, 0);
}

}  // namespace

TEST(Batch, ThePlantOfEveryLaneIsThePlantsToTheLastBit) {
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Structure {
    const char* preset;
    plant::Integrator integrator;
    bool b_valued, damping;
  };
  const Structure structures[] = {{"thesis-ch6", plant::Integrator::Euler, false, false},
                                  {"thesis-ch6", plant::Integrator::Rk4, false, false},
                                  {"thesis-ch5", plant::Integrator::Euler, true, true},
                                  {"thesis-appendix-a", plant::Integrator::Rk4, false, false},
                                  {"thesis-ch4", plant::Integrator::Euler, false, false}};
  int checked = 0;
  for (const auto& st : structures) {
    const auto base_opt = plant::plant_preset(st.preset);
    ASSERT_TRUE(base_opt.has_value()) << st.preset;
    plant::PlantParams base = *base_opt;
    if (st.b_valued) {
      base.flow.b_supply = 0.4, base.flow.b_exhaust = -0.3, base.flow.b_in = 0.2, base.flow.b_out = -0.5;
      base.flow.duty_start_supply = 0.1, base.flow.duty_full_supply = 0.9;
    }
    if (st.damping) base.friction.deflection_damping = 300.0;  // the Appendix A preset has its own
    plant::IntegratorSettings is;
    is.kind = st.integrator;
    for (const int lanes : {1, 3, 8}) {
      SCOPED_TRACE(std::string(st.preset) + " lanes " + std::to_string(lanes));
      std::vector<plant::PlantParams> ps;
      std::vector<plant::Plant> alone;
      for (int i = 0; i < lanes; ++i) {
        ps.push_back(random_clutch(base, g));
        ps.back().initial_position = 0.02 * u(g);
        ASSERT_TRUE(sim::BatchPlant::compatible(ps[0], is, ps.back(), is));
        alone.emplace_back(ps.back(), is);
      }
      sim::BatchPlant batch(ps, is);
      std::vector<ValveCommand> duties(static_cast<std::size_t>(lanes));
      std::vector<Status> status(static_cast<std::size_t>(lanes));
      for (int k = 0; k < 4000; ++k) {
        for (int i = 0; i < lanes; ++i) {
          if (k % (20 + 7 * i) == 0) {  // a new command now and then: open, vent, hold or a PWM duty
            const double r = u(g);
            duties[static_cast<std::size_t>(i)] = r < 0.3 ? ValveCommand{1.0, 0.0} : r < 0.6 ? ValveCommand{0.0, 1.0} : r < 0.8 ? ValveCommand{0.0, 0.0} : ValveCommand{u(g), 0.0};
          }
        }
        batch.step(duties.data(), status.data());
        for (int i = 0; i < lanes; ++i) {
          auto& a = alone[static_cast<std::size_t>(i)];
          const Status s = a.step(duties[static_cast<std::size_t>(i)]);
          ASSERT_EQ(status[static_cast<std::size_t>(i)], s) << "lane " << i << " step " << k;
          const plant::PlantState x = batch.state(i), y = a.state();
          ASSERT_TRUE(same_bits(x.y, y.y) && same_bits(x.v, y.v) && same_bits(x.p_a, y.p_a) && same_bits(x.p_b, y.p_b) && same_bits(x.z, y.z))
              << "lane " << i << " step " << k << ": y " << x.y << " / " << y.y << ", p_a " << x.p_a << " / " << y.p_a;
          if (s != Status::Ok) {  // both stopped there alike; start the lane again
            a.reset(plant::initial_state(ps[static_cast<std::size_t>(i)]));
            batch.set_state(i, a.state());
          }
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 5 * 4000 * 12);
}

TEST(Batch, EveryEstimatorWithEveryControllerRunsAsAloneOnRandomClutches) {
  const auto controllers = kinds_fixture::every_controller();
  std::mt19937 g(5);
  int pairs = 0;
  for (auto estimator : kind_names<estimation::EstimatorParams>()) {
    const auto base = kinds_fixture::main_with(std::string(estimator));
    for (const auto& controller : controllers) {
      const std::string what = std::string(estimator) + " + " + std::string(kind_name(controller));
      std::vector<sim::SimulationConfig> cs;
      for (int i = 0; i < 3; ++i) {
        sim::SimulationConfig c = base;
        c.controller = controller;
        c.plant = random_clutch(base.plant, g);
        c.valves.supply_delay = 1.5e-3 + 1e-3 * i;
        c.seed = 100 + static_cast<std::uint64_t>(i);
        c.duration = 1.2 + 0.4 * i;  // unequal: the first lane ends first
        cs.push_back(c);
      }
      ASSERT_TRUE(sim::batch_compatible(cs[0], cs[2])) << what;
      const auto batched = sim::simulate_batch(cs, sim::Recording::Trace);
      ASSERT_EQ(batched.size(), cs.size());
      for (std::size_t i = 0; i < cs.size(); ++i) expect_same_results(batched[i], sim::simulate(cs[i]), what + ", lane " + std::to_string(i));
      ++pairs;
    }
  }
  EXPECT_EQ(pairs, 63);
}

// The recommended design (the EKF with the flow capacities, the predictive controller closing
// within a sample: commands between samples), a supply fault on one lane and a lane that fails
// (a supply valve far too strong for the Euler step: the pressure leaves its range).
TEST(Batch, CommandsBetweenSamplesAFaultAndAFailingLaneAsAlone) {
  const std::string dir = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/";
  const auto base = app::load_scenario(dir + "epclutch-recommended.toml", {"reference.repeat=1"}).config;
  std::mt19937 g(9);
  std::vector<sim::SimulationConfig> cs;
  for (int i = 0; i < 5; ++i) {
    sim::SimulationConfig c = base;
    c.plant = random_clutch(base.plant, g);
    c.seed = 7 + static_cast<std::uint64_t>(i);
    c.duration = 2.0;
    cs.push_back(c);
  }
  cs[1].faults.enabled = true;
  cs[1].faults.start = 0.5;
  cs[1].faults.supply_pressure = 6.0e5;
  cs[3].plant.flow.conductance_supply *= 1e4;
  const auto batched = sim::simulate_batch(cs, sim::Recording::Trace);
  ASSERT_EQ(batched.size(), cs.size());
  EXPECT_NE(batched[3].status, Status::Ok) << "the lane meant to fail";
  EXPECT_EQ(batched[4].status, Status::Ok);
  for (std::size_t i = 0; i < cs.size(); ++i) expect_same_results(batched[i], sim::simulate(cs[i]), "lane " + std::to_string(i));
}

TEST(Batch, ConfigurationsThatCannotShareABatchRunAlone) {
  auto a = kinds_fixture::main_with("full-order");
  a.duration = 0.3;
  auto b = a;
  b.integrator.kind = plant::Integrator::Dopri5;
  EXPECT_FALSE(sim::batch_compatible(a, b));
  auto c = a;
  c.plant.load.basis = physics::LoadBasis::appendix_a();
  EXPECT_FALSE(sim::batch_compatible(a, c));
  auto d = a;
  d.estimator = kinds_fixture::main_with("ekf").estimator;
  EXPECT_FALSE(sim::batch_compatible(a, d));
  const std::vector<sim::SimulationConfig> cs{a, b, c};  // NOLINT
  const auto r = sim::simulate_batch(cs, sim::Recording::Trace);
  ASSERT_EQ(r.size(), 3u);
  for (std::size_t i = 0; i < cs.size(); ++i) expect_same_results(r[i], sim::simulate(cs[i]), "config " + std::to_string(i));
}
