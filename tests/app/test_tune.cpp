// `epclutch tune`: the tune file's reading and refusals, the search space's mapping, the
// optimisers against a dense grid on a problem whose optimum the grid finds, determinism over
// threads, constraints (met, and none met naming the constraint), and the holdout fleet.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "epclutch/app/tune.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/campaign.hpp"
#include "epclutch/io/tune.hpp"

using namespace epclutch;
namespace fs = std::filesystem;

namespace {
const std::string kSrc = EPCLUTCH_SOURCE_DIR;

// four clutches of the Chapter 4 PD + PWM baseline, 1 s each, their supply pressure varied
fs::path fleet_dir() {
  const fs::path d = fs::temp_directory_path() / ("epclutch-tune-" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::ofstream(d / "fleet.toml") << "base = \"" << kSrc << "/scenarios/thesis-ch4-pd-pwm.toml\"\nruns = 4\nseed = 3\n[vary]\n"
                                  << "\"plant.supply_pressure_pa\" = { dist = \"uniform\", low = 7e5, high = 9.5e5 }\n"
                                  << "[[compare]]\nname = \"pd\"\nset = [\"simulation.duration_s=1.0\"]\n";
  return d;
}

io::TuneSpec spec(const std::string& body, const std::vector<std::string>& sets = {}) {
  const fs::path d = fleet_dir();
  return io::read_tune_text("campaign = \"fleet.toml\"\n" + body, (d / "tune.toml").string(), sets);
}

//! kp of the PD + PWM baseline, the top-level keys `top` and the tables `tables` (constraints) added
std::string kp(const std::string& top = {}, const std::string& tables = {}) {
  return "objective = \"mean(mean_abs_position_error_m)\"\n" + top + "[parameters]\n" +
         "\"controller.kp\" = { low = 100.0, high = 20000.0, scale = \"log\" }\n" + tables;
}

std::string refused(const std::string& body, const std::vector<std::string>& sets = {}) {
  try {
    (void)spec(body, sets);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "accepted";
}
}  // namespace

TEST(Tune, TheFileIsReadAndBadInputRefusedNamingFileLineAndKey) {
  const auto t = spec("configuration = \"pd\"\nruns = 3\nseed = 7\nholdout_seed = 11\nbudget = 30\nmethod = \"nelder-mead\"\nsense = \"maximize\"\n"
                      "objective = \"p5(steps_meeting_requirement)\"\n[parameters]\n\"controller.kp\" = { low = 100.0, high = 2e4, scale = \"log\" }\n"
                      "\"controller.kd\" = { low = 0, high = 20, integer = true }\n\"controller.derivative_tau_s\" = { choices = [0.002, 0.005] }\n"
                      "[[constraint]]\nexpr = \"p50(valve_openings_per_step) <= 30\"\n",
                      {"budget=12", "controller.deadband_m=3e-4"});
  EXPECT_EQ(t.configuration, "pd");
  EXPECT_EQ(t.runs, 3);
  EXPECT_EQ(t.seed.value(), 7u);
  EXPECT_EQ(t.holdout_seed.value(), 11u);
  EXPECT_EQ(t.budget, 12) << "--set budget";
  EXPECT_TRUE(t.maximize);
  EXPECT_EQ(t.objective.text(), "p5(steps_meeting_requirement)");
  ASSERT_EQ(t.parameters.size(), 3u);
  ASSERT_EQ(t.constraints.size(), 1u);
  EXPECT_EQ(t.constraints[0].text(), "p50(valve_openings_per_step) <= 30");
  EXPECT_EQ(t.overrides, std::vector<std::string>{"controller.deadband_m=3e-4"});
  // the search space: log scale, integers rounded, choices in equal parts
  EXPECT_EQ(t.parameters[0].value_at(0.0), "controller.kp=100");
  EXPECT_EQ(t.parameters[0].value_at(1.0), "controller.kp=20000");
  EXPECT_NEAR(std::stod(t.parameters[0].value_at(0.5).substr(14)), std::sqrt(100.0 * 2e4), 1e-9);
  EXPECT_EQ(t.parameters[1].value_at(0.52), "controller.kd=10");
  EXPECT_EQ(t.parameters[2].value_at(0.49), "controller.derivative_tau_s=0.002");
  EXPECT_EQ(t.parameters[2].value_at(0.51), "controller.derivative_tau_s=0.005");
  EXPECT_EQ(t.constraints[0].violation(31.0), 1.0);
  EXPECT_EQ(t.constraints[0].violation(30.0), 0.0);

  EXPECT_NE(refused(kp("bugdet = 3\n")).find("tune.toml:3:10: bugdet: unknown tune key"), std::string::npos) << refused(kp("bugdet = 3\n"));
  EXPECT_NE(refused("objective = \"mean(floor_ratio)\"\n").find("parameters: required"), std::string::npos);
  EXPECT_NE(refused("objective = \"median(floor_ratio)\"\n[parameters]\n\"controller.kp\" = { low = 1.0, high = 2.0 }\n").find("objective: \"median\": not a statistic"),
            std::string::npos);
  EXPECT_NE(refused("objective = \"mean(floor ratio)\"\n[parameters]\n\"controller.kp\" = { low = 1.0, high = 2.0 }\n").find("the metric must be one runs.csv column"),
            std::string::npos);
  const std::string p = "objective = \"mean(floor_ratio)\"\n[parameters]\n";
  EXPECT_NE(refused(p + "\"controller.kp\" = { low = 2.0, high = 1.0 }\n").find("parameters.controller.kp.high: must be above low = 2"),
            std::string::npos)
      << refused(p + "\"controller.kp\" = { low = 2.0, high = 1.0 }\n");
  EXPECT_NE(refused(p + "\"controller.kp\" = { low = 0.0, high = 1.0, scale = \"log\" }\n").find("a log scale needs low > 0"), std::string::npos);
  EXPECT_NE(refused(p + "\"controller.kp\" = { choices = [1.0], low = 1.0 }\n").find("at least two values"), std::string::npos);
  EXPECT_NE(refused(p + "\"kp\" = { low = 1.0, high = 2.0 }\n").find("parameters.kp: must be a scenario key TABLE.KEY"), std::string::npos);
  EXPECT_NE(refused(p + "\"controller.kp\" = { low = 1.0, high = 2.0 }\n[[constraint]]\nexpr = \"p50(valve_openings_per_step) == 3\"\n").find("constraint.expr"),
            std::string::npos);
  EXPECT_NE(refused(p + "\"controller.kp\" = { low = 1.0, high = 2.0 }\n[[constraint]]\nexpr = \"p50(valve_openings_per_step) <= three\"\n").find("the bound must be a number"),
            std::string::npos);
  EXPECT_NE(refused(kp(), {"budget=2"}).find("--set: budget: \"2\": must be an integer >= 4"), std::string::npos) << refused(kp(), {"budget=2"});
  EXPECT_NE(refused(kp("method = \"simplex\"\n")).find("method"), std::string::npos);
}

// kp of the PD + PWM baseline on four clutches: a dense grid of 50 values and an optimiser with a
// fifth of those evaluations comes within 1 % of the grid's best
namespace {
double grid_best() {
  static const double best = [] {
    const auto grid_spec = spec(kp());
    double b = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 50; ++i) {
      const auto f = app::evaluate_candidate(grid_spec, {grid_spec.parameters[0].value_at(i / 49.0)}, false, 2);
      b = std::min(b, f.feasible ? f.objective : b);
    }
    return b;
  }();
  return best;
}

void within_one_percent_of_the_grid(const char* method) {
  const auto t = spec(kp(std::string("budget = 10\nmethod = \"") + method + "\"\n"));
  const auto r = app::tune(t, {2, {}});
  ASSERT_GE(r.best, 0);
  EXPECT_LE(static_cast<long>(r.history.size()), 10);
  EXPECT_LE(r.best_tuning.objective, 1.01 * grid_best()) << "grid best " << grid_best();
  EXPECT_LT(r.best_tuning.objective, r.default_tuning.objective);
  EXPECT_LT(r.best_holdout.objective, r.default_holdout.objective) << "the tuned kp is better on the fleet it never saw too";
  EXPECT_NE(r.best_scenario.find("kp = "), std::string::npos);
}

void same_history_with_one_and_two_threads(const char* method) {
  const std::string m = std::string("budget = 10\nmethod = \"") + method + "\"\n";
  const auto t = spec(kp(m));
  const auto one = app::tune(t, {1, {}});
  const auto two = app::tune(t, {2, {}});
  EXPECT_EQ(app::tune_history_csv(t, one), app::tune_history_csv(t, two));
  EXPECT_EQ(one.best, two.best);
}
}  // namespace

TEST(Tune, CmaesComesWithinOnePercentOfADenseGridWithAFifthOfItsEvaluations) {
  if (!app::tune_method_available("cmaes")) GTEST_SKIP() << "this build has no pagmo (libpagmo-dev; the sanitizer build leaves it out)";
  within_one_percent_of_the_grid("cmaes");
}

TEST(Tune, NelderMeadComesWithinOnePercentOfADenseGridWithAFifthOfItsEvaluations) {
  if (!app::tune_method_available("nelder-mead")) GTEST_SKIP() << "this build has no NLopt (libnlopt-cxx-dev)";
  within_one_percent_of_the_grid("nelder-mead");
}

TEST(Tune, TheSameSeedGivesTheSameHistoryWithOneAndTwoThreads) {
  int methods = 0;
  for (const char* method : {"cmaes", "nelder-mead"}) {
    if (!app::tune_method_available(method)) continue;
    SCOPED_TRACE(method);
    same_history_with_one_and_two_threads(method);
    ++methods;
  }
  if (methods == 0) GTEST_SKIP() << "this build has neither pagmo nor NLopt (libpagmo-dev, libnlopt-cxx-dev)";
  if (app::tune_method_available("cmaes")) {
    const auto t = spec(kp("budget = 10\n"));
    const auto other = app::tune(spec(kp("budget = 10\noptimizer_seed = 2\n")), {2, {}});
    EXPECT_NE(app::tune_history_csv(t, app::tune(t, {2, {}})), app::tune_history_csv(t, other)) << "another optimiser seed, other candidates";
  }
}

TEST(Tune, ConstraintsAreMetOrTheOneNoCandidateMetIsNamed) {
  if (!app::tune_method_available("nelder-mead")) GTEST_SKIP() << "this build has no NLopt (libnlopt-cxx-dev)";
  const std::string nm = "budget = 12\nmethod = \"nelder-mead\"\n";
  const std::string open = "[[constraint]]\nexpr = \"p50(valve_openings_per_step) <= ";
  // a bound that excludes the unconstrained optimum: the best is the smallest error at or above it
  const auto loose = app::tune(spec(kp(nm, open + "1e9\"\n")), {2, {}});
  ASSERT_GE(loose.best, 0);
  const double bound = 1.04 * loose.best_tuning.objective;
  const auto r = app::tune(spec(kp(nm, "[[constraint]]\nexpr = \"mean(mean_abs_position_error_m) >= " + std::to_string(bound) + "\"\n")), {2, {}});
  ASSERT_GE(r.best, 0);
  EXPECT_GE(r.best_tuning.objective, bound);
  EXPECT_GT(r.best_tuning.objective, loose.best_tuning.objective) << "the constraint binds";
  long feasible = 0, infeasible = 0;
  for (const auto& h : r.history) {
    if (h.figures.feasible) {
      ++feasible;
      EXPECT_GE(h.figures.objective, r.best_tuning.objective);
      EXPECT_GE(h.figures.constraints.at(0), bound);
    } else {
      ++infeasible;
      EXPECT_LT(h.figures.constraints.at(0), bound);
    }
  }
  EXPECT_GT(infeasible, 0) << "candidates below the bound were tried and refused";
  const auto none = app::tune(spec(kp("budget = 6\nmethod = \"nelder-mead\"\n", open + "-1\"\n")), {2, {}});
  EXPECT_EQ(none.best, -1);
  EXPECT_NE(none.infeasible.find("no candidate met p50(valve_openings_per_step) <= -1"), std::string::npos) << none.infeasible;
  EXPECT_NE(app::tune_summary_json(spec(kp()), none).find("\"infeasible\""), std::string::npos);
  // a metric the runs do not have: refused naming the key
  try {
    (void)app::tune(spec("objective = \"mean(floor_ratoi)\"\nbudget = 4\nmethod = \"nelder-mead\"\n[parameters]\n\"controller.kp\" = { low = 100.0, high = 2e4 }\n"),
                    {1, {}});
    ADD_FAILURE() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("objective: \"floor_ratoi\" is not a metric of these runs"), std::string::npos) << e.what();
  }
}

// The project's tune files read, their campaign and configuration exist.
TEST(Tune, TheProjectsTuneFilesRead) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kSrc + "/scenarios/tuning")) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    const auto t = io::read_tune(entry.path());
    const auto c = io::read_campaign(t.campaign);
    EXPECT_TRUE(std::any_of(c.configurations.begin(), c.configurations.end(), [&](const auto& k) { return k.name == t.configuration; }));
    ++files;
  }
  EXPECT_GE(files, 1);
}
