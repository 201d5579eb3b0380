// SPDX-License-Identifier: Apache-2.0
// The requirement each reference step is judged against ([requirements], 2.2.1 by default): the
// verdicts on a hand-made trace whose reach times, overshoot, valve openings and pressure errors
// are known, the run's shares, the table's reading and refusals, and `bound` naming the steps
// the requirement makes impossible on an actuator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/metrics.hpp"

using namespace epclutch;

namespace {
const std::string kSrc = EPCLUTCH_SOURCE_DIR;

// Sampled at 10 ms for 0.7 s. Step 1 at 0.1 s from 0 to 5 mm (engagement zone, band 0.2 mm):
// 2 mm until 0.15 s, 4.9 mm (within the band: reach time 0.05 s) until 0.20 s, 5.5 mm (0.5 mm
// past the set point) until 0.25 s, then 5.05 mm (steady-state error 0.05 mm). Step 2 at 0.4 s
// to 20 mm (band 0.5 mm): 19 mm until 0.6 s, then 19.7 mm (reach time 0.2 s, no overshoot).
// The supply valve opens at 0.10 s and 0.20 s, the exhaust valve at 0.25 s (step 1: 3 openings),
// the supply valve at 0.40 s (step 2: 1). The pressure estimate is 1 kPa off in step 1 with a
// 5 kPa spike at 0.30 s, 2 kPa off in step 2.
sim::SimulationResult hand_made() {
  sim::SimulationResult r;
  r.trace.names = {"t_s", "ref_m", "y_m", "p_a_pa", "u_supply", "u_exhaust", "mode", "p_a_hat_pa"};
  r.trace.columns.resize(r.trace.names.size());
  for (int k = 0; k < 70; ++k) {
    const double t = k * 0.01;
    const double ref = k < 10 ? 0.0 : (k < 40 ? 5e-3 : 20e-3);
    double y = 0.0;
    if (k >= 10 && k < 40) y = k < 15 ? 2e-3 : (k < 20 ? 4.9e-3 : (k < 25 ? 5.5e-3 : 5.05e-3));
    if (k >= 40) y = k < 60 ? 19e-3 : 19.7e-3;
    const double us = (k >= 10 && k < 15) || (k >= 20 && k < 22) || (k >= 40 && k < 45) ? 1.0 : 0.0;
    const double ue = k == 25 ? 0.5 : 0.0;
    const double err = k < 10 ? 0.0 : (k < 40 ? (k == 30 ? 5000.0 : 1000.0) : 2000.0);
    for (auto [i, v] : std::vector<std::pair<int, double>>{{0, t}, {1, ref}, {2, y}, {3, 2e5}, {4, us}, {5, ue}, {6, 0.0}, {7, 2e5 + err}}) {
      r.trace.columns[static_cast<std::size_t>(i)].push_back(v);
    }
  }
  r.valve_openings = 4;
  return r;
}

std::vector<std::string> failures(const sim::MetricsSettings& s) {
  std::vector<std::string> out;
  for (const auto& st : sim::step_responses(s, hand_made().trace)) out.push_back(st.failed == nullptr ? "meets" : st.failed);
  return out;
}
}  // namespace

TEST(Requirements, EachStepIsJudgedByTheCriteriaOfTheRequirement) {
  const sim::MetricsSettings d{};  // 2.2.1
  const auto steps = sim::step_responses(d, hand_made().trace);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_NEAR(steps[0].reach_time, 0.05, 1e-12);
  EXPECT_NEAR(steps[0].overshoot, 0.5e-3, 1e-15);
  EXPECT_EQ(steps[0].openings, 3);
  EXPECT_EQ(steps[0].pressure_error, 5000.0);
  EXPECT_EQ(steps[0].from, 0.0);
  EXPECT_TRUE(steps[0].judged);
  EXPECT_EQ(steps[1].overshoot, 0.0);
  EXPECT_EQ(steps[1].openings, 1);
  EXPECT_EQ(steps[1].pressure_error, 2000.0);
  EXPECT_EQ(steps[1].from, 5e-3);
  EXPECT_FALSE(steps[1].judged);  // outside the engagement zone: 2.2.1 does not judge it
  EXPECT_EQ(failures(d), (std::vector<std::string>{"meets", "reach"}));

  auto s = d;
  s.reach_time = 0.04;
  EXPECT_EQ(failures(s)[0], "reach");
  s = d;
  s.overshoot = 0.4e-3;
  EXPECT_EQ(failures(s)[0], "overshoot");
  s.overshoot = 0.5e-3;
  EXPECT_EQ(failures(s)[0], "meets");
  s = d;
  s.openings_per_step = 2;
  EXPECT_EQ(failures(s)[0], "openings");
  s.openings_per_step = 3;
  EXPECT_EQ(failures(s)[0], "meets");
  s = d;
  s.pressure_error = 4000.0;
  EXPECT_EQ(failures(s)[0], "pressure");
  s.pressure_error = 5000.0;
  EXPECT_EQ(failures(s)[0], "meets");
  s = d;
  s.tolerance_engage = 0.05e-3;  // the band: 4.9 mm is outside it, the steady-state error 0.05 mm is not under it
  EXPECT_EQ(failures(s)[0], "reach");
  // by step size: 15 mm steps get 0.25 s, 5 mm steps keep 0.1 s
  s = d;
  s.reach_by_size[0] = {10e-3, 0.25};
  s.reach_sizes = 1;
  EXPECT_EQ(failures(s), (std::vector<std::string>{"meets", "meets"}));
  EXPECT_EQ(s.required_reach_time(5e-3), 0.1);
  EXPECT_EQ(s.required_reach_time(15e-3), 0.25);
  s.reach_by_size[0] = {1e-3, 0.04};  // every step from 1 mm: 0.04 s
  EXPECT_EQ(failures(s), (std::vector<std::string>{"reach", "reach"}));
}

