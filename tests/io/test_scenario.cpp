// SPDX-License-Identifier: Apache-2.0
// Scenario validation: unknown keys, wrong types, NaN, ranges, cross-checks, --set, and the
// resolved write-back reproducing every value.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <sstream>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"
#include "scenario_error.hpp"

using namespace epclutch;
using io::InputError;

namespace {
const std::string kBase = "[plant]\npreset = \"thesis-ch6\"\n[simulation]\nduration_s = 0.1\n";
}  // namespace

TEST(Scenario, PresetAndOverride) {
  const auto s = app::parse_scenario("[plant]\npreset = \"thesis-ch6\"\nmass_kg = 12\ntheta = [3.5, 6]\n[simulation]\nduration_s = 1\n", "s.toml");
  EXPECT_EQ(s.config.plant.mass, 12.0);
  EXPECT_EQ(s.config.plant.load.theta[0], 3.5);
  EXPECT_EQ(s.config.plant.friction.coulomb, 200.0);  // Table 6.1
  EXPECT_EQ(s.config.valves.supply_delay, 2e-3);      // 6.1.1 default
  EXPECT_EQ(s.config.duration, 1.0);
}

TEST(Scenario, UnknownKeyAndTable) {
  auto e = scenario_error(kBase + "[plant2]\n");
  EXPECT_EQ(e.key(), "plant2");
  EXPECT_EQ(e.line(), 5);
  e = scenario_error("[plant]\npreset = \"thesis-ch6\"\nmas_kg = 1\n[simulation]\nduration_s = 1\n");
  EXPECT_EQ(e.key(), "plant.mas_kg");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(std::string(e.what()).find("s.toml:3:1: plant.mas_kg: unknown key"), std::string::npos) << e.what();
}

TEST(Scenario, WrongTypeNaNAndRanges) {
  EXPECT_EQ(scenario_error(kBase + "[sensors]\npressure = 1\n").key(), "sensors.pressure");
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\nmass_kg = \"ten\"\n").key(), "plant.mass_kg");
  auto e = scenario_error("[plant]\npreset = \"thesis-ch6\"\nmass_kg = nan\n");
  EXPECT_NE(e.message().find("finite"), std::string::npos);
  e = scenario_error("[plant]\npreset = \"thesis-ch6\"\nmass_kg = -10\n");
  EXPECT_EQ(e.key(), "plant.mass_kg");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\nvolume_a0_m3 = 0\n").key(), "plant.volume_a0_m3");
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\nconductance_supply = -1e-9\n").key(), "plant.conductance_supply");
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\nduty_start_supply = 1.2\n").key(), "plant.duty_start_supply");
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\ntheta = [1, 2, 3]\n").key(), "plant.theta");
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch9\"\n").key(), "plant.preset");
  EXPECT_EQ(scenario_error("[plant]\nmass_kg = 1\n").key(), "plant.preset");
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\nmass_kg = = 3\n").line(), 3);  // TOML syntax error
}

TEST(Scenario, CrossChecks) {
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\narea_rod_m2 = 1e-3\n").key(), "plant.area_rod_m2");
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\nvolume_b0_m3 = 1.2e-4\n").key(), "plant.volume_b0_m3");
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\nsupply_pressure_pa = 9e4\n").key(), "plant.supply_pressure_pa");
  auto e = scenario_error("[plant]\npreset = \"thesis-ch6\"\nstep_s = 3e-4\n[simulation]\nduration_s = 1\n");
  EXPECT_EQ(e.key(), "plant");
  EXPECT_NE(e.message().find("divide"), std::string::npos);
  e = scenario_error("[plant]\npreset = \"thesis-ch6\"\nstep_s = 1e-3\n[sensors]\nsample_period_s = 5e-4\n[simulation]\nduration_s = 1\n");
  EXPECT_NE(e.message().find("larger than the sample period"), std::string::npos);
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\nload_knots_m = [0, 0.008, 0.0005]\n").key(), "plant.load_knots_m");
  EXPECT_EQ(scenario_error("[plant]\npreset = \"thesis-ch6\"\n").key(), "simulation.duration_s");
  auto fb = scenario_error(kBase + "[controller]\nkind = \"local\"\npreset = \"pre-prototype\"\n[reference]\nkind = \"clutch-sequence\"\n");
  EXPECT_EQ(fb.key(), "controller");
  EXPECT_NE(fb.message().find("pressure = true"), std::string::npos);
  EXPECT_NE(scenario_error(kBase + "[controller]\nkind = \"pd-pwm\"\n").message().find("[reference]"), std::string::npos);
  EXPECT_EQ(scenario_error(kBase + "[controller]\nkind = \"local\"\npreset = \"pre-prototype\"\nepsilon = 1e-3\n").key(), "controller.epsilon");
  EXPECT_EQ(scenario_error(kBase + "[controller]\nkind = \"dual-mode\"\npreset = \"pre-prototype\"\nepsilon = \"big\"\n").key(), "controller.epsilon");
  EXPECT_EQ(scenario_error(kBase + "[controller]\nkind = \"global\"\npreset = \"proto\"\n").key(), "controller.preset");
  EXPECT_EQ(scenario_error(kBase + "[controller]\nkind = \"pd-pwm\"\nkp = -1\n").key(), "controller.kp");
  EXPECT_EQ(scenario_error(kBase + "[controller]\nkind = \"pd-pwm\"\nalpha2 = 1\n").key(), "controller.alpha2");
  EXPECT_EQ(scenario_error(kBase + "[controller]\nkind = \"open-loop\"\n").key(), "controller.kind");
  EXPECT_EQ(scenario_error(kBase + "[reference]\nkind = \"steps\"\nsteps = [[0, 0.01], [0.1, 0.03]]\nlength_s = 1\n").key(), "reference.steps");
  EXPECT_EQ(scenario_error(kBase + "[faults]\nsensor_stuck = true\n").key(), "faults.sensor_stuck");
}

