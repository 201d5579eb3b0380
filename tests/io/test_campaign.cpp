// SPDX-License-Identifier: Apache-2.0
// Campaign files: what is read, and every bad file refused with its file, line and key.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "epclutch/io/campaign.hpp"
#include "epclutch/io/errors.hpp"

using namespace epclutch;

namespace {
const std::string kDir = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/campaigns";
const std::string kFile = kDir + "/test.toml";  // relative bases resolve from scenarios/campaigns

io::Campaign read(const std::string& text, const std::vector<std::string>& sets = {}) { return io::read_campaign_text(text, kFile, sets); }

struct Refusal {
  std::string file;
  long line = 0;
  std::string key, message;
};
Refusal refusal(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    (void)read(text, sets);
  } catch (const io::InputError& e) {
    return {e.file(), e.line(), e.key(), e.message()};
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return {};
}

const std::string kHead = "base = \"../thesis-ch6-observer-dual-mode.toml\"\nruns = 10\n";
}  // namespace

TEST(Campaign, ReadsDistributionsListsGridsAndConfigurations) {
  const auto c = read(kHead +
                      "seed = 7\n"
                      "[vary]\n"
                      "\"plant.theta\" = { dist = \"uniform\", low = [2.4, 5.0], high = [4.0, 7.5] }\n"
                      "\"plant.supply_pressure_pa\" = { dist = \"normal\", mean = 9.0e5, std = 0.3e5, low = 8.0e5, high = 10.0e5 }\n"
                      "\"valves.supply_delay_s\" = { values = [0.002, 0.003], grid = true }\n"
                      "\"plant.viscous_damping\" = { dist = \"lognormal\", mean = 2500.0, std = 300.0 }\n"
                      "[[compare]]\nname = \"thesis\"\n"
                      "[[compare]]\nname = \"ours\"\nbase = \"../epclutch-predictive-ekf.toml\"\nset = [\"observer.d0=2400.0\"]\n");
  EXPECT_EQ(c.runs, 10);
  EXPECT_EQ(c.seed, 7U);
  ASSERT_EQ(c.vary.size(), 4U);
  EXPECT_EQ(c.vary[0].kind, sim::VariedKey::Kind::Uniform);
  EXPECT_TRUE(c.vary[0].array);
  EXPECT_EQ(c.vary[0].dimension(), 2U);
  EXPECT_EQ(c.vary[1].kind, sim::VariedKey::Kind::Normal);
  EXPECT_FALSE(c.vary[1].array);
  EXPECT_TRUE(c.vary[2].grid);
  EXPECT_EQ(c.vary[3].kind, sim::VariedKey::Kind::LogNormal);
  EXPECT_TRUE(std::isinf(c.vary[3].high[0]));
  EXPECT_EQ(c.vary_lines[0], 5);
  ASSERT_EQ(c.configurations.size(), 2U);
  EXPECT_EQ(c.configurations[0].base.filename(), "thesis-ch6-observer-dual-mode.toml");
  EXPECT_EQ(c.configurations[1].base.filename(), "epclutch-predictive-ekf.toml");
  EXPECT_EQ(c.value_columns(), (std::vector<std::string>{"plant.theta_1", "plant.theta_2", "plant.supply_pressure_pa",
                                                         "valves.supply_delay_s", "plant.viscous_damping"}));
  // the sampled values go in as overrides that read back to the very same numbers
  const auto values = sim::sample_run(c.vary, c.seed, 3);
  const auto s = c.scenario(1, 3, values);
  EXPECT_EQ(s.config.plant.load.theta[0], values[0][0]);
  EXPECT_EQ(s.config.plant.load.theta[1], values[0][1]);
  EXPECT_EQ(s.config.plant.flow.supply_pressure, values[1][0]);
  EXPECT_EQ(s.config.valves.supply_delay, values[2][0]);
  EXPECT_EQ(s.config.seed, c.run_seed(3));
  EXPECT_EQ(s.controller_kind(), "predictive");
  // common random numbers: one seed per run for every configuration, different between runs
  EXPECT_EQ(c.scenario(0, 3, values).config.seed, s.config.seed);
  EXPECT_NE(c.run_seed(3), c.run_seed(4));
}

TEST(Campaign, SetOverridesRunsSeedAndScenarioKeysAndChangesTheFingerprint) {
  const std::string text = kHead + "[vary]\n\"plant.mass_kg\" = { dist = \"uniform\", low = 9.0, high = 11.0 }\n";
  const auto a = read(text);
  const auto b = read(text, {"runs=3", "seed=9", "simulation.duration_s=2.5"});
  EXPECT_EQ(b.runs, 3);
  EXPECT_EQ(b.seed, 9U);
  EXPECT_EQ(b.scenario(0, 0, sim::sample_run(b.vary, b.seed, 0)).config.duration, 2.5);
  EXPECT_NE(a.fingerprint(), b.fingerprint());
  EXPECT_EQ(a.fingerprint(), read(text).fingerprint());
  // a varied key cannot also be set
  const auto r = refusal(text, {"plant.mass_kg=10.0"});
  EXPECT_EQ(r.file, "--set");
  EXPECT_EQ(r.key, "plant.mass_kg");
  EXPECT_EQ(refusal(text, {"runs=0"}).key, "runs");
  EXPECT_EQ(refusal(text, {"runs=ten"}).key, "runs");
  EXPECT_EQ(refusal(text, {"bogus=1"}).key, "bogus");
}

