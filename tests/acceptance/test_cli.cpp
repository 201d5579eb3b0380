// SPDX-License-Identifier: Apache-2.0
// Acceptance tests: run the epclutch CLI as a user would, on scenario files and logs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "cli.hpp"
#include "epclutch/io/csv.hpp"

namespace fs = std::filesystem;

namespace {
using namespace epclutch_acceptance;

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

const std::string kSrc = EPCLUTCH_SOURCE_DIR;
const std::string kCommands = kSrc + "/scenarios/data/thesis-ch6-validation-commands.csv";

// Asserts a bad-input run: exit 2, one message naming file (and line) and key, no output folder.
void expect_bad_input(const CliRun& r, const fs::path& out, const std::string& where, const std::string& key) {
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << "expected '" << where << "' in: " << r.err;
  EXPECT_NE(r.err.find(key), std::string::npos) << "expected key '" << key << "' in: " << r.err;
  EXPECT_FALSE(fs::exists(out)) << "nothing may be written on failure";
  for (const auto& entry : fs::directory_iterator(out.parent_path())) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << "leftover " << entry.path();
  }
}
}  // namespace

TEST(Cli, PresetsListsEveryPresetWithItsSource) {
  const auto d = work_dir();
  const CliRun r = cli("presets", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* name : {"thesis-ch4", "Table 4.2", "thesis-ch5", "Table 5.1", "thesis-ch6", "Table 6.1", "thesis-appendix-a",
                           "pre-prototype", "prototype", "ideal", "Table 4.3", "controller presets"}) {
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
  }
}

TEST(Cli, LoadCurvePrintsBasisAndForce) {
  const auto d = work_dir();
  const CliRun r = cli("load-curve --basis thesis-ch3 --theta 4,5 --from 0 --to 0.01 --step 0.005", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')), "y_m,phi_1,phi_2,f_l_N");
  EXPECT_NE(r.out.find("0.01,"), std::string::npos);
  const std::string last = r.out.substr(r.out.rfind('\n', r.out.size() - 2) + 1);
  EXPECT_NEAR(std::stod(last.substr(last.rfind(',') + 1)), 3725.0, 1e-9) << r.out;  // 4 * 400 + 5 * 425 beyond 8 mm
  // the basis over other knots (an actuator of another stroke, Figure 3.3's shifted knots)
  const CliRun k = cli("load-curve --basis thesis-ch3 --theta 4,5 --knots 0,0.002,0.008 --from 0.005 --to 0.0051 --step 0.001", d);
  const CliRun k0 = cli("load-curve --basis thesis-ch3 --theta 4,5 --from 0.005 --to 0.0051 --step 0.001", d);
  ASSERT_EQ(k.rc, 0) << k.err;
  EXPECT_EQ(k.out.substr(0, k.out.find('\n')), "y_m,phi_1,phi_2,f_l_N");
  EXPECT_NE(k.out, k0.out) << "the knots change the basis";
  const CliRun kb = cli("load-curve --basis thesis-ch3 --knots 0.001,0.0005,0.007", d);
  EXPECT_EQ(kb.rc, 2);
  EXPECT_NE(kb.err.find("--knots"), std::string::npos) << kb.err;
  EXPECT_EQ(cli("load-curve --basis appendix-a --theta 1,2", d).rc, 2);
  EXPECT_EQ(cli("load-curve --basis nonsense", d).rc, 2);
  const CliRun e = cli("load-curve --basis exponential", d);
  EXPECT_EQ(e.rc, 0);
  EXPECT_EQ(e.out.substr(0, e.out.find('\n')), "y_m,phi_1,f_l_N");
  // a measured table (the basis's own curve at theta = (3, 7), sampled every 0.5 mm): its fit
  // gives that curve back, and the note says the weights
  const CliRun g = cli("load-curve --basis thesis-ch3 --theta 3,7 --from 0 --to 0.02 --step 0.0005", d);
  ASSERT_EQ(g.rc, 0) << g.err;
  std::string table = g.out;
  table.replace(0, table.find('\n'), "y_m,phi_1,phi_2,f_n");
  write(d / "table.csv", table);
  const CliRun t = cli("load-curve --basis thesis-ch3 --table " + (d / "table.csv").string() + " --from 0 --to 0.02 --step 0.0005", d);
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_NE(t.err.find("theta"), std::string::npos) << t.err;
  const auto fitted = epclutch::io::parse_csv(t.out, "fitted"), truth = epclutch::io::parse_csv(g.out, "truth");
  const auto& ff = fitted.columns[static_cast<std::size_t>(fitted.require("f_l_N"))];
  const auto& ft = truth.columns[static_cast<std::size_t>(truth.require("f_l_N"))];
  ASSERT_EQ(ff.size(), ft.size());
  for (std::size_t i = 0; i < ff.size(); ++i) EXPECT_NEAR(ff[i], ft[i], 1e-6 * (1.0 + std::abs(ft[i]))) << i;
  EXPECT_EQ(cli("load-curve --basis thesis-ch3 --theta 3,7 --table " + (d / "table.csv").string(), d).rc, 2);
  write(d / "bad.csv", "y_m,f_n\n0.002,10\n0.001,20\n0.003,30\n");
  const CliRun b = cli("load-curve --basis thesis-ch3 --table " + (d / "bad.csv").string(), d);
  EXPECT_EQ(b.rc, 2);
  EXPECT_NE(b.err.find("bad.csv:3"), std::string::npos) << b.err;
}

TEST(Cli, ReplayWithThesisCh6IsPhysicallySoundAndReproducible) {
  const auto d = work_dir();
  const fs::path out = d / "run";
  const CliRun r = cli("replay " + kCommands + " --plant thesis-ch6 --out " + out.string() + " --quiet", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* f : {"trace.csv", "metrics.json", "scenario.toml", "commands.csv"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto t = epclutch::io::read_csv(out / "trace.csv");
  const auto& pa = t.columns[static_cast<std::size_t>(t.require("p_a_pa"))];
  const auto& y = t.columns[static_cast<std::size_t>(t.require("y_m"))];
  ASSERT_EQ(t.rows(), 1201u);
  for (std::size_t i = 0; i < t.rows(); ++i) {
    ASSERT_GE(pa[i], 0.9e5);
    ASSERT_LE(pa[i], 9.5e5);
    ASSERT_GE(y[i], 0.0);
    ASSERT_LE(y[i], 0.025);
  }
  const std::string metrics = slurp(out / "metrics.json");
  for (const char* k : {"\"duration_s\"", "\"samples\"", "\"input_switches\"", "\"valve_openings\"", "\"realtime_factor\""}) {
    EXPECT_NE(metrics.find(k), std::string::npos) << k;
  }
  // the resolved scenario reproduces the run bit for bit
  const fs::path again = d / "again";
  const CliRun r2 = cli("simulate " + (out / "scenario.toml").string() + " --out " + again.string() + " --quiet", d);
  ASSERT_EQ(r2.rc, 0) << r2.err;
  EXPECT_EQ(slurp(out / "trace.csv"), slurp(again / "trace.csv"));
  EXPECT_EQ(slurp(out / "scenario.toml"), slurp(again / "scenario.toml"));
  // an existing folder is replaced only with --force
  const CliRun r3 = cli("simulate " + (out / "scenario.toml").string() + " --out " + again.string() + " --quiet", d);
  EXPECT_EQ(r3.rc, 2);
  EXPECT_NE(r3.err.find("--force"), std::string::npos);
  EXPECT_EQ(cli("simulate " + (out / "scenario.toml").string() + " --out " + again.string() + " --quiet --force", d).rc, 0);
}

TEST(Cli, ReferenceGeneratorsAndTheirWriteBack) {
  const auto d = work_dir();
  write(d / "ref.csv", "t_s,ref_m\n0,0\n0.02,0.005\n0.05,0.002\n");
  const std::string head = "[plant]\npreset = \"thesis-ch6\"\n[controller]\nkind = \"open-loop\"\ncommands = \"" + kCommands + "\"\n";
  write(d / "csv.toml", head + "[reference]\nkind = \"csv\"\nfile = \"ref.csv\"\nrepeat = 2\n");
  write(d / "steps.toml", head + "[reference]\nkind = \"steps\"\nsteps = [[0, 0], [0.02, 0.005], [0.05, 0.002]]\nlength_s = 0.08\nrepeat = 2\n");
  for (const char* name : {"csv", "steps"}) {
    SCOPED_TRACE(name);
    const fs::path out = d / (std::string(name) + "-run");
    const CliRun r = cli("simulate " + (d / (std::string(name) + ".toml")).string() + " --out " + out.string() + " --quiet", d);
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto t = epclutch::io::read_csv(out / "trace.csv");
    const auto& ref = t.columns[static_cast<std::size_t>(t.require("ref_m"))];
    // csv: the last set point holds for the last interval (length 0.08 s); two cycles = 0.16 s
    ASSERT_EQ(t.rows(), 161u);
    EXPECT_EQ(ref[10], 0.0);
    EXPECT_EQ(ref[30], 0.005);
    EXPECT_EQ(ref[60], 0.002);
    EXPECT_EQ(ref[110], 0.005);
    EXPECT_NE(slurp(out / "metrics.json").find("mean_abs_position_error_m"), std::string::npos);
    const fs::path again = d / (std::string(name) + "-again");
    ASSERT_EQ(cli("simulate " + (out / "scenario.toml").string() + " --out " + again.string() + " --quiet", d).rc, 0);
    EXPECT_EQ(slurp(out / "trace.csv"), slurp(again / "trace.csv"));
  }
}

TEST(Cli, SeedChangesNoiseOnlyAndSameSeedIsBitIdentical) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-ch6-model-validation.toml";
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "a").string() + " --quiet --seed 3", d).rc, 0);
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "b").string() + " --quiet --seed 3", d).rc, 0);
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "c").string() + " --quiet --seed 4", d).rc, 0);
  EXPECT_EQ(slurp(d / "a" / "trace.csv"), slurp(d / "b" / "trace.csv"));
  EXPECT_NE(slurp(d / "a" / "trace.csv"), slurp(d / "c" / "trace.csv"));
}

TEST(Cli, BadScenariosExitTwoNamingFileLineAndKey) {
  const auto d = work_dir();
  const fs::path out = d / "out";
  struct Case {
    std::string text, where, key;
  };
  const std::string head = "[plant]\npreset = \"thesis-ch6\"\n";
  const std::vector<Case> cases = {
      {head + "mass_kg = -10\n", "bad.toml:3", "plant.mass_kg"},                                      // negative mass
      {head + "volume_a0_m3 = -1e-4\n", "bad.toml:3", "plant.volume_a0_m3"},                          // negative volume
      {head + "conductance_exhaust = -2e-8\n", "bad.toml:3", "plant.conductance_exhaust"},            // negative conductance
      {head + "mass_kg = nan\n", "bad.toml:3", "plant.mass_kg"},                                      // NaN
      {head + "mass_kg = \"ten\"\n", "bad.toml:3", "plant.mass_kg"},                                  // wrong type
      {head + "colour = \"red\"\n", "bad.toml:3", "plant.colour"},                                    // unknown key
      {head + "[sensor]\n", "bad.toml:3", "sensor"},                                                  // unknown table
      {head + "step_s = 2e-3\n", "bad.toml", "plant.step_s"},                                         // step larger than 1 ms
      {head + "step_s = 1e-3\n[sensors]\nsample_period_s = 5e-4\n[simulation]\nduration_s = 1\n", "bad.toml", "plant"},  // step > sample period
      {head + "duty_full_supply = 1.5\n", "bad.toml:3", "plant.duty_full_supply"},                    // duty outside [0, 1]
      {head + "[controller]\nkind = \"open-loop\"\ncommands = \"missing.csv\"\n", "bad.toml:5", "controller.commands"},
      {"[plant\n", "bad.toml:1", ""},                                                                 // TOML syntax
  };
  for (const auto& c : cases) {
    write(d / "bad.toml", c.text);
    SCOPED_TRACE(c.text);
    expect_bad_input(cli("simulate " + (d / "bad.toml").string() + " --out " + out.string(), d), out, c.where, c.key);
  }
  // --set errors name --set and the key
  write(d / "ok.toml", head + "[simulation]\nduration_s = 0.01\n");
  expect_bad_input(cli("simulate " + (d / "ok.toml").string() + " --set plant.mass_kg=-1 --out " + out.string(), d), out, "--set",
                   "plant.mass_kg");
  expect_bad_input(cli("simulate " + (d / "missing.toml").string() + " --out " + out.string(), d), out, "missing.toml", "");
}