TEST(Scenario, SetOverridesAndTheirErrors) {
  const auto s = app::parse_scenario(kBase, "s.toml", {"plant.theta=[5,9]", "plant.integrator=rk4", "sensors.pressure=true"});
  EXPECT_EQ(s.config.plant.load.theta[1], 9.0);
  EXPECT_EQ(s.config.integrator.kind, plant::Integrator::Rk4);
  EXPECT_TRUE(s.config.sensors.pressure);
  auto e = scenario_error(kBase, {"plant.mass_kg=-1"});
  EXPECT_EQ(e.file(), "--set");
  EXPECT_EQ(e.key(), "plant.mass_kg");
  EXPECT_EQ(scenario_error(kBase, {"nonsense"}).file(), "--set");
  EXPECT_EQ(scenario_error(kBase, {"plant.bogus=1"}).key(), "plant.bogus");
}

TEST(Scenario, LoadBasisSwitchBringsItsDefaults) {
  const auto s = app::parse_scenario(kBase, "s.toml", {"plant.load_basis=exponential", "plant.load_exp_k_n=3500"});
  EXPECT_EQ(s.config.plant.load.basis.kind(), physics::LoadBasisKind::Exponential);
  EXPECT_EQ(s.config.plant.load.basis.exponential_params().k, 3500.0);
  EXPECT_EQ(s.config.plant.load.basis.exponential_params().l, 500.0);
  EXPECT_EQ(scenario_error(kBase, {"plant.load_exp_k_n=3500"}).key(), "plant.load_exp_k_n");
}

TEST(Scenario, SwitchedControllerFromPresetWithOverrides) {
  const std::string text = kBase + "[sensors]\npressure = true\n[reference]\nkind = \"clutch-sequence\"\n"
                                   "[controller]\nkind = \"dual-mode\"\npreset = \"prototype\"\nload_exp_k_n = 6500\nepsilon = 2e-4\n";
  const auto s = app::parse_scenario(text, "s.toml");
  const auto* dm = std::get_if<control::DualModeControllerParams>(&s.config.controller);
  ASSERT_NE(dm, nullptr);
  EXPECT_EQ(dm->local.k, 10.0);                                  // Table 4.3 prototype
  EXPECT_EQ(dm->model.load.basis.exponential_params().k, 6500.0);
  EXPECT_EQ(dm->model.load.basis.exponential_params().l, 700.0);
  EXPECT_EQ(dm->epsilon, 2e-4);
  std::ostringstream out;
  io::write_scenario(out, s);
  const auto b = app::parse_scenario(out.str(), "resolved.toml");
  const auto& bm = std::get<control::DualModeControllerParams>(b.config.controller);
  EXPECT_EQ(bm.epsilon, 2e-4);
  EXPECT_EQ(bm.local.beta1, dm->local.beta1);
  EXPECT_EQ(bm.model.load.basis.exponential_params().k, 6500.0);
}

// Every kind name of the variants is accepted, an unknown one is an input error (never a default).
TEST(Scenario, EveryKindNameIsKnownAndAnUnknownOneIsAnError) {
  for (auto name : kind_names<control::ControllerParams>()) {
    const auto p = kind_by_name<control::ControllerParams>(name);
    ASSERT_TRUE(p.has_value()) << name;
    EXPECT_EQ(kind_name(*p), name);
  }
  for (auto name : kind_names<estimation::EstimatorParams>()) EXPECT_EQ(kind_name(*kind_by_name<estimation::EstimatorParams>(name)), name);
  EXPECT_FALSE(kind_by_name<control::ControllerParams>("dual-mod").has_value());
  EXPECT_FALSE(kind_by_name<estimation::EstimatorParams>("full-ordr").has_value());
  EXPECT_EQ(scenario_error(kBase + "[controller]\nkind = \"bang-bang\"\n").key(), "controller.kind");
  EXPECT_EQ(scenario_error(kBase + "[observer]\nkind = \"kalman\"\n").key(), "observer.kind");
  // the scenario's kinds are the variants' alternatives, by name
  const auto s = app::parse_scenario(kBase + "[observer]\nkind = \"reduced-order\"\n[controller]\nkind = \"global\"\npreset = \"pre-prototype\"\n"
                                            "[reference]\nkind = \"clutch-sequence\"\n", "s.toml");
  EXPECT_EQ(kind_name(s.config.controller), "global");
  EXPECT_EQ(kind_name(s.config.estimator), "reduced-order");
}

