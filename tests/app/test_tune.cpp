// SPDX-License-Identifier: Apache-2.0
// `epclutch tune`: the tune file's reading and refusals, the search space's mapping, the
// optimisers against a dense grid on a problem whose optimum the grid finds, determinism over
// threads, constraints (met, and none met naming the constraint), and the holdout fleet.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "epclutch/app/campaign.hpp"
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

app::TuneOptions opts(int jobs) {
  app::TuneOptions o;
  o.jobs = jobs;
  return o;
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
  EXPECT_TRUE(t.objectives.at(0).maximize);
  EXPECT_EQ(t.objectives.at(0).stat.text(), "p5(steps_meeting_requirement)");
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
  // several objectives: a Pareto front, by NSGA-II only; a sense each or one for all
  const std::string two = "objective = [\"mean(mean_abs_position_error_m)\", \"mean(valve_openings_per_s)\"]\n";
  const std::string kp_only = "[parameters]\n\"controller.kp\" = { low = 100.0, high = 2e4 }\n";
  const auto several = spec(two + "sense = [\"minimize\", \"minimize\"]\n" + kp_only);
  ASSERT_EQ(several.objectives.size(), 2u);
  EXPECT_EQ(several.method, "nsga2") << "the default for several objectives";
  EXPECT_EQ(several.objectives[1].stat.text(), "mean(valve_openings_per_s)");
  EXPECT_NE(refused(two + "method = \"cmaes\"\n" + kp_only).find("tune.toml:3:10: method: \"cmaes\" optimises one objective"), std::string::npos)
      << refused(two + "method = \"cmaes\"\n" + kp_only);
  EXPECT_NE(refused(kp("method = \"nsga2\"\n")).find("method: \"nsga2\" needs two or more objectives"), std::string::npos);
  EXPECT_NE(refused(two + "sense = [\"minimize\"]\n" + kp_only).find("sense: one sense per objective: 2 objectives, 1 senses"), std::string::npos);
  EXPECT_NE(refused("objective = [\"mean(floor_ratio)\", \"mean(floor_ratio)\"]\n" + kp_only).find("is given twice"), std::string::npos);
  EXPECT_NE(refused("objective = []\n" + kp_only).find("objective: a list of one to four"), std::string::npos);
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
      b = std::min(b, f.feasible ? f.objective() : b);
    }
    return b;
  }();
  return best;
}

void within_one_percent_of_the_grid(const char* method) {
  const auto t = spec(kp(std::string("budget = 10\nmethod = \"") + method + "\"\n"));
  const auto r = app::tune(t, opts(2));
  ASSERT_GE(r.best, 0);
  EXPECT_LE(static_cast<long>(r.history.size()), 10);
  EXPECT_LE(r.best_tuning.objective(), 1.01 * grid_best()) << "grid best " << grid_best();
  EXPECT_LT(r.best_tuning.objective(), r.default_tuning.objective());
  EXPECT_LT(r.best_holdout.objective(), r.default_holdout.objective()) << "the tuned kp is better on the fleet it never saw too";
  EXPECT_NE(r.best_scenario.find("kp = "), std::string::npos);
}

void same_history_with_one_and_two_threads(const char* method) {
  const std::string m = std::string("budget = 10\nmethod = \"") + method + "\"\n";
  const auto t = spec(kp(m));
  const auto one = app::tune(t, opts(1));
  const auto two = app::tune(t, opts(2));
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
    const auto other = app::tune(spec(kp("budget = 10\noptimizer_seed = 2\n")), opts(2));
    EXPECT_NE(app::tune_history_csv(t, app::tune(t, opts(2))), app::tune_history_csv(t, other)) << "another optimiser seed, other candidates";
  }
}