TEST(Campaign, BadFilesNameTheFileLineAndKey) {
  struct Case {
    std::string text, key, words;
    long line;
  };
  const std::vector<Case> cases = {
      {kHead + "run = 5\n", "run", "unknown campaign key", 3},
      {"runs = 10\n", "base", "required", 0},
      {"base = \"../nope.toml\"\nruns = 10\n", "base", "not found", 1},
      {kHead.substr(0, kHead.find("runs")) + "runs = 0\n", "runs", "must be in [1,", 2},
      {kHead.substr(0, kHead.find("runs")) + "runs = 2.5\n", "runs", "must be an integer", 2},
      {kHead + "[vary]\n\"plant.mas_kg\" = { dist = \"uniform\", low = 1.0, high = 2.0 }\n", "vary.plant.mas_kg", "unknown scenario key", 4},
      {kHead + "[vary]\nplant.mass_kg = { dist = \"uniform\", low = 1.0, high = 2.0 }\n", "vary.plant", "in quotes", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { dist = \"uniform\", low = 12.0, high = 9.0 }\n", "vary.plant.mass_kg.low", "inverted", 4},
      {kHead + "[vary]\n\"plant.theta\" = { dist = \"uniform\", low = [1.0, 5.0], high = [2.0, 4.0] }\n", "vary.plant.theta.low",
       "element 2", 4},
      {kHead + "[vary]\n\"plant.theta\" = { dist = \"uniform\", low = [1.0, 5.0], high = [2.0, 6.0, 7.0] }\n", "vary.plant.theta.high",
       "array of 2", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { dist = \"gauss\", mean = 10.0, std = 1.0 }\n", "vary.plant.mass_kg.dist", "unknown distribution", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { dist = \"normal\", mean = 10.0, std = 0.0 }\n", "vary.plant.mass_kg.std", "> 0", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { dist = \"normal\", mean = 10.0, std = 0.1, low = 11.0, high = 12.0 }\n", "vary.plant.mass_kg.low",
       "keep", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { dist = \"lognormal\", mean = -1.0, std = 0.1 }\n", "vary.plant.mass_kg.mean", "> 0", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { dist = \"uniform\", low = 1.0 }\n", "vary.plant.mass_kg.high", "needs low and high", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { dist = \"uniform\", low = 1.0, high = 2.0, mean = 3.0 }\n", "vary.plant.mass_kg.mean", "uniform", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { values = [] }\n", "vary.plant.mass_kg.values", "non-empty", 4},
      {kHead + "[vary]\n\"plant.theta\" = { values = [[1.0, 2.0], [1.0]] }\n", "vary.plant.theta.values", "same shape", 4},
      {kHead + "[vary]\n\"controller.kind\" = { values = [\"local\", \"global\"] }\n", "vary.controller.kind.values", "[[compare]]", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { values = [1.0], grid = 1 }\n", "vary.plant.mass_kg.grid", "true or false", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = { dist = \"uniform\", low = 1.0, high = 2.0, step = 1 }\n", "vary.plant.mass_kg.step", "unknown key", 4},
      {kHead + "[vary]\n\"plant.mass_kg\" = 10.0\n", "vary.plant.mass_kg", "must be a table", 4},
      {kHead + "[vary]\n\"simulation.seed\" = { values = [1.0, 2.0] }\n", "vary.simulation.seed", "campaign's seed", 4},
      {kHead + "[[compare]]\nname = \"a b\"\n", "compare.name", "letters", 4},
      {kHead + "[[compare]]\nname = \"a\"\n[[compare]]\nname = \"a\"\n", "compare.name", "used twice", 6},
      {kHead + "[[compare]]\nset = []\n", "compare.name", "needs name", 3},
      {kHead + "[[compare]]\nname = \"a\"\nset = [\"plant.mass_kg\"]\n", "compare.set", "TABLE.KEY=VALUE", 5},
      {kHead + "[[compare]]\nname = \"a\"\nset = [\"plant.mass_kg=-1.0\"]\n", "compare.a.set", "plant.mass_kg", 3},
      {kHead + "[vary]\n\"plant.mass_kg\" = { values = [9.0, 10.0] }\n[[compare]]\nname = \"a\"\nset = [\"plant.mass_kg=10.0\"]\n", "compare.set",
       "varied", 7},
  };
  // a grid of 2^64 points (8 keys of 256 values): its size wrapped to 0 and a run divided by it
  std::string grid = kHead + "[vary]\n";
  for (const char* key : {"mass_kg", "area_a_m2", "area_b_m2", "volume_a0_m3", "volume_b0_m3", "temperature_k", "density_kg_m3", "coulomb_friction_n"}) {
    grid += fmt::format("\"plant.{}\" = {{ grid = true, values = [", key);
    for (int i = 0; i < 256; ++i) grid += fmt::format("{}{}", i == 0 ? "" : ", ", 1.0 + 1e-3 * i);
    grid += "] }\n";
  }
  std::vector<Case> all = cases;
  all.push_back({grid, "vary", "more points than a campaign may have runs", 3});
  for (const auto& c : all) {
    SCOPED_TRACE(c.text.substr(0, 300));
    const auto r = refusal(c.text);
    EXPECT_EQ(r.file, kFile);
    EXPECT_EQ(r.key, c.key) << r.message;
    EXPECT_EQ(r.line, c.line) << r.message;
    EXPECT_NE(r.message.find(c.words), std::string::npos) << r.message;
  }
}
