// SPDX-License-Identifier: Apache-2.0
// Each kind of the [observer] and [controller] tables owns its keys: a key of another kind is
// refused naming the kinds that have it, a missing kind or preset is refused with the choices,
// `--set TABLE.kind=...` drops the file's keys the new kind does not have (with a note), and the
// writer writes a kind's own keys only, so that the resolved scenario reads back for every kind.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/kinds.hpp"
#include "scenario_error.hpp"

using namespace epclutch;
using io::InputError;

namespace {
const std::string kBase = "[plant]\npreset = \"thesis-ch6\"\n[simulation]\nduration_s = 0.1\n";
const std::string kSrc = EPCLUTCH_SOURCE_DIR;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
}  // namespace

// what was accepted and dropped with exit 0 before each kind owned its keys
TEST(KindKeys, AKeyOfAnotherKindIsRefusedNamingTheKindsThatHaveIt) {
  struct Case {
    std::string table, kind, key, value, kinds;
  };
  const std::vector<Case> cases = {
      {"observer", "ekf", "gamma", "1e-6", "\"adaptive-reduced-order\", \"full-order\", \"full-order-filtered\""},
      {"observer", "ekf", "lambda_theta", "1.0", "\"gradient\""},
      {"observer", "ekf", "l_y", "10.0", "\"full-order\", \"full-order-filtered\""},
      {"observer", "reduced-order", "process_force_std_n", "1.0", "\"ekf\", \"ukf\""},
      {"observer", "reduced-order", "freeze_debounce", "3", "\"adaptive-reduced-order\", \"full-order\", \"gradient\""},
      {"observer", "true-state", "l_v", "2000.0", "\"reduced-order\", \"adaptive-reduced-order\", \"full-order\", \"gradient\""},
      {"controller", "global", "k", "50.0", "\"local\", \"dual-mode\""},
      {"controller", "global", "beta1", "1.0", "\"local\", \"dual-mode\""},
      {"controller", "local", "alpha2", "1.0", "\"global\", \"dual-mode\""},
      {"controller", "local", "epsilon", "1e-3", "\"dual-mode\""},
      {"controller", "pd-pwm", "k", "50.0", "\"local\", \"dual-mode\""},
      {"controller", "predictive", "deadband_m", "2e-4", "\"local\", \"global\", \"dual-mode\", \"pd-pwm\""},
      {"controller", "dual-mode", "horizon_s", "0.1", "\"predictive\""},
      {"controller", "pd-pwm", "commands", "\"c.csv\"", "\"open-loop\""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.table + " " + c.kind + " " + c.key);
    const std::string preset = c.table == "controller" && (c.kind == "local" || c.kind == "global" || c.kind == "dual-mode")
                                   ? "preset = \"pre-prototype\"\n"
                                   : "";
    const auto e = scenario_error(kBase + "[" + c.table + "]\nkind = \"" + c.kind + "\"\n" + preset + c.key + " = " + c.value + "\n");
    EXPECT_EQ(e.key(), c.table + "." + c.key);
    EXPECT_EQ(e.line(), preset.empty() ? 7 : 8);
    EXPECT_TRUE(contains(e.message(), "applies only to kind = " + c.kinds)) << e.message();
    EXPECT_TRUE(contains(e.message(), "(this table's kind is \"" + c.kind + "\")")) << e.message();
  }
  // a key no kind has stays an unknown key
  EXPECT_TRUE(contains(scenario_error(kBase + "[observer]\nkind = \"ekf\"\ngama = 1\n").message(), "unknown key"));
}

TEST(KindKeys, AMissingKindOrPresetIsRefusedWithTheChoices) {
  auto e = scenario_error(kBase + "[observer]\nd0 = 4500.0\n");
  EXPECT_EQ(e.key(), "observer.kind");
  EXPECT_TRUE(contains(e.message(), "required: one of \"none\", \"true-state\"")) << e.message();
  e = scenario_error(kBase + "[controller]\nkp = 1000.0\n");
  EXPECT_EQ(e.key(), "controller.kind");
  EXPECT_TRUE(contains(e.message(), "\"pd-pwm\", \"predictive\"")) << e.message();
  for (const char* kind : {"local", "global", "dual-mode"}) {
    e = scenario_error(kBase + "[controller]\nkind = \"" + kind + "\"\n");
    EXPECT_EQ(e.key(), "controller.preset") << kind;
    EXPECT_TRUE(contains(e.message(), "\"pre-prototype\" or \"prototype\"")) << e.message();
  }
}