TEST(Scenario, ResolvedWriteBackReproducesEveryValue) {
  const std::string text = kBase + "[valves]\npreset = \"prototype\"\n[sensors]\npressure = true\nposition_noise_correlation_s = 0.01\n"
                                   "[reference]\nkind = \"steps\"\nsteps = [[0, 0], [0.05, 0.006]]\nlength_s = 0.1\nrepeat = 3\n";
  const auto a = app::parse_scenario(text, "s.toml", {"plant.theta=[3.1, 6.7]", "plant.initial_position_m=0.001"}, 77);
  std::ostringstream out;
  io::write_scenario(out, a);
  const auto b = app::parse_scenario(out.str(), "resolved.toml");
  std::ostringstream again;
  io::write_scenario(again, b);
  EXPECT_EQ(out.str(), again.str());  // a fixed point: every value survives the round trip
  EXPECT_EQ(b.config.seed, 77u);
  EXPECT_EQ(b.config.plant.load.theta[1], 6.7);
  EXPECT_EQ(b.config.valves.supply_delay, 5e-3);
  EXPECT_EQ(b.config.reference->repeat, 3);
  EXPECT_EQ(b.config.duration, 0.1);
  EXPECT_EQ(b.config.sensors.position_noise_std, a.config.sensors.position_noise_std);
}

// Regression of a fuzz finding (docs/reliability.md): a dual-mode scenario without epsilon
// (so epsilon = "auto") and a misspelt key failed only after the attraction analysis (about a
// second, 17 s under ASan). The unknown key is reported before the analysis runs.
TEST(Scenario, AMisspeltKeyFailsBeforeTheAttractionAnalysis) {
  const std::string text =
      "[plant]\npreset = \"thesis-ch6\"\n[observer]\nkind = \"full-order\"\n[controller]\nkind = \"dual-mode\"\n"
      "preset = \"pre-prototype\"\nload_basis = \"thesis-ch3\"\nespnoil = 1.2e-6\n[reference]\nkind = \"clutch-sequence\"\n";
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)epclutch::app::parse_scenario(text, "typo.toml");
    FAIL() << "an unknown key must be an error";
  } catch (const epclutch::io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("espnoil"), std::string::npos) << e.what();
  }
  // the analysis alone takes about 0.9 s in release (17 s under ASan); parsing takes milliseconds
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
}

// The schema is written once: every key the writer writes, for every scenario of the project,
// is one the schema describes (so the keys document lists it), and the document is the schema.
TEST(Scenario, EveryWrittenKeyIsDescribedByTheSchema) {
  int keys = 0, files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() != ".toml") continue;
    const auto folder = entry.path().parent_path().filename();
    if (folder == "campaigns" || folder == "tuning") continue;  // campaign and tune files, not scenarios
    // a dual-mode epsilon given, not "auto" (the analysis takes a second); other kinds refuse it
    io::Scenario s;
    try {
      s = app::load_scenario(entry.path(), {"controller.epsilon=1.2e-6"});
    } catch (const io::InputError&) {
      s = app::load_scenario(entry.path());
    }
    std::ostringstream out;
    io::write_scenario(out, s);
    std::istringstream in(out.str());
    std::string line, table;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      if (line[0] == '[') {
        table = line.substr(1, line.find(']') - 1);
        continue;
      }
      const std::string key = line.substr(0, line.find(" = "));
      EXPECT_TRUE(io::scenario_key_described(table, key)) << entry.path() << ": [" << table << "] " << key;
      ++keys;
    }
    ++files;
  }
  EXPECT_GT(files, 30);
  EXPECT_GT(keys, 30 * 60);
  EXPECT_FALSE(io::scenario_key_described("plant", "mas_kg"));
}

TEST(Scenario, KeysDocumentIsTheSchema) {
  std::ifstream f(std::string(EPCLUTCH_SOURCE_DIR) + "/docs/scenario-keys.md");
  ASSERT_TRUE(f) << "docs/scenario-keys.md";
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string doc = ss.str();
  const auto at = doc.find("Choices:");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(doc.substr(at), io::scenario_keys_markdown())
      << "docs/scenario-keys.md is stale: regenerate it from `epclutch keys` (see its first lines)";
}