TEST(Cli, BadCommandCsvsExitTwoNamingLineAndColumn) {
  const auto d = work_dir();
  const fs::path out = d / "out";
  struct Case {
    std::string text, where, key;
  };
  const std::vector<Case> cases = {
      {"t_s,u_supply\n0,1\n0.001,0\n", "bad.csv:1", "u_exhaust"},                       // missing column
      {"t_s,u\n0,1\n0.001,x\n", "bad.csv:3", "u"},                                       // non-numeric
      {"t_s,u\n0,1\n0.001,nan\n", "bad.csv:3", "u"},                                     // NaN
      {"t_s,u\n0,1\n0.002,0\n0.001,1\n", "bad.csv:4", "t_s"},                            // non-increasing
      {"t_s,u\n0,1\n0.001,0\n0.003,1\n", "bad.csv:4", "t_s"},                            // irregular
      {"t_s,u_supply,u_exhaust\n0,1.2,0\n0.001,0,0\n", "bad.csv:2", "u_supply"},         // duty outside [0, 1]
      {"", "bad.csv:1", ""},                                                             // empty
  };
  for (const auto& c : cases) {
    write(d / "bad.csv", c.text);
    SCOPED_TRACE(c.text);
    expect_bad_input(cli("replay " + (d / "bad.csv").string() + " --plant thesis-ch6 --out " + out.string(), d), out, c.where, c.key);
  }
  expect_bad_input(cli("replay " + kCommands + " --plant thesis-ch99 --out " + out.string(), d), out, "--plant", "thesis-ch99");
}

// A step that makes the integration diverge is bad input, found by a 0.1 s probe before the
// run (exit 2); trouble that appears only in the run exits 1 (Cli.ObserverBlowUpExitsOneNamingTheObserver).
TEST(Cli, UnstableStepIsRefusedBeforeTheRun) {
  const auto d = work_dir();
  const fs::path out = d / "out";
  // a 1 g piston: D dt / M = 250 at the 0.1 ms Euler step, which diverges
  const CliRun r = cli("replay " + kCommands + " --plant thesis-ch6 --set plant.mass_kg=1e-3 --out " + out.string(), d);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("step_s = 0.0001 s is too large"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("t = "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // the preset's 10 kg piston passes the same probe
  EXPECT_EQ(cli("replay " + kCommands + " --plant thesis-ch6 --out " + (d / "ok").string() + " --quiet", d).rc, 0);
}

TEST(Cli, HelpOnEveryCommand) {
  const auto d = work_dir();
  for (const char* c : {"", "simulate ", "replay ", "load-curve ", "presets ", "analyze ", "observe ", "bound ", "ecu-config "}) {
    const CliRun r = cli(std::string(c) + "--help", d);
    EXPECT_EQ(r.rc, 0) << c;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << c;
  }
  EXPECT_EQ(cli("frobnicate", d).rc, 2);
}

TEST(Cli, EveryScenarioRunsAndWritesItsMetrics) {
  const auto d = work_dir();
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kSrc + "/scenarios")) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    const std::string text = slurp(entry.path());
    // closed-loop scenarios shortened to one clutch sequence for CI
    const std::string shorten = text.find("[reference]") != std::string::npos ? " --set reference.repeat=1" : "";
    const fs::path out = d / entry.path().stem();
    const CliRun r = cli("simulate " + entry.path().string() + " --out " + out.string() + " --quiet" + shorten, d);
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string m = slurp(out / "metrics.json");
    EXPECT_NE(m.find("\"input_switches\""), std::string::npos);
    if (!shorten.empty()) {
      EXPECT_NE(m.find("\"mean_abs_position_error_m\""), std::string::npos);
      EXPECT_NE(m.find("\"unsettled_steps\""), std::string::npos);
    }
    ++count;
  }
  EXPECT_GE(count, 16);
}

TEST(Cli, ClosedLoopRunIsReproducedFromItsResolvedScenario) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-ch4-dual-mode-pre-prototype-relaxed.toml";
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "a").string() + " --quiet --set reference.repeat=1", d).rc, 0);
  ASSERT_EQ(cli("simulate " + (d / "a" / "scenario.toml").string() + " --out " + (d / "b").string() + " --quiet", d).rc, 0);
  EXPECT_EQ(slurp(d / "a" / "trace.csv"), slurp(d / "b" / "trace.csv"));
  const std::string m = slurp(d / "a" / "metrics.json");
  EXPECT_NE(m.find("\"controller_switches\""), std::string::npos);
  const auto t = epclutch::io::read_csv(d / "a" / "trace.csv");
  const auto& mode = t.columns[static_cast<std::size_t>(t.require("mode"))];
  EXPECT_NE(std::find(mode.begin(), mode.end(), 1.0), mode.end()) << "the relaxed epsilon lets the local law act";
  EXPECT_NE(std::find(mode.begin(), mode.end(), 2.0), mode.end());
}

TEST(Cli, AnalyzeReportsTheThreeAnalysesForBothPresets) {
  const auto d = work_dir();
  for (const char* p : {"pre-prototype", "prototype"}) {
    const CliRun r = cli(std::string("analyze --preset ") + p + " --json", d);
    ASSERT_EQ(r.rc, 0) << r.err;
    for (const char* k : {"\"attraction_level\"", "\"alpha_ratio_bound\"", "\"alpha_ratio\"", "\"ml_bound\"", "\"ml\""}) {
      EXPECT_NE(r.out.find(k), std::string::npos) << p << " " << k;
    }
    const CliRun t = cli(std::string("analyze --preset ") + p, d);
    EXPECT_EQ(t.rc, 0);
    EXPECT_NE(t.out.find("attraction level epsilon"), std::string::npos);
  }
  EXPECT_EQ(cli("analyze --preset nonsense", d).rc, 2);
}

TEST(Cli, ObserveRunsOnASimulateTraceAndReportsTheWindowedPressureError) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-ch5-truck-log.toml";
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "log").string() + " --quiet --set reference.repeat=4", d).rc, 0);
  const std::string log = (d / "log" / "trace.csv").string();
  for (const char* kind : {"reduced-order", "adaptive-reduced-order", "full-order", "gradient"}) {
    SCOPED_TRACE(kind);
    const fs::path out = d / kind;
    const CliRun r = cli("observe " + log + " --observer " + kind + " --set observer.theta0=[10,10] --window 5,10 --out " + out.string(), d);
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string m = slurp(out / "metrics.json");
    for (const char* k : {"\"mean_abs_pressure_error_pa\"", "\"max_abs_pressure_error_pa\"", "\"theta_hat_final\"", "\"d_hat_final\"",
                          "\"realtime_factor\"", "\"rejected_measurements\""}) {
      EXPECT_NE(m.find(k), std::string::npos) << k;
    }
    EXPECT_NE(m.find("\"error_window_s\": [\n    5.0"), std::string::npos) << m;
    const auto t = epclutch::io::read_csv(out / "trace.csv");
    for (const char* c : {"y_hat_m", "v_hat_m_s", "p_a_hat_pa", "p_b_hat_pa", "z_hat", "theta_hat_1", "theta_hat_2", "d_hat"}) {
      EXPECT_GE(t.index(c), 0) << c;
    }
    EXPECT_TRUE(fs::exists(out / "observer.toml"));
  }
  // bad input: unknown observer, a key outside [observer], a bad window, a log without positions
  const fs::path out = d / "bad";
  expect_bad_input(cli("observe " + log + " --observer kalman --out " + out.string(), d), out, "--observer", "kalman");
  expect_bad_input(cli("observe " + log + " --observer full-order --set controller.kp=1 --out " + out.string(), d), out, "--set", "controller.kp");
  expect_bad_input(cli("observe " + log + " --observer full-order --set plant.mass_kg=-1 --out " + out.string(), d), out, "--set", "plant.mass_kg");
  expect_bad_input(cli("observe " + log + " --observer full-order --set observer.l_v=-1 --out " + out.string(), d), out, "--set", "observer.l_v");
  expect_bad_input(cli("observe " + log + " --observer full-order --window 10,5 --out " + out.string(), d), out, "--window", "10,5");
  write(d / "nolog.csv", "t_s,u\n0,1\n0.001,0\n");
  expect_bad_input(cli("observe " + (d / "nolog.csv").string() + " --observer full-order --out " + out.string(), d), out, "nolog.csv:1", "y_m");
}

namespace {
double metric(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return std::nan("");
  return std::stod(json.substr(json.find(':', at) + 1));
}
}  // namespace

// The main job (Chapter 6) shortened to 10 clutch sequences for CI: bounded, finite estimates;
// the pressure-estimate target of Table 6.2; the floor below the achieved error; the true state
// doing no worse than the observer; determinism.
TEST(Cli, MainScenarioObserverBasedControl) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml";
  const std::string ten = " --quiet --set reference.repeat=10";
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "obs").string() + ten, d).rc, 0);
  const auto t = epclutch::io::read_csv(d / "obs" / "trace.csv");
  for (const char* c : {"y_hat_m", "v_hat_m_s", "p_a_hat_pa", "p_b_hat_pa", "z_hat", "theta_hat_1", "theta_hat_2", "d_hat"}) {
    const auto& col = t.columns[static_cast<std::size_t>(t.require(c))];
    for (double v : col) ASSERT_TRUE(std::isfinite(v)) << c;
  }
  const auto& pa = t.columns[static_cast<std::size_t>(t.require("p_a_hat_pa"))];
  const auto& th1 = t.columns[static_cast<std::size_t>(t.require("theta_hat_1"))];
  const auto& dh = t.columns[static_cast<std::size_t>(t.require("d_hat"))];
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_GT(pa[i], 0.5e5);
    ASSERT_LT(pa[i], 9.5e5);
    ASSERT_GE(th1[i], 0.0);
    ASSERT_LE(th1[i], 1e3);
    ASSERT_GE(dh[i], 0.0);
    ASSERT_LE(dh[i], 1e5);
  }
  const std::string m = slurp(d / "obs" / "metrics.json");
  EXPECT_LE(metric(m, "mean_abs_pressure_error_pa"), 14.03e3) << "Table 6.2: 14.03 kPa";
  const double achieved = metric(m, "mean_abs_position_error_m"), floor = metric(m, "floor_mean_abs_position_error_m");
  EXPECT_GT(achieved, floor);
  EXPECT_NEAR(metric(m, "floor_ratio"), achieved / floor, 1e-12);
  // the same run with the true state: no larger position error (sanity bound on the separation)
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "true").string() + ten + " --set observer.kind=true-state", d).rc, 0);
  const std::string mt = slurp(d / "true" / "metrics.json");
  EXPECT_LE(metric(mt, "mean_abs_position_error_m"), achieved);
  // deterministic for a seed
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "again").string() + ten, d).rc, 0);
  EXPECT_EQ(slurp(d / "obs" / "trace.csv"), slurp(d / "again" / "trace.csv"));
  // the resolved scenario reproduces it
  ASSERT_EQ(cli("simulate " + (d / "obs" / "scenario.toml").string() + " --out " + (d / "resolved").string() + " --quiet", d).rc, 0);
  EXPECT_EQ(slurp(d / "obs" / "trace.csv"), slurp(d / "resolved" / "trace.csv"));
}

TEST(Cli, FloorIsBelowEveryControllersErrorAndBoundPrintsIt) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml";
  const CliRun b = cli("bound " + sc + " --json --set reference.repeat=2", d);
  ASSERT_EQ(b.rc, 0) << b.err;
  const double floor = metric(b.out, "floor_mean_abs_position_error_m");
  EXPECT_GT(floor, 0.0);
  EXPECT_NE(b.out.find("\"min_reach_time_s\""), std::string::npos);
  EXPECT_EQ(cli("bound " + sc, d).rc, 0);
  // the scenario without its dual-mode epsilon serves the local and global controllers
  std::string text = slurp(sc);
  text.erase(text.find("epsilon = \"auto\""), 16);
  write(d / "no-epsilon.toml", text);
  write(d / "pd.toml", "[plant]\npreset = \"thesis-ch6\"\n[observer]\nkind = \"full-order\"\n[controller]\nkind = \"pd-pwm\"\n"
                       "[reference]\nkind = \"clutch-sequence\"\n");
  for (const char* kind : {"local", "global", "dual-mode", "pd-pwm"}) {
    SCOPED_TRACE(kind);
    const fs::path out = d / kind;
    const std::string k = kind;
    const std::string file = k == "pd-pwm" ? (d / "pd.toml").string() : k == "dual-mode" ? sc : (d / "no-epsilon.toml").string();
    const std::string sets = " --quiet --set reference.repeat=2" + (k == "pd-pwm" ? std::string() : " --set controller.kind=" + k);
    const CliRun r = cli("simulate " + file + " --out " + out.string() + sets, d);
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string m = slurp(out / "metrics.json");
    EXPECT_GT(metric(m, "mean_abs_position_error_m"), floor) << kind;
    EXPECT_NEAR(metric(m, "floor_mean_abs_position_error_m"), floor, 1e-12);
  }
}

