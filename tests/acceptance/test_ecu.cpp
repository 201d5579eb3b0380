// SPDX-License-Identifier: Apache-2.0
// epclutch ecu-config as a user runs it: the header and the JSON of a scenario, bad input refused
// with exit 2 and nothing written. (The header against simulate, bit for bit: ecu.replay.*.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"

namespace fs = std::filesystem;
using namespace epclutch_acceptance;

namespace {
const std::string kSrc = EPCLUTCH_SOURCE_DIR;

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

TEST(Cli, EcuConfigWritesTheHeaderAndTheJsonOfAScenario) {
  const auto d = work_dir();
  // a shipped scenario by name; the header to the standard output
  const CliRun h = cli("ecu-config thesis-ch6-observer-dual-mode --namespace truck_a", d);
  ASSERT_EQ(h.rc, 0) << h.err;
  EXPECT_NE(h.out.find("namespace truck_a {"), std::string::npos);
  EXPECT_NE(h.out.find("inline constexpr EstimatorParams kEstimator = {"), std::string::npos);
  // --out NAME.json is JSON; --set applies as in simulate
  const CliRun j = cli("ecu-config " + kSrc + "/scenarios/epclutch-recommended.toml --set controller.band_m=0.25e-3 --out " + (d / "cfg.json").string(), d);
  ASSERT_EQ(j.rc, 0) << j.err;
  const auto cfg = nlohmann::json::parse(read(d / "cfg.json"));
  EXPECT_EQ(cfg["controller"]["kind"], "predictive");
  EXPECT_EQ(cfg["estimator"]["params"]["base"]["sample_period"].get<double>(), 1e-3);
  EXPECT_EQ(cfg["sample_period_s"].get<double>(), 1e-3);
  EXPECT_EQ(cfg["controller"]["params"]["settings"]["band"].get<double>(), 0.25e-3);
  // the same file again: replaced whole, no partial file left
  ASSERT_EQ(cli("ecu-config " + kSrc + "/scenarios/epclutch-recommended.toml --format cpp --out " + (d / "cfg.json").string(), d).rc, 0);
  EXPECT_NE(read(d / "cfg.json").find("#pragma once"), std::string::npos);
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(Cli, EcuConfigRefusesWhatCannotRunOnAnEcuAndWritesNothing) {
  const auto d = work_dir();
  const std::string s = kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml";
  struct Case {
    std::string args, key;
  };
  for (const Case& c : {Case{"--set observer.kind=\"true-state\"", "observer.kind"}, Case{"--namespace 9lives", "namespace"},
                        Case{"--set controller.kind=\"none\"", "controller.kind"}, Case{"--format yaml", "format"}}) {
    const CliRun r = cli("ecu-config " + s + " " + c.args + " --out " + (d / "x.hpp").string(), d);
    EXPECT_EQ(r.rc, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(d / "x.hpp")) << c.args;
    for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

TEST(Cli, EcuConfigToAFolderIsRefused) {
  const auto d = work_dir();
  const CliRun r = cli("ecu-config thesis-ch6-observer-dual-mode --out " + d.string(), d);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
}

// A run folder's name reaches the terminal as text: an escape sequence in it (the window title
// rewritten, the screen cleared) is shown escaped.
TEST(Cli, ControlCharactersInNamesReachTheTerminalEscaped) {
  const auto d = work_dir();
  const fs::path a = d / "run\x1b]0;pwned\x07", b = d / "plain";
  const std::string sc = kSrc + "/scenarios/thesis-ch4-pd-pwm.toml";
  ASSERT_EQ(cli("simulate " + sc + " --quiet --set simulation.duration_s=0.5 --out '" + a.string() + "'", d).rc, 0);
  ASSERT_EQ(cli("simulate " + sc + " --quiet --set simulation.duration_s=0.5 --out " + b.string(), d).rc, 0);
  const CliRun r = cli("compare '" + a.string() + "' " + b.string(), d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos);
  EXPECT_EQ(r.out.find('\x07'), std::string::npos);
  EXPECT_NE(r.out.find("run\\x1b]0;pwned\\x07"), std::string::npos) << r.out;
  // and in an error message
  const CliRun e = cli("compare '" + a.string() + "' '" + (d / "none\x1b[2J").string() + "'", d);
  EXPECT_EQ(e.rc, 2);
  EXPECT_EQ(e.err.find('\x1b'), std::string::npos) << e.err;
}