TEST(Tune, ConstraintsAreMetOrTheOneNoCandidateMetIsNamed) {
  if (!app::tune_method_available("nelder-mead")) GTEST_SKIP() << "this build has no NLopt (libnlopt-cxx-dev)";
  const std::string nm = "budget = 12\nmethod = \"nelder-mead\"\n";
  const std::string open = "[[constraint]]\nexpr = \"p50(valve_openings_per_step) <= ";
  // a bound that excludes the unconstrained optimum: the best is the smallest error at or above it
  const auto loose = app::tune(spec(kp(nm, open + "1e9\"\n")), opts(2));
  ASSERT_GE(loose.best, 0);
  const double bound = 1.04 * loose.best_tuning.objective();
  const auto r = app::tune(spec(kp(nm, "[[constraint]]\nexpr = \"mean(mean_abs_position_error_m) >= " + std::to_string(bound) + "\"\n")), opts(2));
  ASSERT_GE(r.best, 0);
  EXPECT_GE(r.best_tuning.objective(), bound);
  EXPECT_GT(r.best_tuning.objective(), loose.best_tuning.objective()) << "the constraint binds";
  long feasible = 0, infeasible = 0;
  for (const auto& h : r.history) {
    if (h.figures.feasible) {
      ++feasible;
      EXPECT_GE(h.figures.objective(), r.best_tuning.objective());
      EXPECT_GE(h.figures.constraints.at(0), bound);
    } else {
      ++infeasible;
      EXPECT_LT(h.figures.constraints.at(0), bound);
    }
  }
  EXPECT_GT(infeasible, 0) << "candidates below the bound were tried and refused";
  const auto none = app::tune(spec(kp("budget = 6\nmethod = \"nelder-mead\"\n", open + "-1\"\n")), opts(2));
  EXPECT_EQ(none.best, -1);
  EXPECT_NE(none.infeasible.find("no candidate met p50(valve_openings_per_step) <= -1"), std::string::npos) << none.infeasible;
  EXPECT_NE(app::tune_summary_json(spec(kp()), none).find("\"infeasible\""), std::string::npos);
  // a metric the runs do not have: refused naming the key
  try {
    (void)app::tune(spec("objective = \"mean(floor_ratoi)\"\nbudget = 4\nmethod = \"nelder-mead\"\n[parameters]\n\"controller.kp\" = { low = 100.0, high = 2e4 }\n"),
                    opts(1));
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

// NSGA-II on two objectives that pull apart (kp: a smaller error, more valve openings): the
// front is the feasible candidates no other dominates, best is its first, and each point on
// the front was run on the holdout fleet.
TEST(Tune, SeveralObjectivesGiveTheParetoFrontOfTheCandidates) {
  if (!app::tune_method_available("nsga2")) GTEST_SKIP() << "this build has no pagmo (libpagmo-dev; the sanitizer build leaves it out)";
  const auto t = spec("objective = [\"mean(mean_abs_position_error_m)\", \"mean(valve_openings_per_s)\"]\nbudget = 24\n[parameters]\n"
                      "\"controller.kp\" = { low = 100.0, high = 20000.0, scale = \"log\" }\n");
  const auto r = app::tune(t, opts(2));
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(static_cast<long>(r.history.size()), 24);
  ASSERT_GE(r.pareto.size(), 2u) << "error and openings pull apart";
  ASSERT_EQ(r.best, r.pareto.front());
  for (std::size_t k = 0; k < r.pareto.size(); ++k) {
    const auto& p = r.history[static_cast<std::size_t>(r.pareto[k])].figures;
    EXPECT_TRUE(p.feasible);
    for (const auto& h : r.history) {
      const bool dominates = h.figures.feasible && h.figures.objectives[0] <= p.objectives[0] && h.figures.objectives[1] <= p.objectives[1] &&
                             (h.figures.objectives[0] < p.objectives[0] || h.figures.objectives[1] < p.objectives[1]);
      EXPECT_FALSE(dominates) << "candidate " << h.index << " dominates Pareto point " << r.pareto[k];
    }
    if (k > 0) {
      EXPECT_GE(p.objectives[0], r.history[static_cast<std::size_t>(r.pareto[k - 1])].figures.objectives[0]) << "by the first objective";
      EXPECT_LT(p.objectives[1], r.history[static_cast<std::size_t>(r.pareto[k - 1])].figures.objectives[1]) << "the second falls along it";
    }
    ASSERT_EQ(r.pareto_holdout.size(), r.pareto.size());
    EXPECT_EQ(r.pareto_holdout[k].runs, 4) << "each point on the holdout fleet";
  }
  const std::string csv = app::tune_pareto_csv(t, r);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(r.pareto.size()) + 1);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "evaluation,controller.kp,mean(mean_abs_position_error_m),mean(valve_openings_per_s),holdout mean(mean_abs_position_error_m),"
            "holdout mean(valve_openings_per_s),holdout_feasible");
  EXPECT_NE(app::tune_summary_json(t, r).find("\"pareto\": ["), std::string::npos);
}