TEST(Requirements, TheRunsSharesAndVerdict) {
  auto r = hand_made();
  sim::MetricsSettings s{};
  auto m = sim::compute_metrics(s, r);
  EXPECT_EQ(m.engagement_steps_meeting_requirement.value(), 1.0);
  EXPECT_EQ(m.steps_meeting_requirement.value(), 1.0);
  EXPECT_EQ(m.steps_failing_requirement.value(), 0);
  EXPECT_EQ(m.requirement_met.value(), 1);
  EXPECT_NEAR(m.valve_openings_per_s.value(), 4 / 0.69, 1e-12);
  s.judge_all_steps = true;  // the 20 mm step is judged too and misses 0.1 s
  m = sim::compute_metrics(s, r);
  EXPECT_EQ(m.engagement_steps_meeting_requirement.value(), 1.0);
  EXPECT_EQ(m.steps_meeting_requirement.value(), 0.5);
  EXPECT_EQ(m.steps_failing_requirement.value(), 1);
  EXPECT_EQ(m.requirement_met.value(), 0);
  s = {};
  s.openings_per_s = 5.0;  // every step meets it, the run opens the valves 5.8 times a second
  m = sim::compute_metrics(s, r);
  EXPECT_EQ(m.steps_meeting_requirement.value(), 1.0);
  EXPECT_EQ(m.requirement_met.value(), 0);
  // steps.csv: a row per step, the verdict and its reason
  const std::string csv = io::steps_csv(sim::step_responses(sim::MetricsSettings{}, r.trace));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
  EXPECT_NE(csv.find("\n0.1,0,0.005,1,1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",3,5000,1,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",1,2000,0,reach\n"), std::string::npos) << csv;
}

TEST(Requirements, TheTableIsReadWrittenAndRefusedNamingTheKey) {
  const std::string base = "[plant]\npreset = \"thesis-ch6\"\n[reference]\nkind = \"clutch-sequence\"\n[requirements]\n";
  const auto s = app::parse_scenario(base + "steps = \"all\"\nreach_time_s = 0.12\nreach_time_by_step = [[0.0, 0.08], [0.01, 0.15]]\n"
                                            "overshoot_m = 3e-4\nopenings_per_step = 2.0\n",
                                     "r.toml");
  const auto& m = s.config.metrics;
  EXPECT_TRUE(m.judge_all_steps);
  EXPECT_EQ(m.reach_time, 0.12);
  EXPECT_EQ(m.reach_sizes, 2);
  EXPECT_EQ(m.required_reach_time(0.005), 0.08);
  EXPECT_EQ(m.required_reach_time(0.02), 0.15);
  EXPECT_EQ(m.overshoot, 3e-4);
  EXPECT_EQ(m.openings_per_step, 2.0);
  EXPECT_FALSE(std::isfinite(m.openings_per_s));
  std::ostringstream out;
  io::write_scenario(out, s);
  EXPECT_NE(out.str().find("reach_time_by_step = [[0.0, 0.08], [0.01, 0.15]]"), std::string::npos) << out.str();
  EXPECT_EQ(out.str().find("\nopenings_per_s ="), std::string::npos) << "a bound that is none is left out";
  const auto back = app::parse_scenario(out.str(), "back.toml");
  std::ostringstream again;
  io::write_scenario(again, back);
  EXPECT_EQ(again.str(), out.str());

  auto refused = [&](const std::string& lines) {
    try {
      app::parse_scenario(base + lines, "r.toml");
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused("reach_time_by_step = [[0.01, 0.1], [0.005, 0.2]]\n").find("r.toml:6:"), std::string::npos);
  EXPECT_NE(refused("reach_time_by_step = [[0.01, 0.1], [0.005, 0.2]]\n").find("requirements.reach_time_by_step: step sizes must increase strictly"),
            std::string::npos);
  EXPECT_NE(refused("reach_time_by_step = [0.01, 0.1]\n").find("each entry must be [size_m, time_s]"), std::string::npos);
  EXPECT_NE(refused("reach_time_s = 0.0\n").find("requirements.reach_time_s"), std::string::npos);
  EXPECT_NE(refused("overshoot_m = -1e-3\n").find("requirements.overshoot_m"), std::string::npos);
  EXPECT_NE(refused("steps = \"some\"\n").find("\"engagement\", \"all\""), std::string::npos);
  EXPECT_NE(refused("reach_m = 1.0\n").find("requirements.reach_m: unknown key"), std::string::npos);
}

TEST(Requirements, BoundNamesTheStepsTheRequirementMakesImpossible) {
  const std::string main_job = kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml";
  // 2.2.1: every engagement step of the clutch sequence can reach within 0.1 s
  const auto ok = app::bound(app::load_scenario(main_job), main_job);
  EXPECT_EQ(ok.impossible_steps(), 0);
  // 70 ms: the 20 -> 8 mm step needs 72.5 ms with the valve fully open
  const auto tight = app::bound(app::load_scenario(main_job, {"requirements.reach_time_s=0.07"}), main_job);
  ASSERT_EQ(tight.impossible_steps(), 1);
  for (const auto& st : tight.bound.steps) {
    if (st.t_start >= tight.cycle_length) continue;
    EXPECT_EQ(tight.impossible(st), st.from == 20e-3 && st.to == 8e-3) << st.from << " -> " << st.to;
    if (tight.impossible(st)) {
      EXPECT_GT(st.reach_time, 0.07);
    }
  }
  const std::string json = app::to_json(tight.record());
  EXPECT_NE(json.find("\"impossible_steps\": 1"), std::string::npos) << json;
}