TEST(KindKeys, SettingTheKindDropsTheKeysTheNewKindDoesNotHave) {
  // the thesis's Chapter 6 file (full-order observer, dual-mode controller) serves the EKF and the
  // predictive controller with two --set
  const std::string ch6 = kSrc + "/scenarios/thesis-ch6-observer-dual-mode-offset.toml";
  const auto s = app::load_scenario(ch6, {"observer.kind=ekf", "controller.kind=predictive"});
  EXPECT_EQ(s.observer_kind(), "ekf");
  EXPECT_EQ(s.controller_kind(), "predictive");
  ASSERT_EQ(s.notes.size(), 1u);  // the observer's keys (theta0, d0) are the EKF's too
  EXPECT_TRUE(contains(s.notes[0], "controller.kind = \"predictive\"")) << s.notes[0];
  for (const char* key : {"preset", "load_basis", "viscous_damping", "deadband_m", "epsilon"}) {
    EXPECT_TRUE(contains(s.notes[0], key)) << s.notes[0];
  }
  EXPECT_FALSE(contains(s.notes[0], "kind,")) << s.notes[0];
  // the observer's own keys are kept: theta0 = [5, 9] of the file
  const auto* ekf = std::get_if<estimation::ExtendedKalmanFilterParams>(&s.config.estimator);
  ASSERT_NE(ekf, nullptr);
  EXPECT_EQ(ekf->theta0[0], 5.0);
  EXPECT_EQ(ekf->d0, 4500.0);
  // without the kind switched, the same keys are errors; a key given by --set with the kind is refused, never dropped
  const auto with_gamma = app::load_scenario(ch6, {"observer.kind=full-order-filtered", "observer.gamma=1e-6", "controller.epsilon=1e-3"});
  EXPECT_TRUE(with_gamma.notes.empty());
  try {
    (void)app::load_scenario(ch6, {"controller.kind=pd-pwm", "controller.k=50"});
    ADD_FAILURE() << "controller.k with kind = pd-pwm accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "controller.k");
    EXPECT_EQ(e.file(), "--set");
  }
  // an observer table of one kind serves another
  const auto gradient = app::parse_scenario(kBase + "[observer]\nkind = \"ekf\"\nprocess_force_std_n = 2.0\nd0 = 3000.0\n", "s.toml",
                                            {"observer.kind=gradient"});
  ASSERT_EQ(gradient.notes.size(), 1u);
  EXPECT_TRUE(contains(gradient.notes[0], "observer.kind = \"gradient\"")) << gradient.notes[0];
  EXPECT_TRUE(contains(gradient.notes[0], ": process_force_std_n")) << gradient.notes[0];
  EXPECT_EQ(std::get<estimation::GradientObserverParams>(gradient.config.estimator).d0, 3000.0);
}

// every kind's resolved scenario holds its own keys only and reads back to the same scenario
TEST(KindKeys, EveryKindWritesItsOwnKeysAndReadsBack) {
  const std::string ref = "[reference]\nkind = \"clutch-sequence\"\n";
  for (auto observer : kind_names<estimation::EstimatorParams>()) {
    for (const std::string controller : {"none", "dual-mode", "pd-pwm", "predictive"}) {
      SCOPED_TRACE(std::string(observer) + " + " + controller);
      std::string text = kBase + "[sensors]\npressure = true\n[observer]\nkind = \"" + std::string(observer) + "\"\n[controller]\nkind = \"" + controller + "\"\n";
      if (controller == "dual-mode") text += "preset = \"prototype\"\nepsilon = 1e-3\nload_basis = \"thesis-ch3\"\n";
      if (controller != "none") text += ref;
      const auto a = app::parse_scenario(text, "s.toml");
      std::ostringstream out;
      io::write_scenario(out, a);
      const std::string written = out.str();
      if (observer == "ekf") {
        EXPECT_FALSE(contains(written, "\ngamma =")) << written;
        EXPECT_FALSE(contains(written, "\nl_v =")) << written;
        EXPECT_TRUE(contains(written, "\nprocess_force_std_n =")) << written;
      }
      if (observer == "full-order") {
        EXPECT_FALSE(contains(written, "\nprocess_force_std_n =")) << written;
      }
      const auto b = app::parse_scenario(written, "resolved.toml");
      std::ostringstream again;
      io::write_scenario(again, b);
      EXPECT_EQ(again.str(), written);
    }
  }
}