// identify (Appendix A) on a simulate trace of the Appendix A log scenario shortened to 4
// clutch sequences: the contract's fit.json keys, the trace, both methods, bad input.
TEST(Cli, IdentifyFitsTheLoadOfASimulatedLog) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-appendix-a-log.toml";
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "log").string() + " --quiet --set reference.repeat=4", d).rc, 0);
  const std::string log = (d / "log" / "trace.csv").string();
  for (const std::string method : {"ballistic", "partitioned --partitions 4"}) {
    SCOPED_TRACE(method);
    const fs::path out = d / ("fit-" + method.substr(0, 4));
    const CliRun r = cli("identify " + log + " --method " + method + " --theta0 4.69e5,-2.9e4,1.95e4 --out " + out.string(), d);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("identify: theta = ["), std::string::npos) << r.out;
    const std::string j = slurp(out / "fit.json");
    for (const char* k : {"\"theta\"", "\"method\"", "\"partitions\"", "\"position_error\"", "\"pressure_error\"", "\"iterations\"",
                          "\"wall_time_s\"", "\"theta_std\"", "\"converged\": true", "\"pressure_error_a26\"", "\"offset_m\""}) {
      EXPECT_NE(j.find(k), std::string::npos) << k << " in " << j;
    }
    // the fitted main weight within 1 % of the scenario's 9.385e5 (production noise, 10 s)
    const double theta1 = std::stod(j.substr(j.find('[', j.find("\"theta\"")) + 1));
    EXPECT_NEAR(theta1, 9.385e5, 9.385e3);
    const auto t = epclutch::io::read_csv(out / "trace.csv");
    for (const char* c : {"t_s", "y_meas_m", "y_sim_m", "p_a_sim_pa", "p_a_est_pa", "p_a_meas_pa"}) EXPECT_GE(t.index(c), 0) << c;
    EXPECT_EQ(t.rows(), 10001u);
  }
  const fs::path out = d / "bad";
  expect_bad_input(cli("identify " + log + " --method partitioned --out " + out.string(), d), out, "--partitions", "N >= 2");
  expect_bad_input(cli("identify " + log + " --basis exponential --out " + out.string(), d), out, "--basis", "exponential");
  expect_bad_input(cli("identify " + log + " --theta0 1,2 --out " + out.string(), d), out, "--theta0", "3 weights");
  expect_bad_input(cli("identify " + log + " --set controller.kp=1 --out " + out.string(), d), out, "--set", "controller.kp");
  // a step that does not divide the 1 ms period (was: each row integrated for 0.8 ms, theta_3 20x off, exit 0)
  expect_bad_input(cli("identify " + log + " --step 4e-4 --out " + out.string(), d), out, "--step", "must divide the log's period");
  write(d / "short.csv", "t_s,y_m,u_supply,u_exhaust\n0,0,0,0\n0.001,0.001,1,0\n0.002,0.002,0,0\n");
  expect_bad_input(cli("identify " + (d / "short.csv").string() + " --out " + out.string(), d), out, "short.csv", "too short");
}

// identify --fit: any keys from several logs (a worn clutch: friction 27 % up, damping 13 % down);
// the load alone warns that the model misses something and names what to add, the keys added
// explain the logs, model.toml carries every fitted value and is a --plant of its own.
TEST(Cli, IdentifyFitsAnyKeysFromSeveralLogsAndWarnsWhenTheLoadAloneDoesNotExplainThem) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-appendix-a-log.toml";
  for (int seed : {1, 2}) {
    ASSERT_EQ(cli("simulate " + sc + " --quiet --set reference.repeat=6 --set plant.coulomb_friction_n=254 --set plant.viscous_damping=4350 "
                  "--seed " + std::to_string(seed) + " --out " + (d / ("log" + std::to_string(seed))).string(), d).rc, 0);
  }
  const std::string a = (d / "log1" / "trace.csv").string(), b = (d / "log2" / "trace.csv").string();
  const CliRun load = cli("identify " + a + " --out " + (d / "load").string(), d);
  ASSERT_EQ(load.rc, 0) << load.err;
  EXPECT_NE(load.err.find("epclutch: warning: identify: the model does not explain the log"), std::string::npos) << load.err;
  EXPECT_NE(load.err.find("try --fit theta,plant."), std::string::npos) << load.err;
  EXPECT_NE(slurp(d / "load" / "fit.json").find("\"model_explains_log\": false"), std::string::npos);
  const CliRun all = cli("identify " + a + " " + b + " --fit theta,plant.coulomb_friction_n,plant.viscous_damping,sensor.offset_m "
                         "--profile plant.coulomb_friction_n --out " + (d / "all").string(), d);
  ASSERT_EQ(all.rc, 0) << all.err;
  EXPECT_EQ(all.err.find("warning"), std::string::npos) << all.err;
  EXPECT_NE(all.out.find("identify: 6 parameters from 2 logs"), std::string::npos) << all.out;
  const std::string j = slurp(d / "all" / "fit.json");
  EXPECT_NE(j.find("\"model_explains_log\": true"), std::string::npos) << j;
  const auto at = j.find("\"plant.coulomb_friction_n\"");
  ASSERT_NE(at, std::string::npos);
  const double friction = std::stod(j.substr(j.find("\"value\": ", at) + 9));
  EXPECT_NEAR(friction, 254.0, 0.05 * 254.0);
  for (const char* f : {"trace-1.csv", "trace-2.csv", "model.toml", "profile.csv", "load.csv"}) EXPECT_TRUE(fs::exists(d / "all" / f)) << f;
  // the profile of the friction: its interval printed and in fit.json, beside whose interval each key reports
  EXPECT_NE(all.out.find("profile of plant.coulomb_friction_n: ["), std::string::npos) << all.out;
  EXPECT_NE(j.find("\"profile_low\": "), std::string::npos) << j;
  EXPECT_NE(j.find("\"interval_from\": \"jacobian\""), std::string::npos) << j;
  const std::string profile = slurp(d / "all" / "profile.csv");
  EXPECT_EQ(std::count(profile.begin(), profile.end(), '\n'), 12) << "a header and 11 points:\n" << profile;
  const std::string model = slurp(d / "all" / "model.toml");
  EXPECT_NE(model.find("coulomb_friction_n = 25"), std::string::npos) << model;
  // the fitted model explains a log as its own --plant, the load alone fitted again
  const CliRun again = cli("identify " + a + " --plant " + (d / "all" / "model.toml").string() + " --fit-offset --out " + (d / "again").string(), d);
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_EQ(again.err.find("warning"), std::string::npos) << again.err;
  expect_bad_input(cli("identify " + a + " --fit theta --theta0 1,2,3 --out " + (d / "bad").string(), d), d / "bad", "--theta0", "--fit");
}

// epsilon = "auto" remembered on disk (app::auto_epsilon): one file per controller holding its
// key and the value's bits; the next run takes the value from it, a file for another key is
// computed past and rewritten, EPCLUTCH_CACHE=off leaves the disk alone.
namespace {
double scenario_epsilon(const fs::path& run) {
  const std::string t = slurp(run / "scenario.toml");
  const auto at = t.find("\nepsilon = ");
  return at == std::string::npos ? -1.0 : std::strtod(t.c_str() + at + 11, nullptr);
}
}  // namespace

TEST(Cli, AnAutomaticEpsilonIsRememberedOnDiskWithItsKeyAndTheSameBits) {
  const auto d = work_dir();
  const fs::path cache = d / "cache";
  const std::string env = "EPCLUTCH_CACHE_DIR=" + cache.string() + " ";
  const std::string sc = "simulate " + kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml --set simulation.duration_s=0.2 --quiet --out ";
  ASSERT_EQ(cli(sc + (d / "a").string(), d, env).rc, 0);
  const double eps = scenario_epsilon(d / "a");
  ASSERT_GT(eps, 0.0);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(cache)) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].filename().string().rfind("epsilon-", 0), 0u);
  std::string text = slurp(files[0]);
  const auto l1 = text.find('\n'), l2 = text.find('\n', l1 + 1);
  EXPECT_EQ(text.substr(0, l1), "epclutch attraction level");
  EXPECT_EQ(std::strtod(text.substr(l1 + 1, l2 - l1 - 1).c_str(), nullptr), eps) << "the value's bits";
  EXPECT_NE(text.find("kind = \"dual-mode\""), std::string::npos) << "the key: the resolved controller";
  // the next run takes what the file holds
  std::ostringstream twice;
  twice << std::hexfloat << 2.0 * eps;
  write(files[0], text.substr(0, l1 + 1) + twice.str() + text.substr(l2));
  ASSERT_EQ(cli(sc + (d / "b").string(), d, env).rc, 0);
  EXPECT_EQ(scenario_epsilon(d / "b"), 2.0 * eps);
  // a file whose key is not the controller's is computed past and rewritten
  write(files[0], slurp(files[0]) + "another controller\n");
  ASSERT_EQ(cli(sc + (d / "c").string(), d, env).rc, 0);
  EXPECT_EQ(scenario_epsilon(d / "c"), eps);
  EXPECT_EQ(slurp(files[0]), text);
  // off: nothing written
  ASSERT_EQ(cli(sc + (d / "e").string(), d, "EPCLUTCH_CACHE=off EPCLUTCH_CACHE_DIR=" + (d / "none").string() + " ").rc, 0);
  EXPECT_EQ(scenario_epsilon(d / "e"), eps);
  EXPECT_FALSE(fs::exists(d / "none"));
}

// The bad-input catalogue (docs/reliability.md): every kind exits 2 with one message naming the
// file (and line) and the key or column, and leaves nothing in --out.
namespace {
struct BadCase {
  const char* name;       // the kind of bad input
  const char* file;       // file to write ("" for none)
  std::string content;    // its content
  std::string args;       // the command line after the binary; FILE stands for the written file
  const char* where;      // expected in the message: file name (and line)
  const char* key;        // expected in the message: key or column
};

std::string replace_all(std::string s, const std::string& what, const std::string& with) {
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + with.size())) s.replace(at, what.size(), with);
  return s;
}
}  // namespace