// A tuning stopped after some candidates keeps its history; resumed from it, the optimiser
// (seeded as before) proposes the same candidates, those done are not run again, and the history
// is the uninterrupted one's.
TEST(Tune, AStoppedTuningResumesToTheUninterruptedHistory) {
  int methods = 0;
  for (const char* method : {"cmaes", "nelder-mead"}) {
    if (!app::tune_method_available(method)) continue;
    SCOPED_TRACE(method);
    ++methods;
    const auto t = spec(kp(std::string("budget = 12\nmethod = \"") + method + "\"\n"));
    const auto whole = app::tune(t, opts(2));
    std::atomic<int> stop{0};
    auto o = opts(2);
    o.stop = &stop;
    o.progress = [&](long done, long, double) {
      if (done == 5) stop = 2;
    };
    const auto part = app::tune(t, o);
    EXPECT_FALSE(part.complete);
    ASSERT_EQ(part.history.size(), 5u);
    EXPECT_NE(app::tune_summary_json(t, part).find("\"complete\": false"), std::string::npos);
    const std::string partial = app::tune_history_csv(t, part);
    auto r = opts(2);
    r.resumed = app::parse_tune_history(t, partial, "history.csv");
    ASSERT_EQ(r.resumed.size(), 5u);
    long fleets = 0;
    r.run_fleet = [&](std::shared_ptr<const app::CampaignRunner> runner) {
      ++fleets;
      app::CampaignRunOptions ro;
      return app::run_campaign(*runner, {}, ro);
    };
    const auto resumed = app::tune(t, r);
    EXPECT_TRUE(resumed.complete);
    EXPECT_EQ(app::tune_history_csv(t, resumed), app::tune_history_csv(t, whole));
    long fresh = 0;
    for (std::size_t i = 5; i < whole.history.size(); ++i) fresh += whole.history[i].cached ? 0 : 1;
    const long after = 2 + (resumed.best >= 0 ? 1 : 0);  // the default on both fleets, the best on the holdout
    EXPECT_EQ(fleets, fresh + after) << "the five done are not run again";
    // another tuning's history is refused
    auto other_text = kp(std::string("budget = 12\nmethod = \"") + method + "\"\n");
    other_text.replace(other_text.find("low = 100.0"), 11, "low = 150.0");
    const auto other = spec(other_text);
    auto wrong = opts(1);
    wrong.resumed = r.resumed;
    EXPECT_NE(t.fingerprint(), other.fingerprint());
    EXPECT_THROW((void)app::tune(other, wrong), io::InputError);
  }
  if (methods == 0) GTEST_SKIP() << "this build has neither pagmo nor NLopt (libpagmo-dev, libnlopt-cxx-dev)";
  // a history that is not this tuning's, or is damaged, is refused naming the file and line
  const auto k = spec(kp());
  const std::string header = "evaluation,controller.kp,mean(mean_abs_position_error_m),failed_runs,feasible,cached\n";
  auto refusal = [&](const std::string& text) {
    try {
      (void)app::parse_tune_history(k, text, "h.csv");
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal("evaluation,x\n").find("h.csv:1: is not the history of this tune file"), std::string::npos) << refusal("evaluation,x\n");
  EXPECT_NE(refusal(header + "0,100,0.002,0,1\n").find("h.csv:2: has 5 cells"), std::string::npos) << refusal(header + "0,100,0.002,0,1\n");
  EXPECT_NE(refusal(header + "0,100,abc,0,1,0\n").find("h.csv:2: \"abc\" is not a number"), std::string::npos);
  EXPECT_NE(refusal(header + "1,100,0.002,0,1,0\n").find("h.csv:2: evaluation: the evaluations must run 0, 1"), std::string::npos);
  const auto ok = app::parse_tune_history(k, header + "0,100,0.002,0,1,0\n1,200,,1,0,1\n", "h.csv");
  ASSERT_EQ(ok.size(), 2u);
  EXPECT_EQ(ok[0].sets, std::vector<std::string>{"controller.kp=100"});
  EXPECT_TRUE(ok[0].figures.feasible);
  EXPECT_TRUE(std::isnan(ok[1].figures.objective()));
  EXPECT_TRUE(ok[1].cached);
}

// Fleets run elsewhere (an executor's rows come in any order) give the history of the threads here.
TEST(Tune, AFleetRunElsewhereGivesTheSameHistory) {
  const char* method = app::tune_method_available("cmaes") ? "cmaes" : app::tune_method_available("nelder-mead") ? "nelder-mead" : nullptr;
  if (method == nullptr) GTEST_SKIP() << "this build has neither pagmo nor NLopt (libpagmo-dev, libnlopt-cxx-dev)";
  const auto t = spec(kp(std::string("budget = 8\nmethod = \"") + method + "\"\n"));
  const auto here = app::tune(t, opts(2));
  auto o = opts(1);
  o.run_fleet = [](std::shared_ptr<const app::CampaignRunner> runner) {
    // the campaign as a copy rebuilt elsewhere would be: its own configuration and sets
    EXPECT_EQ(runner->campaign().tuned_configuration, "pd");
    EXPECT_EQ(runner->campaign().configurations.size(), 1u);
    std::vector<io::CampaignRow> rows;
    for (long k = runner->tasks(); k-- > 0;) rows.push_back(runner->run(k));  // the last first
    return rows;
  };
  const auto there = app::tune(t, o);
  EXPECT_EQ(app::tune_history_csv(t, there), app::tune_history_csv(t, here));
  EXPECT_EQ(app::tune_summary_json(t, there).substr(0, 400), app::tune_summary_json(t, here).substr(0, 400));
}