// The keys that are pairs, integers or a choice of two names are typed entries of the schema:
// checked, read into their members, written back and described (with the default) from one entry.
TEST(KindKeys, PairsIntegersAndChoicesAreCheckedReadWrittenAndDescribedFromOneEntry) {
  const std::string observer = kBase + "[observer]\nkind = \"full-order\"\n";
  auto message = [](const std::string& text, const std::vector<std::string>& sets) { return std::string(scenario_error(text, sets).what()); };
  EXPECT_TRUE(contains(message(observer, {"observer.theta_bounds=[2.0, 1.0]"}), "observer.theta_bounds: must be [low, high] with low < high"));
  EXPECT_TRUE(contains(message(observer, {"observer.d_bounds=[1.0, 1.0]"}), "observer.d_bounds: must be [low, high] with low < high"));
  EXPECT_TRUE(contains(message(observer, {"observer.boost_zone_m=[-1e-3, 4e-3]"}), "observer.boost_zone_m"));
  EXPECT_TRUE(contains(message(observer, {"observer.freeze_debounce=0"}), "observer.freeze_debounce"));
  EXPECT_TRUE(contains(message(observer, {"observer.freeze_debounce=2.5"}), "must be an integer"));
  EXPECT_TRUE(contains(message(kBase, {"metrics.engage_zone_m=[8e-3, 3e-3]"}), "metrics.engage_zone_m: must be [low, high] with low < high"));

  const auto s = app::parse_scenario(observer, "s.toml",
                                     {"observer.boost_zone_m=[4e-3, 4e-3]", "observer.freeze_debounce=7", "observer.d_bounds=[10.0, 2e4]",
                                      "metrics.engage_zone_m=[2e-3, 9e-3]"});
  const auto& p = std::get<estimation::FullOrderObserverParams>(s.config.estimator);
  EXPECT_EQ(p.adaptation.boost_low, 4e-3);  // equal ends allowed: an empty boost zone
  EXPECT_EQ(p.adaptation.boost_high, 4e-3);
  EXPECT_EQ(p.freeze.debounce, 7);
  EXPECT_EQ(p.adaptation.d_min, 10.0);
  EXPECT_EQ(p.adaptation.d_max, 2e4);
  EXPECT_EQ(s.config.metrics.engage_zone_high, 9e-3);
  std::ostringstream out;
  io::write_scenario(out, s);
  for (const char* line : {"\nboost_zone_m = [0.004, 0.004]\n", "\nfreeze_debounce = 7\n", "\nd_bounds = [10.0, 20000.0]\n",
                           "\nengage_zone_m = [0.002, 0.009]\n"}) {
    EXPECT_TRUE(contains(out.str(), line)) << line << out.str();
  }

  const std::string predictive = kBase + "[sensors]\npressure = true\n[reference]\nkind = \"clutch-sequence\"\n[controller]\nkind = \"predictive\"\n";
  EXPECT_TRUE(contains(message(predictive, {"controller.corrections=\"sometimes\""}), "\"from-rest\", \"any-time\""));
  const auto q = app::parse_scenario(predictive, "s.toml", {"controller.corrections=\"any-time\"", "controller.position=\"measured\""});
  const auto& st = std::get<control::PredictiveControllerParams>(q.config.controller).settings;
  EXPECT_FALSE(st.corrections_from_rest);
  EXPECT_TRUE(st.measured_position);
  EXPECT_FALSE(st.sub_sample_closing);  // the default, as the key table says
  std::ostringstream written;
  io::write_scenario(written, q);
  EXPECT_TRUE(contains(written.str(), "\ncorrections = \"any-time\"\n")) << written.str();
  EXPECT_TRUE(contains(written.str(), "\nposition = \"measured\"\n")) << written.str();

  const std::string keys = io::scenario_keys_markdown();
  EXPECT_TRUE(contains(keys, "| `freeze_debounce` | adaptive-reduced-order, full-order, gradient, full-order-filtered, ekf, ukf | integer in [1, 1000] | `" +
                                 std::to_string(estimation::FreezeRule{}.debounce) + "` |"));
  EXPECT_TRUE(contains(keys, "| `closing` | predictive | `sub-sample` or `on-sample` | `on-sample` |"));
  EXPECT_TRUE(contains(keys, "| `engage_zone_m` | [low, high] [m], each >= 0 | `[0.003, 0.008]` |"));
}