TEST(Cli, BadInputCatalogue) {
  const auto d = work_dir();
  const std::string sc = "[plant]\npreset = \"thesis-ch6\"\n[controller]\nkind = \"pd-pwm\"\n[reference]\nkind = \"clutch-sequence\"\n";
  const std::string log = "t_s,y_m,u_supply,u_exhaust\n0,0,0,0\n0.001,0.0001,1,0\n0.002,0.0002,1,0\n";
  const std::string P = "[plant]\npreset = \"thesis-ch6\"\n";
  // a tune file of the PD + PWM baseline's kp on a campaign of two clutches
  write(d / "fleet.toml", "base = \"" + kSrc + "/scenarios/thesis-ch4-pd-pwm.toml\"\nruns = 2\n[vary]\n"
                          "\"plant.supply_pressure_pa\" = { values = [8e5, 9e5] }\n[[compare]]\nname = \"pd\"\nset = [\"simulation.duration_s=0.5\"]\n");
  const std::string tune = "campaign = \"" + (d / "fleet.toml").string() + "\"\nobjective = \"mean(mean_abs_position_error_m)\"\nbudget = 4\n"
                           "method = \"nelder-mead\"\n";
  const std::vector<BadCase> cases = {
      {"truncated table header", "s.toml", "[plant\npreset = \"thesis-ch6\"\n", "simulate FILE", "s.toml:1", "expected ']'"},
      {"wrong type", "s.toml", sc + "[sensors]\nsample_period_s = \"fast\"\n", "simulate FILE", "s.toml:8", "sample_period_s"},
      {"unknown key", "s.toml", "[plant]\npreset = \"thesis-ch6\"\nmass = 10\n", "simulate FILE", "s.toml:3", "mass"},
      {"unknown table", "s.toml", sc + "[plants]\nx = 1\n", "simulate FILE", "s.toml:7", "plants"},
      {"NaN value", "s.toml", "[plant]\npreset = \"thesis-ch6\"\nmass_kg = nan\n", "simulate FILE", "s.toml:3", "mass_kg"},
      {"Inf value", "s.toml", "[plant]\npreset = \"thesis-ch6\"\nsupply_pressure_pa = inf\n", "simulate FILE", "s.toml:3", "supply_pressure_pa"},
      {"negative mass", "s.toml", "[plant]\npreset = \"thesis-ch6\"\nmass_kg = -1.0\n", "simulate FILE", "s.toml:3", "mass_kg"},
      {"zero area", "s.toml", "[plant]\npreset = \"thesis-ch6\"\narea_a_m2 = 0.0\n", "simulate FILE", "s.toml:3", "area_a_m2"},
      {"negative temperature", "s.toml", "[plant]\npreset = \"thesis-ch6\"\ntemperature_k = -10.0\n", "simulate FILE", "s.toml:3", "temperature_k"},
      {"unknown plant preset", "s.toml", "[plant]\npreset = \"thesis-ch9\"\n", "simulate FILE", "s.toml:2", "preset"},
      {"unknown controller preset", "s.toml", "[plant]\npreset = \"thesis-ch6\"\n[controller]\nkind = \"local\"\npreset = \"final\"\n", "simulate FILE", "s.toml:5", "preset"},
      {"key of another kind", "s.toml", "[plant]\npreset = \"thesis-ch6\"\n[controller]\nkind = \"local\"\nepsilon = 1e-6\n", "simulate FILE", "s.toml:5", "epsilon"},
      {"step that makes Euler unstable", "s.toml", sc + "[simulation]\nduration_s = 1.0\n", "simulate FILE --set plant.mass_kg=1e-3", "s.toml", "step_s"},
      {"step does not divide the sample period", "s.toml", sc + "[simulation]\nduration_s = 1.0\n", "simulate FILE --set plant.step_s=3e-4", "s.toml", "step_s"},
      {"non-UTF-8 bytes", "s.toml", std::string("[plant]\npreset = \"thesis-\xff\xfe\"\n"), "simulate FILE", "s.toml", ""},
      {"empty scenario", "s.toml", "", "simulate FILE", "s.toml", "plant"},
      {"duplicate key", "s.toml", "[plant]\npreset = \"thesis-ch6\"\npreset = \"thesis-ch5\"\n", "simulate FILE", "s.toml:3", "preset"},
      {"negative set point", "s.toml", "[plant]\npreset = \"thesis-ch6\"\n[controller]\nkind = \"pd-pwm\"\n[reference]\nkind = \"steps\"\nsteps = [[0.0, -0.001]]\nlength_s = 1.0\n", "simulate FILE", "s.toml:7", "steps"},
      {"set point beyond the stroke", "s.toml", "[plant]\npreset = \"thesis-ch6\"\n[controller]\nkind = \"pd-pwm\"\n[reference]\nkind = \"steps\"\nsteps = [[0.0, 0.03]]\nlength_s = 1.0\n", "simulate FILE", "s.toml", "steps"},
      {"zero repeats", "s.toml", sc + "repeat = 0\n", "simulate FILE", "s.toml:7", "repeat"},
      {"knots not increasing", "s.toml", "[plant]\npreset = \"thesis-ch6\"\nload_knots_m = [0.0, 0.008, 0.0005]\n", "simulate FILE", "s.toml:3", "load_knots_m"},
      {"chamber B vanishing within the stroke", "s.toml", "[plant]\npreset = \"thesis-ch6\"\nvolume_b0_m3 = 1e-4\n", "simulate FILE", "s.toml", "volume_b0_m3"},
      {"--set without =", "s.toml", sc, "simulate FILE --set plant.mass_kg", "--set", "plant.mass_kg"},
      {"--set unknown key", "s.toml", sc, "simulate FILE --set plant.mas_kg=3", "--set", "mas_kg"},
      {"--set malformed value", "s.toml", sc, "simulate FILE --set plant.mass_kg=[1,", "--set", "mass_kg"},
      {"missing scenario file", "", "", "simulate " + (d / "none.toml").string(), "none.toml", ""},
      {"empty log", "l.csv", "", "observe FILE --observer full-order", "l.csv", ""},
      {"log with a header only", "l.csv", "t_s,y_m,u_supply,u_exhaust\n", "observe FILE --observer full-order", "l.csv:2", "no data rows"},
      {"log without positions", "l.csv", "t_s,u_supply,u_exhaust\n0,0,0\n0.001,1,0\n", "observe FILE --observer full-order", "l.csv:1", "y_m"},
      {"non-numeric cell", "l.csv", log + "0.003,abc,0,0\n", "observe FILE --observer full-order", "l.csv:5", "y_m"},
      {"NaN cell", "l.csv", log + "0.003,nan,0,0\n", "observe FILE --observer full-order", "l.csv:5", "y_m"},
      {"duplicated time stamp", "l.csv", log + "0.002,0.0003,0,0\n", "observe FILE --observer full-order", "l.csv:5", "t_s"},
      {"gap in the time stamps", "l.csv", log + "0.005,0.0003,0,0\n", "observe FILE --observer full-order", "l.csv:5", "t_s"},
      {"duty outside [0, 1]", "l.csv", log + "0.003,0.0003,1.5,0\n", "observe FILE --observer full-order", "l.csv:5", "u_supply"},
      {"switched input not in {-1, 0, 1}", "l.csv", "t_s,y_m,u\n0,0,0\n0.001,0.0001,2\n", "observe FILE --observer full-order", "l.csv:3", "u"},
      {"u and the duties disagree", "l.csv", "t_s,y_m,u,u_supply,u_exhaust\n0,0,0,0.3,0\n0.001,0.0001,1,0,1\n", "observe FILE --observer full-order", "l.csv:3", "disagrees"},
      {"row with too few cells", "l.csv", log + "0.003,0.0003\n", "observe FILE --observer full-order", "l.csv:5", ""},
      {"non-UTF-8 bytes in a log", "l.csv", std::string("t_s,y_m,u_supply,u_exhaust\n0,0\xff,0,0\n"), "observe FILE --observer full-order", "l.csv:2", ""},
      {"log too short to identify", "l.csv", log, "identify FILE", "l.csv", "too short"},
      {"commands going back in time", "c.csv", "t_s,u\n0,1\n0.002,0\n0.001,1\n", "replay FILE --plant thesis-ch6", "c.csv:4", "t_s"},
      // the second reliability round: implausible logs, unbounded inputs, budgets, blame
      {"log time in milliseconds", "l.csv", "t_s,y_m,u_supply,u_exhaust\n0,0,0,0\n1,0.0001,1,0\n2,0.0002,1,0\n", "observe FILE --observer reduced-order", "l.csv", "milliseconds"},
      {"log time in milliseconds, identify", "l.csv", "t_s,y_m,u_supply,u_exhaust\n0,0,0,0\n1,0.0001,1,0\n2,0.0002,1,0\n", "identify FILE", "l.csv", "milliseconds"},
      {"log position in millimetres", "l.csv", "t_s,y_m,u_supply,u_exhaust\n0,0,0,0\n0.001,1.5,1,0\n0.002,2.5,1,0\n", "observe FILE --observer reduced-order", "l.csv", "millimetres"},
      {"log pressure in bar", "l.csv", "t_s,y_m,u_supply,u_exhaust,p_a_pa\n0,0,0,0,1\n0.001,0.0001,1,0,1.2\n", "observe FILE --observer ekf", "l.csv", "bar"},
      {"endless log (/dev/zero)", "", "", "observe /dev/zero --observer ekf", "/dev/zero", "longer than"},
      {"endless scenario (/dev/zero)", "", "", "simulate /dev/zero", "/dev/zero", "16 MiB"},
      {"a folder as the scenario", "", "", "simulate " + d.string(), "is a folder", ""},
      {"--set of a table the scenario lacks", "s.toml", sc, "simulate FILE --set a.b=1", "--set", "a.b"},
      {"reference longer than a run may last", "s.toml", sc + "repeat = 1000000\n", "simulate FILE", "s.toml:7", "repeat"},
      {"plant steps beyond the budget", "s.toml", sc + "[valves]\npreset = \"ideal\"\n", "simulate FILE --set plant.step_s=1e-12", "s.toml", "plant steps"},
      {"observer step not dividing the log's period", "l.csv", "t_s,y_m,u_supply,u_exhaust\n0,0,0,0\n0.00015,0.0001,1,0\n0.0003,0.0002,1,0\n", "observe FILE --observer full-order --set observer.step_s=1e-4", "--set", "observer.step_s"},
      {"identify step not dividing the log's period", "l.csv", log, "identify FILE --step 4e-4", "--step", "must divide"},
      {"more partitions than the log has rows for", "l.csv", log, "identify FILE --method partitioned --partitions 8", "--partitions", "fewer than 10 rows"},
      // each kind owns its keys: what was once accepted and dropped with exit 0
      {"observer key of another kind (ekf, gamma)", "s.toml", P + "[observer]\nkind = \"ekf\"\ngamma = 1e-6\n", "simulate FILE", "s.toml:5", "observer.gamma"},
      {"observer key of another kind (ekf, lambda_theta)", "s.toml", P + "[observer]\nkind = \"ekf\"\nlambda_theta = 1.0\n", "simulate FILE", "s.toml:5", "observer.lambda_theta"},
      {"observer key of another kind (ekf, l_y)", "s.toml", P + "[observer]\nkind = \"ekf\"\nl_y = 10.0\n", "simulate FILE", "s.toml:5", "observer.l_y"},
      {"observer key of another kind (reduced-order, process_force_std_n)", "s.toml", P + "[observer]\nkind = \"reduced-order\"\nprocess_force_std_n = 1.0\n", "simulate FILE", "s.toml:5", "observer.process_force_std_n"},
      {"observer key of another kind (true-state, l_v)", "s.toml", P + "[observer]\nkind = \"true-state\"\nl_v = 2000.0\n", "simulate FILE", "s.toml:5", "observer.l_v"},
      {"controller key of another kind (global, k)", "s.toml", P + "[controller]\nkind = \"global\"\npreset = \"prototype\"\nk = 50.0\n", "simulate FILE", "s.toml:6", "controller.k"},
      {"controller key of another kind (global, beta1)", "s.toml", P + "[controller]\nkind = \"global\"\npreset = \"prototype\"\nbeta1 = 1.0\n", "simulate FILE", "s.toml:6", "controller.beta1"},
      {"controller key of another kind (local, alpha2)", "s.toml", P + "[controller]\nkind = \"local\"\npreset = \"prototype\"\nalpha2 = 1.0\n", "simulate FILE", "s.toml:6", "controller.alpha2"},
      {"controller key of another kind (pd-pwm, k)", "s.toml", P + "[controller]\nkind = \"pd-pwm\"\nk = 50.0\n", "simulate FILE", "s.toml:5", "controller.k"},
      {"a table without kind", "s.toml", P + "[observer]\nd0 = 4500.0\n", "simulate FILE", "s.toml:3", "observer.kind"},
      {"a switched controller without preset", "s.toml", P + "[controller]\nkind = \"dual-mode\"\n", "simulate FILE", "s.toml:3", "controller.preset"},
      {"--set of a key the new kind lacks", "s.toml", sc, "simulate FILE --set controller.kind=predictive --set controller.kp=900", "--set", "controller.kp"},
      {"requirement reach times by step size not increasing", "s.toml", sc + "[requirements]\nreach_time_by_step = [[0.01, 0.1], [0.005, 0.2]]\n",
       "simulate FILE", "s.toml:8", "requirements.reach_time_by_step"},
      {"requirement with a negative bound", "s.toml", sc + "[requirements]\nopenings_per_step = -1.0\n", "simulate FILE", "s.toml:8",
       "requirements.openings_per_step"},
      {"requirement judging unknown steps", "s.toml", sc + "[requirements]\nsteps = \"engagment\"\n", "simulate FILE", "s.toml:8", "requirements.steps"},
      {"unknown requirement key", "s.toml", sc + "[requirements]\nreach_s = 0.1\n", "simulate FILE", "s.toml:8", "requirements.reach_s"},
      {"unknown tune key", "t.toml", tune + "bugdet = 3\n", "tune FILE", "t.toml:5", "bugdet"},
      {"tune objective not a statistic", "t.toml", replace_all(tune, "mean(mean_abs", "median(mean_abs"), "tune FILE", "t.toml:2", "objective"},
      {"tune parameter range empty", "t.toml", tune + "[parameters]\n\"controller.kp\" = { low = 2.0, high = 1.0 }\n", "tune FILE", "t.toml:6",
       "parameters.controller.kp.high"},
      {"tune metric the runs lack", "t.toml", replace_all(tune, "mean(mean_abs_position_error_m)", "mean(floor_ratoi)") +
       "[parameters]\n\"controller.kp\" = { low = 200.0, high = 2000.0 }\n", "tune FILE", "t.toml:2", "objective"},
      {"tune with several objectives and a method of one", "t.toml",
       replace_all(tune, "objective = \"mean(mean_abs_position_error_m)\"", "objective = [\"mean(mean_abs_position_error_m)\", \"mean(valve_openings_per_s)\"]") +
       "[parameters]\n\"controller.kp\" = { low = 200.0, high = 2000.0 }\n", "tune FILE", "t.toml:4", "method"},
      {"identify --fit a key the fit cannot move", "l.csv", log, "identify FILE --fit theta,plant.stroke_m", "--fit", "plant.stroke_m"},
      {"identify --fit a valves key the fit cannot move", "l.csv", log, "identify FILE --fit valves.min_open_interval_s", "--fit",
       "valves.min_open_interval_s"},
      {"identify --bounds with an empty box", "l.csv", log, "identify FILE --fit plant.coulomb_friction_n --bounds plant.coulomb_friction_n=300:100",
       "--bounds", "plant.coulomb_friction_n"},
      {"identify --bounds of a key not fitted", "l.csv", log, "identify FILE --fit theta --bounds plant.viscous_damping=1:2", "--bounds",
       "plant.viscous_damping"},
      {"requirements file with a bad bound", "r.toml", "[requirements]\nreach_time_s = -1.0\n",
       "simulate " + kSrc + "/scenarios/thesis-ch4-pd-pwm.toml --requirements FILE", "r.toml:2", "requirements.reach_time_s"},
      {"requirements file with a table not a requirement", "r.toml", "[requirements]\nreach_time_s = 0.2\n[plant]\npreset = \"thesis-ch4\"\n",
       "simulate " + kSrc + "/scenarios/thesis-ch4-pd-pwm.toml --requirements FILE", "r.toml:3", "plant"},
      {"identify --profile of a key not fitted", "l.csv", log, "identify FILE --fit theta --profile plant.viscous_damping", "--profile",
       "plant.viscous_damping"},
      {"identify --profile of three keys", "l.csv", log, "identify FILE --fit theta --profile plant.theta_1,plant.theta_2,plant.theta_3", "--profile",
       "plant.theta_3"},
      {"identify --profile without --fit", "l.csv", log, "identify FILE --profile plant.theta_1", "--profile", "--fit"},
  };
  EXPECT_GE(cases.size(), 30u);
  int i = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dir = d / ("case" + std::to_string(i++));
    fs::create_directories(dir);
    std::string args = c.args;
    if (*c.file != '\0') {
      write(dir / c.file, c.content);
      args = replace_all(args, "FILE", (dir / c.file).string());
    }
    const fs::path out = dir / "out";
    const CliRun r = cli(args + " --out " + out.string(), dir);
    expect_bad_input(r, out, c.where, c.key);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message: " << r.err;
  }
}

// A requirements file gives simulate, bound and campaign one requirement (before --set), without
// editing the scenario: the run's scenario.toml and steps.csv judge by it, bound names the steps it
// makes impossible.
TEST(Cli, ARequirementsFileJudgesTheStepsOfSimulateBoundAndCampaign) {
  const auto d = work_dir();
  write(d / "req.toml", "[requirements]\nsteps = \"all\"\nreach_time_by_step = [[0.0, 0.03], [0.01, 0.09]]\n[metrics]\ntolerance_other_m = 1e-3\n");
  const std::string scenario = kSrc + "/scenarios/thesis-ch4-pd-pwm.toml";
  const CliRun r = cli("simulate " + scenario + " -q --set simulation.duration_s=2 --requirements " + (d / "req.toml").string() +
                       " --set requirements.overshoot_m=0.004 --out " + (d / "run").string(), d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string resolved = slurp(d / "run" / "scenario.toml");
  EXPECT_NE(resolved.find("steps = \"all\""), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("reach_time_by_step = [[0.0, 0.03], [0.01, 0.09]]"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("overshoot_m = 0.004"), std::string::npos) << "--set after the file: " << resolved;
  EXPECT_NE(resolved.find("tolerance_other_m = 0.001"), std::string::npos) << resolved;
  const std::string steps = slurp(d / "run" / "steps.csv");
  EXPECT_NE(steps.find("0.03"), std::string::npos) << "a small step's required reach time: " << steps;
  const CliRun b = cli("bound " + scenario + " --json --requirements " + (d / "req.toml").string(), d);
  ASSERT_EQ(b.rc, 0) << b.err;
  EXPECT_NE(b.out.find("\"impossible\": true"), std::string::npos) << "30 ms is below this actuator's minimum reach: " << b.out;
  write(d / "fleet.toml", "base = \"" + kSrc + "/scenarios/epclutch-recommended.toml\"\nruns = 2\nseed = 3\n[vary]\n\"plant.supply_pressure_pa\" = { values = [8e5, 9e5] }\n");
  const CliRun c = cli("campaign " + (d / "fleet.toml").string() + " -q --jobs 1 --set simulation.duration_s=2 --requirements " +
                       (d / "req.toml").string() + " --out " + (d / "fleet").string(), d);
  ASSERT_EQ(c.rc, 0) << c.err;
  const CliRun c0 = cli("campaign " + (d / "fleet.toml").string() + " -q --jobs 1 --set simulation.duration_s=2 --out " + (d / "fleet0").string(), d);
  ASSERT_EQ(c0.rc, 0) << c0.err;
  auto share = [](const std::string& json) {
    const auto at = json.find("\"steps_meeting_requirement\": ");
    return at == std::string::npos ? -1.0 : std::stod(json.substr(at + 29));
  };
  const double strict = share(slurp(d / "fleet" / "summary.json")), default_share = share(slurp(d / "fleet0" / "summary.json"));
  EXPECT_GE(strict, 0.0);
  EXPECT_LT(strict, default_share) << "every step judged, 30 ms for the small ones: fewer steps meet it than 2.2.1's";
}

// One scenario file serves every design: switching the kinds with --set drops the file's keys the
// new kinds do not have, with one line on stderr naming them.
TEST(Cli, SettingTheKindsRunsTheChapter6FileWithTheKalmanFilterAndThePredictiveController) {
  const auto d = work_dir();
  const fs::path out = d / "out";
  const CliRun r = cli("simulate " + kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml --quiet --set reference.repeat=1 "
                       "--set observer.kind=ekf --set controller.kind=predictive --out " + out.string(), d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("controller.kind = \"predictive\" (set): dropped the keys of "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("deadband_m, epsilon, load_basis, preset, viscous_damping"), std::string::npos) << r.err;
  const std::string resolved = slurp(out / "scenario.toml");
  EXPECT_NE(resolved.find("kind = \"ekf\""), std::string::npos);
  EXPECT_EQ(resolved.find("deadband_m"), std::string::npos) << "the predictive controller has no deadband";
  EXPECT_EQ(resolved.find("\ngamma ="), std::string::npos) << "the EKF has no adaptation gain";
}

// An observer that blows up is named as the cause, not the plant (issue: reliability).
TEST(Cli, ObserverBlowUpExitsOneNamingTheObserver) {
  const auto d = work_dir();
  const fs::path out = d / "out";
  const CliRun r = cli("simulate " + kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml --set reference.repeat=1 "
                       "--set observer.l_v=1e9 --set controller.epsilon=1.2e-6 --out " + out.string(), d);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("the observer's estimates became non-finite"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("l_v = 1e+09"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// A commands path goes into the replayed scenario as data: a backslash-u sequence is not
// unescaped into another file name, and a double quote does not end the string.
TEST(Cli, ReplayTakesAnyCommandsFileName) {
  const auto d = work_dir();
  const std::string text = slurp(kCommands);
  for (const std::string name : {"x\\u0041.csv", "with \"quote\".csv"}) {
    write(d / name, text);
    if (name.find('u') != std::string::npos) write(d / "xA.csv", "t_s,u\n0,1\n");  // the file the old pasting replayed
    const fs::path out = d / "run";
    const CliRun r = cli("replay '" + (d / name).string() + "' --plant thesis-ch6 --out " + out.string() + " --force --quiet", d);
    ASSERT_EQ(r.rc, 0) << name << ": " << r.err;
    EXPECT_EQ(epclutch::io::read_csv(out / "trace.csv").rows(), 1201u) << name;
    EXPECT_EQ(slurp(out / "commands.csv"), text) << name;
  }
}

// Options out of range are refused, never clamped or answered with empty metrics: a seed beyond
// 2^63 - 1 (was clamped, exit 0), an observe window outside the log (was metrics without the
// error keys, exit 0).
TEST(Cli, OptionsOutOfRangeAreRefused) {
  const auto d = work_dir();
  const fs::path out = d / "bad";
  const std::string sc = kSrc + "/scenarios/thesis-ch6-model-validation.toml";
  for (const char* seed : {"99999999999999999999", "9223372036854775808", "abc"}) {
    expect_bad_input(cli("simulate " + sc + " --seed " + seed + " --out " + out.string(), d), out, "--seed", "2^63 - 1");
  }
  EXPECT_EQ(cli("simulate " + sc + " --seed 9223372036854775807 --quiet --out " + (d / "max").string(), d).rc, 0);
  ASSERT_EQ(cli("replay " + kCommands + " --plant thesis-ch6 --quiet --out " + (d / "log").string(), d).rc, 0);
  // replay honours a shorter simulation.duration_s (was ignored) and refuses a longer one
  ASSERT_EQ(cli("replay " + kCommands + " --plant thesis-ch6 --set simulation.duration_s=0.5 --quiet --out " + (d / "short").string(), d).rc, 0);
  EXPECT_EQ(epclutch::io::read_csv(d / "short" / "trace.csv").rows(), 501u);
  expect_bad_input(cli("replay " + kCommands + " --plant thesis-ch6 --set simulation.duration_s=5 --out " + out.string(), d), out, "--set",
                   "the commands end at");
  expect_bad_input(cli("observe " + (d / "log" / "trace.csv").string() + " --observer ekf --window 200,300 --out " + out.string(), d), out,
                   "--window", "outside the log");
}

// `--out . --force` deleted every file of the current folder before failing; now it is refused up
// front and the folder is as it was. A previous epclutch output is still replaced with --force.
TEST(Cli, ForceReplacesOnlyAPreviousOutput) {
  const auto d = work_dir();
  write(d / "mine.txt", "keep");
  const std::string sc = kSrc + "/scenarios/thesis-ch6-model-validation.toml";
  for (const char* target : {".", "..", "./"}) {
    const CliRun r = cli("simulate " + sc + " --out " + target + " --force --quiet", d);
    EXPECT_EQ(r.rc, 2) << target << ": " << r.err;
    EXPECT_NE(r.err.find("not replaced"), std::string::npos) << r.err;
  }
  EXPECT_EQ(slurp(d / "mine.txt"), "keep");
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "run").string() + "/ --quiet", d).rc, 0) << "a trailing slash";
  EXPECT_TRUE(fs::exists(d / "run" / ".epclutch-output"));
  EXPECT_EQ(cli("simulate " + sc + " --out " + (d / "run").string() + " --force --quiet", d).rc, 0) << "its own previous output";
  // a folder holding the run's own input is never replaced (the reproduction of a run onto itself)
  const CliRun self = cli("simulate " + (d / "run" / "scenario.toml").string() + " --out " + (d / "run").string() + " --force --quiet", d);
  EXPECT_EQ(self.rc, 2) << self.err;
  EXPECT_NE(self.err.find("holds an input of this run"), std::string::npos) << self.err;
  EXPECT_TRUE(fs::exists(d / "run" / "scenario.toml"));
  write(d / "run" / "notes.txt", "mine");
  const CliRun r = cli("simulate " + sc + " --out " + (d / "run").string() + " --force --quiet", d);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("notes.txt"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(d / "run" / "notes.txt"), "mine");
}

// A full disk (a 200 KB tmpfs; needs root to mount, skipped otherwise): exit 1 naming the file,
// nothing left, neither the result nor a temporary folder.
TEST(Cli, AFullDiskExitsOneAndLeavesNothing) {
  const auto d = work_dir();
  const fs::path mnt = d / "small";
  fs::create_directories(mnt);
  if (::geteuid() != 0 || std::system(("mount -t tmpfs -o size=200k tmpfs '" + mnt.string() + "' 2>/dev/null").c_str()) != 0) {
    GTEST_SKIP() << "mounting a tmpfs needs root (CI runs this as root)";
  }
  const CliRun r = cli("simulate " + kSrc + "/scenarios/thesis-ch6-model-validation.toml --out " + (mnt / "run").string() + " --quiet", d);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(mnt)) << "nothing may be left";
  EXPECT_EQ(std::system(("umount '" + mnt.string() + "'").c_str()), 0);
}

// Ctrl-C or SIGTERM during a run removes the temporary folder and the lock (a hidden
// `.run.tmp.*` with a partial trace was left behind) and exits 130 / 143.
TEST(Cli, AnInterruptedRunLeavesNothingAndExits128PlusTheSignal) {
  const auto d = work_dir();
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      // about 20 s uninterrupted (a 1 us plant step): it cannot end before the signal on a loaded machine
      const std::string sc = kSrc + "/scenarios/thesis-ch4-pd-pwm.toml";
      const std::string out = (d / "run").string();
      const std::string err = (d / "stderr.txt").string();
      std::freopen(err.c_str(), "w", stderr);
      ::execl(EPCLUTCH_CLI, EPCLUTCH_CLI, "simulate", sc.c_str(), "--set", "simulation.duration_s=600", "--set", "plant.step_s=1e-6",
              "--out", out.c_str(), "--quiet", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // wait until the run has created its temporary folder, then interrupt it
    bool started = false;
    for (int i = 0; i < 600 && !started; ++i) {
      ::usleep(10000);
      for (const auto& e : fs::directory_iterator(d)) started = started || e.path().filename().string().find(".run.tmp.") == 0;
    }
    EXPECT_TRUE(started);
    ::usleep(200000);
    ::kill(pid, sig);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig) << slurp(d / "stderr.txt");
    EXPECT_NE(slurp(d / "stderr.txt").find("nothing was written"), std::string::npos);
    for (const auto& e : fs::directory_iterator(d)) {
      const std::string name = e.path().filename().string();
      EXPECT_TRUE(name == "stderr.txt") << "left behind: " << name;
    }
  }
}

namespace {
//! A campaign file in `d` whose base is the main job's scenario (with short runs).
std::string campaign_text(const std::string& extra, long runs = 6, double duration = 1.0) {
  return "base = \"" + kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml\"\nruns = " + std::to_string(runs) +
         "\nseed = 2\n[vary]\n\"plant.theta\" = { dist = \"uniform\", low = [2.4, 5.0], high = [4.0, 7.5] }\n"
         "\"valves.supply_delay_s\" = { values = [0.002, 0.003] }\n" + extra +
         "[[compare]]\nname = \"thesis\"\nset = [\"simulation.duration_s=" + std::to_string(duration) + "\"]\n"
         "[[compare]]\nname = \"ours\"\nbase = \"" + kSrc + "/scenarios/epclutch-predictive-ekf.toml\"\nset = [\"simulation.duration_s=" +
         std::to_string(duration) + "\"]\n";
}
}  // namespace

TEST(Cli, BadCampaignFilesExitTwoNamingFileLineAndKeyAndWriteNothing) {
  const auto d = work_dir();
  const auto out = d / "out";
  const std::string base = "base = \"" + kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml\"\n";
  struct Case {
    std::string text, where, key;
  };
  const std::vector<Case> cases = {
      {base + "runs = 5\nrun = 3\n", "bad.toml:3", "run"},
      {base + "runs = 0\n", "bad.toml:2", "runs"},
      {base + "runs = 5\n[vary]\n\"plant.mass_kg\" = { dist = \"uniform\", low = 12.0, high = 9.0 }\n", "bad.toml:4", "vary.plant.mass_kg.low"},
      // a distribution on a key of another type: a string, an array
      {base + "runs = 5\n[vary]\n\"plant.preset\" = { dist = \"uniform\", low = 1.0, high = 2.0 }\n", "bad.toml:4", "plant.preset"},
      {base + "runs = 5\n[vary]\n\"plant.theta\" = { dist = \"uniform\", low = 1.0, high = 2.0 }\n", "bad.toml:4", "plant.theta"},
      // a sampled value out of the key's range for some runs
      {base + "runs = 40\n[vary]\n\"valves.exhaust_delay_s\" = { dist = \"uniform\", low = 0.05, high = 0.2 }\n", "bad.toml:4",
       "valves.exhaust_delay_s"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    write(d / "bad.toml", c.text);
    expect_bad_input(cli("campaign " + (d / "bad.toml").string() + " --out " + out.string(), d), out, c.where, c.key);
  }
  write(d / "ok.toml", campaign_text(""));
  expect_bad_input(cli("campaign " + (d / "ok.toml").string() + " --set plant.theta=[3.0,6.0] --out " + out.string(), d), out, "--set",
                   "plant.theta");
  expect_bad_input(cli("campaign " + (d / "ok.toml").string() + " --resume --out " + out.string(), d), out, "--resume", "no campaign");
}

TEST(Cli, AnInterruptedCampaignKeepsWhatIsDoneAndResumesToTheUninterruptedRunsCsv) {
  const auto d = work_dir();
  // 2 x 300 runs of 1 s: seconds on one thread, so that the signal comes in the middle
  write(d / "c.toml", campaign_text("", 300, 1.0));
  const auto whole = cli("campaign " + (d / "c.toml").string() + " --jobs 2 --quiet --out " + (d / "whole").string(), d);
  ASSERT_EQ(whole.rc, 0) << whole.err;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  const std::string part = (d / "part").string();
  if (pid == 0) {
    const std::string c = (d / "c.toml").string(), err = (d / "stderr.txt").string();
    std::freopen(err.c_str(), "w", stderr);
    ::execl(EPCLUTCH_CLI, EPCLUTCH_CLI, "campaign", c.c_str(), "--jobs", "1", "--quiet", "--out", part.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::usleep(700000);
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 130) << slurp(d / "stderr.txt");
  EXPECT_NE(slurp(d / "stderr.txt").find("--resume"), std::string::npos) << slurp(d / "stderr.txt");
  const std::string partial = slurp(d / "part" / "runs.csv");
  const auto rows = std::count(partial.begin(), partial.end(), '\n') - 1;
  EXPECT_LT(rows, 600) << "the signal came after the end";
  EXPECT_NE(slurp(d / "part" / "summary.json").find("\"complete\": false"), std::string::npos);
  // resumed with runs stepped together: the same rows
  const auto resumed = cli("campaign " + (d / "c.toml").string() + " --jobs 2 --batch 4 --quiet --resume --out " + part, d);
  ASSERT_EQ(resumed.rc, 0) << resumed.err;
  EXPECT_EQ(slurp(d / "part" / "runs.csv"), slurp(d / "whole" / "runs.csv"));
  EXPECT_NE(slurp(d / "part" / "summary.json").find("\"complete\": true"), std::string::npos);
  // resuming another campaign into it is refused
  write(d / "other.toml", campaign_text("", 301, 1.0));
  const auto other = cli("campaign " + (d / "other.toml").string() + " --resume --out " + part, d);
  EXPECT_EQ(other.rc, 2);
  EXPECT_NE(other.err.find("another campaign"), std::string::npos) << other.err;
}

// A campaign killed (kill -9: no handler runs, as with the OOM killer or a crash) loses none of
// the rows it finished: they are in its journal, and --resume continues from there to the
// uninterrupted runs.csv. A journal cut in the middle of a line is read up to it.
TEST(Cli, AKilledCampaignResumesFromItsJournalToTheUninterruptedRunsCsv) {
  const auto d = work_dir();
  write(d / "c.toml", campaign_text("", 300, 1.0));
  const auto whole = cli("campaign " + (d / "c.toml").string() + " --jobs 2 --quiet --out " + (d / "whole").string(), d);
  ASSERT_EQ(whole.rc, 0) << whole.err;
  EXPECT_FALSE(fs::exists(d / ".whole.journal")) << "the journal goes once the folder is written";
  const std::string part = (d / "part").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string c = (d / "c.toml").string(), err = (d / "stderr.txt").string();
    std::freopen(err.c_str(), "w", stderr);
    ::execl(EPCLUTCH_CLI, EPCLUTCH_CLI, "campaign", c.c_str(), "--jobs", "1", "--quiet", "--out", part.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // killed once a few rows are in the journal (the check phase takes its time first, longer under
  // the sanitizers): polled, not a fixed sleep
  const auto rows_in = [&] {
    const std::string j = fs::exists(d / ".part.journal") ? slurp(d / ".part.journal") : std::string();
    return std::count(j.begin(), j.end(), '\n') - 1;
  };
  for (int i = 0; i < 12000 && rows_in() < 3; ++i) ::usleep(5000);
  ::kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "it ended before the kill: " << slurp(d / "stderr.txt");
  ASSERT_FALSE(fs::exists(part)) << "killed before it wrote its folder";
  const std::string journal = slurp(d / ".part.journal");
  const auto lines = std::count(journal.begin(), journal.end(), '\n');
  ASSERT_GT(lines, 1) << "no row in the journal";
  EXPECT_LT(lines, 601) << "the kill came after the end";
  // a new campaign into the folder without --resume would lose them: refused
  const auto fresh = cli("campaign " + (d / "c.toml").string() + " --quiet --out " + part, d);
  EXPECT_EQ(fresh.rc, 2);
  EXPECT_NE(fresh.err.find("--resume"), std::string::npos) << fresh.err;
  // the last line cut short, as a kill in the middle of a write leaves it
  write(d / ".part.journal", journal.substr(0, journal.size() - 7));
  const auto resumed = cli("campaign " + (d / "c.toml").string() + " --jobs 2 --quiet --resume --out " + part, d);
  ASSERT_EQ(resumed.rc, 0) << resumed.err;
  EXPECT_EQ(slurp(d / "part" / "runs.csv"), slurp(d / "whole" / "runs.csv"));
  EXPECT_FALSE(fs::exists(d / ".part.journal"));
  for (const auto& e : fs::directory_iterator(d)) {
    EXPECT_EQ(e.path().filename().string().find(".part.tmp."), std::string::npos) << "the killed run's temporary folder is left: " << e.path();
  }
  // another campaign's journal is refused, naming it
  write(d / ".other.journal", journal);
  write(d / "o.toml", campaign_text("", 301, 1.0));
  const auto other = cli("campaign " + (d / "o.toml").string() + " --resume --out " + (d / "other").string(), d);
  EXPECT_EQ(other.rc, 2);
  EXPECT_NE(other.err.find(".other.journal:1"), std::string::npos) << other.err;
}

// A tuning stopped by a signal keeps its history; --resume runs only the candidates not done and
// ends with the uninterrupted history.csv and summary.
TEST(Cli, AnInterruptedTuningKeepsItsHistoryAndResumesToTheUninterruptedOne) {
  const auto d = work_dir();
  write(d / "fleet.toml", "base = \"" + kSrc + "/scenarios/thesis-ch4-pd-pwm.toml\"\nruns = 100\nseed = 3\n[vary]\n"
                          "\"plant.supply_pressure_pa\" = { dist = \"uniform\", low = 7e5, high = 9.5e5 }\n"
                          "[[compare]]\nname = \"pd\"\nset = [\"simulation.duration_s=1.0\"]\n");
  // Nelder-Mead: NLopt is in every build (the sanitizer build has no pagmo)
  write(d / "t.toml", "campaign = \"fleet.toml\"\nobjective = \"mean(mean_abs_position_error_m)\"\nbudget = 60\nmethod = \"nelder-mead\"\n[parameters]\n"
                      "\"controller.kp\" = { low = 100.0, high = 20000.0, scale = \"log\" }\n");
  const auto whole = cli("tune " + (d / "t.toml").string() + " --jobs 2 --quiet --out " + (d / "whole").string(), d);
  ASSERT_EQ(whole.rc, 0) << whole.err;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  const std::string part = (d / "part").string();
  if (pid == 0) {
    const std::string t = (d / "t.toml").string(), err = (d / "stderr.txt").string();
    std::freopen(err.c_str(), "w", stderr);
    ::execl(EPCLUTCH_CLI, EPCLUTCH_CLI, "tune", t.c_str(), "--jobs", "1", "--quiet", "--out", part.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::usleep(800000);
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 130) << slurp(d / "stderr.txt");
  EXPECT_NE(slurp(d / "stderr.txt").find("continue with --resume"), std::string::npos) << slurp(d / "stderr.txt");
  const std::string partial = slurp(d / "part" / "history.csv");
  const auto rows = std::count(partial.begin(), partial.end(), '\n') - 1;
  EXPECT_LT(rows, 60) << "the signal came after the end";
  EXPECT_NE(slurp(d / "part" / "summary.json").find("\"complete\": false"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "part" / "best.toml")) << "a stopped tuning has no holdout figures, no best.toml";
  const auto resumed = cli("tune " + (d / "t.toml").string() + " --jobs 2 --batch 3 --quiet --resume --out " + part, d);
  ASSERT_EQ(resumed.rc, 0) << resumed.err;
  EXPECT_EQ(slurp(d / "part" / "history.csv"), slurp(d / "whole" / "history.csv"));
  auto without_clock = [](std::string s) { return s.substr(0, s.find("\"wall_time_s\"")); };
  EXPECT_EQ(without_clock(slurp(d / "part" / "summary.json")), without_clock(slurp(d / "whole" / "summary.json")));
  EXPECT_EQ(slurp(d / "part" / "best.toml"), slurp(d / "whole" / "best.toml"));
  // another tuning (another budget) into it is refused
  const auto other = cli("tune " + (d / "t.toml").string() + " --set budget=61 --resume --out " + part, d);
  EXPECT_EQ(other.rc, 2);
  EXPECT_NE(other.err.find("another tuning"), std::string::npos) << other.err;
}

TEST(Cli, ACampaignsWorstRunsKeepTheirTraceAndTheirCommandReproducesThem) {
  const auto d = work_dir();
  write(d / "c.toml", campaign_text(""));
  const auto r = cli("campaign " + (d / "c.toml").string() + " --keep-traces 1 --out " + (d / "out").string(), d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("worst run of thesis: epclutch simulate"), std::string::npos) << r.out;
  // the printed command, run from the test's folder, gives the kept run's metrics exactly
  const auto at = r.out.find("worst run of thesis: ") + 21;
  std::string cmd = r.out.substr(at, r.out.find('\n', at) - at);
  cmd = cmd.substr(std::string("epclutch ").size());
  cmd = cmd.substr(0, cmd.rfind(" --out ")) + " --out " + (d / "alone").string();
  const auto alone = cli(cmd, d);
  ASSERT_EQ(alone.rc, 0) << alone.err;
  fs::path kept;
  for (const auto& e : fs::directory_iterator(d / "out" / "worst")) {
    if (e.path().filename().string().rfind("thesis-run-", 0) == 0) kept = e.path();
  }
  ASSERT_FALSE(kept.empty());
  EXPECT_TRUE(fs::exists(kept / "trace.csv"));
  EXPECT_EQ(slurp(kept / "trace.csv"), slurp(d / "alone" / "trace.csv"));
  auto without_clock = [](std::string m) {
    std::string out;
    std::istringstream in(m);
    for (std::string line; std::getline(in, line);) {
      if (line.find("wall_time_s") == std::string::npos && line.find("realtime_factor") == std::string::npos) out += line + "\n";
    }
    return out;
  };
  EXPECT_EQ(without_clock(slurp(kept / "metrics.json")), without_clock(slurp(d / "alone" / "metrics.json")));
}

TEST(Cli, VersionAndAMistypedSubcommandSayWhatTheyShould) {
  const auto d = work_dir();
  const auto v = cli("--version", d);
  EXPECT_EQ(v.rc, 0);
  EXPECT_EQ(v.out.rfind("epclutch ", 0), 0U) << v.out;
  const auto typo = cli("simulat scenarios/x.toml --out " + (d / "o").string(), d);
  EXPECT_EQ(typo.rc, 2);
  EXPECT_NE(typo.err.find("unknown subcommand 'simulat' (did you mean 'simulate'?)"), std::string::npos) << typo.err;
  EXPECT_NE(typo.err.find("campaign"), std::string::npos) << "the subcommands are listed: " << typo.err;
  const auto far = cli("frobnicate", d);
  EXPECT_EQ(far.rc, 2);
  EXPECT_EQ(far.err.find("did you mean"), std::string::npos) << far.err;
  EXPECT_FALSE(fs::exists(d / "o"));
}

TEST(Cli, AnalyzeTakesAScenarioWithItsOwnGains) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-ch4-dual-mode-pre-prototype.toml";
  auto number = [](const std::string& json, const std::string& key) {
    const auto at = json.find("\"" + key + "\":");
    return at == std::string::npos ? std::nan("") : std::strtod(json.c_str() + at + key.size() + 3, nullptr);
  };
  const auto preset = cli("analyze --preset pre-prototype --json", d);
  const auto same = cli("analyze " + sc + " --json", d);
  ASSERT_EQ(same.rc, 0) << same.err;
  // the scenario's controller is the preset's: the same epsilon, and the thesis's figure beside it
  EXPECT_EQ(number(same.out, "attraction_level"), number(preset.out, "attraction_level"));
  EXPECT_EQ(number(same.out, "attraction_level_thesis"), 9.7e-7);
  // its own gains: another epsilon, no thesis figure to compare with
  const auto own = cli("analyze " + sc + " --set controller.k=300.0 --set controller.alpha1=400.0 --json", d);
  ASSERT_EQ(own.rc, 0) << own.err;
  EXPECT_NE(number(own.out, "attraction_level"), number(preset.out, "attraction_level"));
  EXPECT_NE(own.out.find("\"attraction_level_thesis\": null"), std::string::npos) << own.out;
  const auto text = cli("analyze " + sc + " --set controller.k=300.0", d);
  EXPECT_NE(text.out.find("the controller of " + sc), std::string::npos) << text.out;
  // the analysis covers the actuator's own stroke: a 32 mm actuator is analysed over [0, 32 mm]
  EXPECT_EQ(number(same.out, "stroke_m"), 0.025);
  const auto long_stroke = cli("analyze " + sc + " --set plant.stroke_m=0.032 --json", d);
  ASSERT_EQ(long_stroke.rc, 0) << long_stroke.err;
  EXPECT_EQ(number(long_stroke.out, "stroke_m"), 0.032);
  EXPECT_NE(long_stroke.out.find("[0, 32 mm]"), std::string::npos) << long_stroke.out;
  // a wider range of references can only lower the worst case (epsilon is a minimum over them)
  EXPECT_LE(number(long_stroke.out, "attraction_level"), number(same.out, "attraction_level"));
  // a controller without the analysis is named
  const auto pd = cli("analyze " + kSrc + "/scenarios/thesis-ch4-pd-pwm.toml", d);
  EXPECT_EQ(pd.rc, 2);
  EXPECT_NE(pd.err.find("controller.kind"), std::string::npos) << pd.err;
  EXPECT_EQ(cli("analyze", d).rc, 2);
}

TEST(Cli, SimulateWarnsWhenTheLocalGainsCannotAct) {
  const auto d = work_dir();
  // the main job's computed epsilon keeps the dual-mode controller global: its local gains do nothing
  const auto r = cli("simulate " + kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml --set simulation.duration_s=2.0 --set controller.k=300.0 --quiet --out " +
                         (d / "o").string(),
                     d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("warning: the dual-mode controller never entered its local mode"), std::string::npos) << r.err;
  // where it does switch, no warning
  const auto ok = cli("simulate " + kSrc + "/scenarios/thesis-ch4-dual-mode-pre-prototype-relaxed.toml --quiet --out " + (d / "p").string(), d);
  ASSERT_EQ(ok.rc, 0) << ok.err;
  EXPECT_EQ(ok.err.find("warning"), std::string::npos) << ok.err;
}

namespace {
// the metric's value in a metrics.json or fit.json (the first number after the key)
double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return std::nan("");
  const auto from = json.find_first_of("-0123456789", json.find(':', at));
  return std::stod(json.substr(from));
}
}  // namespace

// how the writers print a number (shortest round trip, as fmt's {})
std::string fmt_theta(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  std::string t = o.str();
  // trim to the shortest text that reads back to v
  for (int p = 1; p <= 17; ++p) {
    std::ostringstream q;
    q.precision(p);
    q << v;
    if (std::stod(q.str()) == v) return q.str();
  }
  return t;
}

// The user's own actuator in every command: observe, identify and bound take --plant
// PRESET|SCENARIO.toml and plant.KEY overrides; observer.model takes a scenario file or a table;
// the resolved model is written beside the output and reads back to the same results.
TEST(Cli, YourOwnActuatorInObserveIdentifyAndBound) {
  const auto d = work_dir();
  // the user's clutch: a worn load (theta [3, 6] instead of Table 5.1's [4, 5]), more damping and
  // slower valves; its log without position noise, so that the model's error shows
  write(d / "my-clutch.toml", "[plant]\npreset = \"thesis-ch5\"\ntheta = [3.0, 6.0]\nviscous_damping = 3200.0\n"
                              "[valves]\nsupply_delay_s = 0.0025\nexhaust_delay_s = 0.004\n");
  const std::string mine = (d / "my-clutch.toml").string();
  const std::string sc = kSrc + "/scenarios/thesis-ch5-truck-log.toml";
  ASSERT_EQ(cli("simulate " + sc + " --out " + (d / "log").string() +
                    " --quiet --set reference.repeat=6 --set plant.theta=[3,6] --set plant.viscous_damping=3200"
                    " --set valves.supply_delay_s=0.0025 --set valves.exhaust_delay_s=0.004"
                    " --set sensors.position_noise_std_m=0 --set sensors.position_noise_mean_m=0",
                d).rc, 0);
  const std::string log = (d / "log" / "trace.csv").string();

  // observe: the reduced-order observer (fixed weights) with the clutch's own model is far closer
  // than with the thesis's model, and --plant FILE, --plant PRESET --set and observer.model=FILE agree
  auto observe = [&](const std::string& name, const std::string& extra) {
    const CliRun r = cli("observe " + log + " --observer reduced-order --window 2,15 --quiet --out " + (d / name).string() + " " + extra, d);
    EXPECT_EQ(r.rc, 0) << name << ": " << r.err;
    return json_number(slurp(d / name / "metrics.json"), "mean_abs_pressure_error_pa");
  };
  const double thesis = observe("obs-thesis", "");
  const double own = observe("obs-file", "--plant " + mine);
  EXPECT_LT(own, 0.3 * thesis) << "own model " << own << " Pa, thesis model " << thesis << " Pa";
  observe("obs-preset", "--plant thesis-ch5 --set plant.theta=[3,6] --set plant.viscous_damping=3200 "
                        "--set valves.supply_delay_s=0.0025 --set valves.exhaust_delay_s=0.004");
  observe("obs-model", "--set observer.model=" + mine + " --set observer.supply_delay_s=0.0025 --set observer.exhaust_delay_s=0.004");
  EXPECT_TRUE(slurp(d / "obs-file" / "trace.csv") == slurp(d / "obs-preset" / "trace.csv")) << "the traces differ";
  EXPECT_TRUE(slurp(d / "obs-file" / "trace.csv") == slurp(d / "obs-model" / "trace.csv")) << "the traces differ";
  // the resolved model beside the output, read back by --plant: the same run
  const std::string model = slurp(d / "obs-file" / "model.toml");
  EXPECT_NE(model.find("viscous_damping = 3200"), std::string::npos) << model;
  EXPECT_NE(slurp(d / "obs-file" / "observer.toml").find("[observer.model]"), std::string::npos);
  observe("obs-again", "--plant " + (d / "obs-file" / "model.toml").string());
  EXPECT_TRUE(slurp(d / "obs-file" / "trace.csv") == slurp(d / "obs-again" / "trace.csv")) << "the traces differ";

  // identify: --plant FILE equals the preset with the same overrides; model.toml holds the fit
  const std::string alog_sc = kSrc + "/scenarios/thesis-appendix-a-log.toml";
  ASSERT_EQ(cli("simulate " + alog_sc + " --out " + (d / "alog").string() + " --quiet --set reference.repeat=2 --set plant.mass_kg=2.5", d).rc, 0);
  write(d / "heavy.toml", "[plant]\npreset = \"thesis-appendix-a\"\nmass_kg = 2.5\n");
  auto identify = [&](const std::string& name, const std::string& extra) {
    const CliRun r = cli("identify " + (d / "alog" / "trace.csv").string() + " --quiet --out " + (d / name).string() + " " + extra, d);
    EXPECT_EQ(r.rc, 0) << name << ": " << r.err;
    return slurp(d / name / "fit.json");
  };
  const std::string by_file = identify("fit-file", "--plant " + (d / "heavy.toml").string());
  const std::string by_set = identify("fit-set", "--set plant.mass_kg=2.5");
  auto theta = [](const std::string& j) { return j.substr(j.find("\"theta\""), j.find(']', j.find("\"theta\"")) - j.find("\"theta\"")); };
  EXPECT_EQ(theta(by_file), theta(by_set));
  EXPECT_NE(by_file.find("heavy.toml"), std::string::npos) << "fit.json names the model";
  const std::string fit_model = slurp(d / "fit-file" / "model.toml");
  EXPECT_NE(fit_model.find("mass_kg = 2.5"), std::string::npos) << fit_model;
  const double t1 = json_number(by_file, "theta");
  EXPECT_NE(fit_model.find(fmt_theta(t1)), std::string::npos) << "model.toml holds the fitted theta " << t1 << ":\n" << fit_model;

  // bound: slower valves of the user's actuator reach every step later than the scenario's own
  const std::string main_sc = kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml";
  write(d / "slow.toml", "[plant]\npreset = \"thesis-ch6\"\n[valves]\nsupply_delay_s = 0.008\nexhaust_delay_s = 0.009\n");
  const CliRun own_bound = cli("bound " + main_sc + " --json", d);
  const CliRun slow_bound = cli("bound " + main_sc + " --plant " + (d / "slow.toml").string() + " --json", d);
  const CliRun set_bound = cli("bound " + main_sc + " --plant thesis-ch6 --set valves.supply_delay_s=0.008 --set valves.exhaust_delay_s=0.009 --json", d);
  ASSERT_EQ(own_bound.rc, 0) << own_bound.err;
  ASSERT_EQ(slow_bound.rc, 0) << slow_bound.err;
  EXPECT_EQ(slow_bound.out, set_bound.out);
  EXPECT_GT(json_number(slow_bound.out, "floor_mean_abs_position_error_m"), json_number(own_bound.out, "floor_mean_abs_position_error_m"));

  // bad actuators: exit 2 naming the option or key
  const fs::path out = d / "bad";
  expect_bad_input(cli("observe " + log + " --observer full-order --plant thesis-ch9 --out " + out.string(), d), out, "--plant", "thesis-ch9");
  expect_bad_input(cli("identify " + log + " --plant " + (d / "nosuch.toml").string() + " --out " + out.string(), d), out, "nosuch.toml",
                   "cannot open");
  expect_bad_input(cli("observe " + log + " --observer full-order --set observer.model=thesis-ch9 --out " + out.string(), d), out,
                   "--set", "observer.model");
  write(d / "noplant.toml", "[valves]\nsupply_delay_s = 0.002\n");
  expect_bad_input(cli("observe " + log + " --observer full-order --set observer.model=" + (d / "noplant.toml").string() + " --out " +
                           out.string(), d), out, "observer.model", "no [plant] table");
  expect_bad_input(cli("identify " + log + " --set observer.l_v=1 --out " + out.string(), d), out, "--set", "observer.l_v");
  // a misspelt table in an actuator or a model file is refused as in a scenario (it was read as
  // no valves at all: the default delays, silently); a folder named like a preset does not shadow it
  write(d / "typo.toml", "[plant]\npreset = \"thesis-ch5\"\n[valve]\nsupply_delay_s = 0.05\n");
  expect_bad_input(cli("observe " + log + " --observer full-order --plant " + (d / "typo.toml").string() + " --out " + out.string(), d), out,
                   "typo.toml:3", "valve");
  expect_bad_input(cli("observe " + log + " --observer full-order --set observer.model=" + (d / "typo.toml").string() + " --out " +
                           out.string(), d), out, "typo.toml:3", "valve");
  fs::create_directories(d / "thesis-ch5");
  const CliRun shadow = cli("bound " + kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml --plant thesis-ch5", d, "cd '" + d.string() + "' && ");
  EXPECT_EQ(shadow.rc, 0) << shadow.err;
}

// A scenario's observer (and predictive controller) may take its model from another scenario
// file or from a table of [plant] keys; the resolved scenario.toml writes it as a table and
// reproduces the run bit for bit.
TEST(Cli, AnObserverModelFromAFileOrATableIsWrittenBackAndReproduces) {
  const auto d = work_dir();
  write(d / "ecu-model.toml", "[plant]\npreset = \"thesis-ch6\"\ntheta = [3.5, 5.5]\n");
  const std::string base = slurp(kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml");
  for (const std::string& model : {std::string("\"ecu-model.toml\""), std::string("{ preset = \"thesis-ch6\", theta = [3.5, 5.5] }")}) {
    SCOPED_TRACE(model);
    std::string text = base;
    const auto at = text.find("[observer]");
    ASSERT_NE(at, std::string::npos);
    text.insert(text.find('\n', at) + 1, "model = " + model + "\n");
    write(d / "scenario.toml", text);
    const fs::path first = d / "first", again = d / "again";
    fs::remove_all(first);
    fs::remove_all(again);
    const CliRun r = cli("simulate " + (d / "scenario.toml").string() + " --quiet --set simulation.duration_s=3 --out " + first.string(), d);
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string resolved = slurp(first / "scenario.toml");
    EXPECT_NE(resolved.find("[observer.model]"), std::string::npos) << resolved;
    ASSERT_EQ(cli("simulate " + (first / "scenario.toml").string() + " --quiet --out " + again.string(), d).rc, 0);
    EXPECT_TRUE(slurp(first / "trace.csv") == slurp(again / "trace.csv")) << "the traces differ";
    // the same text, but for the note that epsilon was computed (the second run reads it as a number)
    EXPECT_EQ(replace_all(resolved, "# epsilon computed by the attraction analysis (epsilon = \"auto\")\n", ""), slurp(again / "scenario.toml"));
  }
}

// compare: the metrics of two runs side by side with the ratio, the thesis's own figures only for
// the thesis experiment unchanged, and every scenario key that differs; report: one HTML file.
TEST(Cli, CompareShowsTheMetricsTheThesisFiguresAndTheScenarioDiff) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-ch4-local-pre-prototype.toml";
  ASSERT_EQ(cli("simulate " + sc + " --quiet --out " + (d / "thesis").string(), d).rc, 0);
  ASSERT_EQ(cli("simulate " + sc + " --quiet --set controller.k=300 --out " + (d / "k300").string(), d).rc, 0);
  const CliRun r = cli("compare " + (d / "thesis").string() + " " + (d / "k300").string(), d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("(the thesis experiment thesis-ch4-local-pre-prototype, unchanged)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("k300 (the thesis"), std::string::npos) << "a changed run is not the thesis's experiment";
  EXPECT_NE(r.out.find("A: 0.0017 (Table 4.6)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("scenario differences (1 keys):\n  controller.k: A 382.0 | B 300.0"), std::string::npos) << r.out;
  // the ratio column is B / A of the metrics.json values
  const std::string ma = slurp(d / "thesis" / "metrics.json"), mb = slurp(d / "k300" / "metrics.json");
  const double a = json_number(ma, "input_switches"), b = json_number(mb, "input_switches");
  std::ostringstream ratio;
  ratio << std::fixed << std::setprecision(3) << b / a;
  const auto row = r.out.find("\ninput_switches");
  ASSERT_NE(row, std::string::npos);
  EXPECT_NE(r.out.substr(row, r.out.find('\n', row + 1) - row).find(ratio.str()), std::string::npos) << r.out;
  const CliRun j = cli("compare " + (d / "thesis").string() + " " + (d / "k300").string() + " --json", d);
  ASSERT_EQ(j.rc, 0);
  EXPECT_NE(j.out.find("\"thesis_experiment\": \"thesis-ch4-local-pre-prototype\""), std::string::npos) << j.out;
  EXPECT_NE(j.out.find("\"key\": \"controller.k\""), std::string::npos);

  // report: one file, replaced only with --force, never a folder
  const CliRun rep = cli("report " + (d / "thesis").string() + " " + (d / "k300").string() + " --out " + (d / "r.html").string(), d);
  if (rep.rc == 2 && rep.err.find("plotly.js") != std::string::npos) {
    GTEST_SKIP() << "python3-plotly (plotly.js) is not installed: " << rep.err;
  }
  ASSERT_EQ(rep.rc, 0) << rep.err;
  EXPECT_GT(fs::file_size(d / "r.html"), 1'000'000u) << "plotly.js is inlined";
  EXPECT_EQ(cli("report " + (d / "thesis").string() + " --out " + (d / "r.html").string(), d).rc, 2);
  EXPECT_EQ(cli("report " + (d / "thesis").string() + " --out " + (d / "r.html").string() + " --force", d).rc, 0);
  const CliRun folder = cli("report " + (d / "thesis").string() + " --out " + d.string(), d);
  EXPECT_EQ(folder.rc, 2);
  EXPECT_NE(folder.err.find("is a folder"), std::string::npos) << folder.err;
  // --force replaces a report, never what it reads nor a device
  const auto trace = slurp(d / "thesis" / "trace.csv");
  const CliRun own = cli("report " + (d / "thesis").string() + " --out " + (d / "thesis" / "trace.csv").string() + " --force", d);
  EXPECT_EQ(own.rc, 2) << own.err;
  EXPECT_NE(own.err.find("does not replace what it reads"), std::string::npos) << own.err;
  EXPECT_TRUE(slurp(d / "thesis" / "trace.csv") == trace);
  const CliRun dev = cli("report " + (d / "thesis").string() + " --out /dev/null --force", d);
  EXPECT_EQ(dev.rc, 2) << dev.err;
  EXPECT_NE(dev.err.find("not a regular file"), std::string::npos) << dev.err;
  fs::create_directories(d / "empty");
  const CliRun none = cli("compare " + (d / "thesis").string() + " " + (d / "empty").string(), d);
  EXPECT_EQ(none.rc, 2);
  EXPECT_NE(none.err.find("holds no metrics.json"), std::string::npos) << none.err;
  EXPECT_EQ(cli("compare " + (d / "thesis").string(), d).rc, 2);
}

// Short options where CLI11 makes them natural (-o, -f, -q, -s, -j), and one list syntax
// everywhere: a,b,c or [a,b,c] in the options and in --set alike.
TEST(Cli, ShortOptionsAndOneListSyntax) {
  const auto d = work_dir();
  const std::string sc = kSrc + "/scenarios/thesis-ch4-pd-pwm.toml";  // no computed epsilon: fast under the sanitizers too
  ASSERT_EQ(cli("simulate " + sc + " --quiet --set simulation.duration_s=1 --set 'metrics.engage_zone_m=[0.003,0.0085]' --out " + (d / "long").string(), d).rc, 0);
  const CliRun r = cli("simulate " + sc + " -q -s simulation.duration_s=1 -s metrics.engage_zone_m=0.003,0.0085 -o " + (d / "short").string(), d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(slurp(d / "long" / "trace.csv") == slurp(d / "short" / "trace.csv"));
  EXPECT_NE(slurp(d / "short" / "scenario.toml").find("engage_zone_m = [0.003, 0.0085]"), std::string::npos);
  EXPECT_EQ(cli("simulate " + sc + " -q -s simulation.duration_s=1 -o " + (d / "short").string(), d).rc, 2) << "exists";
  EXPECT_EQ(cli("simulate " + sc + " -q -f -s simulation.duration_s=1 -o " + (d / "short").string(), d).rc, 0);
  // a bare word is still a string; a list of words is not an array of them
  const CliRun w = cli("simulate " + sc + " -q -s controller.kind=local,global -o " + (d / "bad").string(), d);
  EXPECT_EQ(w.rc, 2);
  EXPECT_NE(w.err.find("local,global"), std::string::npos) << w.err;
  // the options' lists take both forms
  const std::string log = (d / "long" / "trace.csv").string();
  const CliRun a = cli("observe " + log + " --observer full-order -q --window 0.2,0.8 -o " + (d / "w1").string(), d);
  const CliRun b = cli("observe " + log + " --observer full-order -q --window [0.2,0.8] -o " + (d / "w2").string(), d);
  ASSERT_EQ(a.rc, 0) << a.err;
  ASSERT_EQ(b.rc, 0) << b.err;
  EXPECT_EQ(slurp(d / "w1" / "metrics.json").substr(0, 200), slurp(d / "w2" / "metrics.json").substr(0, 200));
}
