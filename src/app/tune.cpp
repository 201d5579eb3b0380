// SPDX-License-Identifier: Apache-2.0
// `epclutch tune` (app/tune.hpp): candidates run on a fleet, judged by the objective and the
// constraints, moved by pagmo's CMA-ES or NLopt's Nelder-Mead.
#include "epclutch/app/tune.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#ifdef EPCLUTCH_HAVE_PAGMO
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#endif
#ifdef EPCLUTCH_HAVE_NLOPT
#include <nlopt.hpp>
#endif

#include "epclutch/app/campaign.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::app {

using io::InputError;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

//! The statistic over a fleet's rows: NaN where no finished run has the metric.
double statistic(const io::FleetStatistic& s, const std::vector<CampaignRow>& rows) {
  std::vector<double> v;
  long all = 0, at_least_one = 0;
  for (const auto& r : rows) {
    ++all;
    if (r.status != "ok") continue;
    const double* x = r.metric(s.metric);
    if (x == nullptr || !std::isfinite(*x)) continue;
    v.push_back(*x);
    at_least_one += (*x >= 1.0 && !lost_track(r)) ? 1 : 0;
  }
  if (s.stat == "share") return all > 0 && !v.empty() ? static_cast<double>(at_least_one) / static_cast<double>(all) : std::nan("");
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  if (s.stat == "mean") {
    double sum = 0.0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  }
  if (s.stat == "min") return v.front();
  if (s.stat == "max") return v.back();
  return percentile(v, s.stat == "p5" ? 0.05 : s.stat == "p50" ? 0.5 : 0.95);
}

//! A signal stopped the tuning: no new candidate.
struct Stopped {};

//! Which constraint no candidate met (or the failures).
std::string why_infeasible(const io::TuneSpec& spec, const std::vector<TuneEvaluation>& history) {
  std::vector<long> met(spec.constraints.size(), 0);
  long without_failure = 0;
  for (const auto& h : history) {
    without_failure += h.figures.failed == 0 ? 1 : 0;
    for (std::size_t i = 0; i < spec.constraints.size(); ++i) met[i] += spec.constraints[i].violation(h.figures.constraints[i]) == 0.0 ? 1 : 0;
  }
  std::string why;
  for (std::size_t i = 0; i < spec.constraints.size(); ++i) {
    if (met[i] == 0) why += (why.empty() ? "" : "; ") + ("no candidate met " + spec.constraints[i].text());
  }
  if (!history.empty() && without_failure == 0) why += (why.empty() ? "" : "; ") + std::string("every candidate had a failed run");
  if (history.empty()) return "no candidate was evaluated";
  return why.empty() ? "no candidate met every constraint at once" : why;
}

class Evaluator {
 public:
  Evaluator(const io::TuneSpec& spec, const TuneOptions& o) : spec_(spec), o_(o) {
    // the campaign as the tune file names it, read once: its runs and seed, unless the tune file sets them
    campaign_ = io::read_campaign(spec.campaign);
    const io::Campaign& c = campaign_;
    runs_ = spec.runs > 0 ? spec.runs : c.runs;
    seed_ = spec.seed.value_or(c.seed);
    holdout_ = spec.holdout_seed.value_or(seed_ + 1);
    configuration_ = spec.configuration.empty() ? c.configurations.front().name : spec.configuration;
    if (std::none_of(c.configurations.begin(), c.configurations.end(), [&](const auto& k) { return k.name == configuration_; })) {
      std::string names;
      for (const auto& k : c.configurations) names += (names.empty() ? "\"" : ", \"") + k.name + "\"";
      throw InputError(spec.file, 0, 0, "configuration", "\"" + configuration_ + "\" is not a configuration of " + spec.campaign.string() + "; one of " + names);
    }
  }

  //! The fleet run of the tuned configuration with `sets` on the fleet of `seed`.
  FleetFigures run(const std::vector<std::string>& sets, std::uint64_t seed) {
    const auto t0 = Clock::now();
    auto all = spec_.overrides;  // the tune file's --set, then the candidate's
    all.insert(all.end(), sets.begin(), sets.end());
    io::Campaign c;
    try {
      c = tuned_campaign(campaign_, configuration_, all, runs_, seed);
    } catch (const InputError& e) {
      // a value of a parameter the configuration refuses: the tune file's key
      for (const auto& p : spec_.parameters) {
        if (e.file() == "--set" && e.key() == p.key) throw InputError(spec_.file, p.line, 0, "parameters." + p.key, e.message());
      }
      throw;
    }
    const auto runner = std::make_shared<const CampaignRunner>(std::move(c), false);
    std::vector<CampaignRow> rows;
    if (o_.run_fleet) {
      rows = o_.run_fleet(runner);
    } else {
      CampaignRunOptions ro;
      ro.jobs = o_.jobs;
      ro.batch = o_.batch;
      ro.stop = o_.stop;
      rows = run_campaign(*runner, {}, ro);
    }
    if (o_.stop != nullptr && o_.stop->load() != 0) throw Stopped{};
    // in run order whoever ran them: the statistics sum in one order
    std::sort(rows.begin(), rows.end(), [](const CampaignRow& a, const CampaignRow& b) { return a.run < b.run; });
    FleetFigures f;
    f.runs = static_cast<long>(rows.size());
    for (const auto& r : rows) f.failed += r.status != "ok" ? 1 : 0;
    for (const auto& ob : spec_.objectives) {
      check_metric(ob.stat, "objective", ob.line, rows);
      f.objectives.push_back(statistic(ob.stat, rows));
    }
    for (const auto& con : spec_.constraints) {
      check_metric(con.lhs, "constraint.expr", con.line, rows);
      f.constraints.push_back(statistic(con.lhs, rows));
    }
    judge(spec_, f);
    evaluation_time_ += seconds_since(t0);
    return f;
  }

  //! The candidate at u (the search space's unit cube), recorded; its values for the optimiser
  //! to minimise: the objectives (negated to maximise) where feasible, else above every feasible
  //! value by its violation.
  std::vector<double> candidate(const std::vector<double>& u) {
    if (o_.stop != nullptr && o_.stop->load() != 0) throw Stopped{};
    TuneEvaluation e;
    e.index = static_cast<long>(history_.size());
    for (std::size_t i = 0; i < spec_.parameters.size(); ++i) e.sets.push_back(spec_.parameters[i].value_at(u[i]));
    if (static_cast<std::size_t>(e.index) < o_.resumed.size()) {
      // a resumed tuning: the optimiser, seeded as before, proposes what it proposed then
      const auto& was = o_.resumed[static_cast<std::size_t>(e.index)];
      if (was.sets != e.sets) {
        throw InputError("--resume", 0, 0, "history.csv",
                         fmt::format("candidate {} differs from the one in the stopped tuning's history: not this tuning (or another build's optimiser)", e.index));
      }
      e.figures = was.figures;
      e.figures.runs = runs_;
      judge(spec_, e.figures);
      e.cached = was.cached;
      seen_.emplace(e.sets, e.index);
    } else if (const auto it = seen_.find(e.sets); it != seen_.end()) {
      e.figures = history_[static_cast<std::size_t>(it->second)].figures;
      e.cached = true;
    } else {
      e.figures = run(e.sets, seed_);
      seen_.emplace(e.sets, e.index);
    }
    history_.push_back(e);
    const auto f = score(e.figures);
    if (e.figures.feasible && (best_ < 0 || f.front() < best_score_)) {
      best_ = e.index;
      best_score_ = f.front();
    }
    if (o_.progress) o_.progress(static_cast<long>(history_.size()), spec_.budget, best_ >= 0 ? history_[static_cast<std::size_t>(best_)].figures.objective() : std::nan(""));
    return f;
  }

  std::vector<double> score(const FleetFigures& f) const {
    std::vector<double> out;
    for (std::size_t i = 0; i < spec_.objectives.size(); ++i) {
      out.push_back(f.feasible ? (spec_.objectives[i].maximize ? -f.objectives[i] : f.objectives[i]) : 1e12 * (1.0 + f.violation));
    }
    return out;
  }

  const io::TuneSpec& spec_;
  TuneOptions o_;
  io::Campaign campaign_;
  long runs_ = 0;
  std::uint64_t seed_ = 0, holdout_ = 0;
  std::string configuration_;
  std::vector<TuneEvaluation> history_;
  std::map<std::vector<std::string>, long> seen_;
  long best_ = -1;
  double best_score_ = 0.0;
  double evaluation_time_ = 0.0;

 private:
  //! A metric no finished run has, where some run finished: a name the runs do not write.
  void check_metric(const io::FleetStatistic& s, const char* key, long line, const std::vector<CampaignRow>& rows) const {
    const CampaignRow* ok = nullptr;
    for (const auto& r : rows) {
      if (r.status == "ok") ok = &r;
      if (r.status == "ok" && r.metric(s.metric) != nullptr) return;
    }
    if (ok == nullptr) return;
    std::string names;
    for (const auto& [k, v] : ok->metrics) names += (names.empty() ? "" : ", ") + k;
    throw InputError(spec_.file, line, 0, key, "\"" + s.metric + "\" is not a metric of these runs; they have " + names);
  }
};

#ifdef EPCLUTCH_HAVE_PAGMO
//! The candidates' problem for pagmo: minimise the evaluator's scores over the unit cube.
struct PagmoProblem {
  Evaluator* e = nullptr;
  std::size_t dim = 1, objectives = 1;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return e->candidate(x); }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(dim, 0.0), pagmo::vector_double(dim, 1.0)};
  }
  pagmo::vector_double::size_type get_nobj() const { return objectives; }
};
void run_cmaes(Evaluator& e, const io::TuneSpec& spec) {
  const std::size_t d = spec.parameters.size();
  // the population of CMA-ES's default (4 + 3 ln d, at least 5); its generations fill the budget
  const auto lambda = std::max<long>(5, 4 + static_cast<long>(std::floor(3.0 * std::log(static_cast<double>(d)))));
  const long pop = std::min(lambda, spec.budget);
  const long generations = std::max(0L, (spec.budget - pop) / pop);
  pagmo::problem prob{PagmoProblem{&e, d, 1}};
  pagmo::population population{prob, static_cast<pagmo::population::size_type>(pop), static_cast<unsigned>(spec.optimizer_seed)};
  if (generations == 0) return;
  pagmo::algorithm algo{pagmo::cmaes(static_cast<unsigned>(generations), -1, -1, -1, -1, 0.3, 0.0, 0.0, false, true,
                                     static_cast<unsigned>(spec.optimizer_seed))};
  population = algo.evolve(population);
}
void run_nsga2(Evaluator& e, const io::TuneSpec& spec) {
  // a population of a tenth of the budget, a multiple of 4 from 8 to 48 (pagmo's NSGA-II needs a
  // multiple of 4); its generations fill the budget
  const long pop = std::clamp(4 * ((spec.budget / 10 + 3) / 4), 8L, 48L);
  const long generations = std::max(0L, (spec.budget - pop) / pop);
  pagmo::problem prob{PagmoProblem{&e, spec.parameters.size(), spec.objectives.size()}};
  pagmo::population population{prob, static_cast<pagmo::population::size_type>(std::min(pop, spec.budget)), static_cast<unsigned>(spec.optimizer_seed)};
  if (generations == 0 || pop > spec.budget) return;
  pagmo::algorithm algo{pagmo::nsga2(static_cast<unsigned>(generations), 0.95, 10.0, 1.0 / static_cast<double>(spec.parameters.size()), 50.0,
                                     static_cast<unsigned>(spec.optimizer_seed))};
  population = algo.evolve(population);
}
#endif

#ifdef EPCLUTCH_HAVE_NLOPT
void run_nelder_mead(Evaluator& e, const io::TuneSpec& spec) {
  const auto d = static_cast<unsigned>(spec.parameters.size());
  nlopt::opt opt(nlopt::LN_NELDERMEAD, d);
  opt.set_lower_bounds(std::vector<double>(d, 0.0));
  opt.set_upper_bounds(std::vector<double>(d, 1.0));
  opt.set_maxeval(static_cast<int>(spec.budget));
  opt.set_initial_step(std::vector<double>(d, 0.25));
  // NLopt swallows what its objective throws: kept here, the run forced to stop, then rethrown
  struct Data {
    Evaluator* e;
    std::exception_ptr error;
  } data{&e, nullptr};
  opt.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* p) {
        auto* state = static_cast<Data*>(p);
        try {
          return state->e->candidate(x).front();
        } catch (...) {
          state->error = std::current_exception();
          throw nlopt::forced_stop();
        }
      },
      &data);
  std::vector<double> x(d, 0.5);
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const nlopt::forced_stop&) {
    // the objective threw: below
  } catch (const nlopt::roundoff_limited&) {
    // the simplex collapsed: what was evaluated stands
  } catch (const std::runtime_error& error) {
    // NLopt's own "nlopt failure" (a degenerate simplex): what was evaluated stands
    if (std::string(error.what()) != "nlopt failure") throw;
  }
  if (data.error) std::rethrow_exception(data.error);
}
#endif

//! The feasible evaluations no other feasible one dominates (every objective at least as good,
//! one better), each once (a cached repeat left out), by the first objective.
std::vector<long> pareto_front(const io::TuneSpec& spec, const std::vector<TuneEvaluation>& h) {
  auto value = [&](const TuneEvaluation& e, std::size_t i) { return spec.objectives[i].maximize ? -e.figures.objectives[i] : e.figures.objectives[i]; };
  auto dominates = [&](const TuneEvaluation& a, const TuneEvaluation& b) {
    bool better = false;
    for (std::size_t i = 0; i < spec.objectives.size(); ++i) {
      if (value(a, i) > value(b, i)) return false;
      better = better || value(a, i) < value(b, i);
    }
    return better;
  };
  std::vector<long> front;
  for (const auto& a : h) {
    if (!a.figures.feasible || a.cached) continue;
    bool dominated = false;
    bool repeat = false;
    for (const auto& b : h) {
      if (!b.figures.feasible || b.cached || &a == &b) continue;
      dominated = dominated || dominates(b, a);
      repeat = repeat || (b.index < a.index && !dominates(a, b) && !dominates(b, a) && b.figures.objectives == a.figures.objectives);
    }
    if (!dominated && !repeat) front.push_back(a.index);
  }
  std::stable_sort(front.begin(), front.end(), [&](long a, long b) { return value(h[static_cast<std::size_t>(a)], 0) < value(h[static_cast<std::size_t>(b)], 0); });
  return front;
}

}  // namespace

void judge(const io::TuneSpec& spec, FleetFigures& f) {
  f.feasible = f.failed == 0 && std::all_of(f.objectives.begin(), f.objectives.end(), [](double v) { return std::isfinite(v); });
  f.violation = 0.0;
  for (std::size_t i = 0; i < spec.constraints.size() && i < f.constraints.size(); ++i) {
    const auto& con = spec.constraints[i];
    const double viol = con.violation(f.constraints[i]);
    if (viol > 0.0) {
      f.feasible = false;
      f.violation += std::isfinite(viol) ? viol / std::max(std::abs(con.bound), 1e-12) : 1e6;
    }
  }
  if (f.failed > 0) f.violation += static_cast<double>(f.failed) / static_cast<double>(std::max(f.runs, 1L));
}

io::Campaign tuned_campaign(io::Campaign c, const std::string& configuration, const std::vector<std::string>& sets, long runs, std::uint64_t seed) {
  c.runs = runs;
  c.seed = seed;
  for (std::size_t k = c.configurations.size(); k-- > 0;) {
    if (c.configurations[k].name == configuration) continue;
    c.configurations.erase(c.configurations.begin() + static_cast<long>(k));
    c.templates.erase(c.templates.begin() + static_cast<long>(k));
  }
  if (c.configurations.empty()) throw InputError(c.file, 0, 0, "configuration", "\"" + configuration + "\" is not a configuration of it");
  auto& conf = c.configurations.front();
  conf.sets.insert(conf.sets.end(), sets.begin(), sets.end());
  c.templates.front() = io::ScenarioTemplate(conf.base_text, conf.base.string(), conf.sets);
  (void)c.templates.front().read();
  c.tuned_configuration = configuration;
  c.tuned_sets = sets;
  return c;
}

bool tune_method_available(const std::string& method) noexcept {
#ifdef EPCLUTCH_HAVE_PAGMO
  if (method == "cmaes" || method == "nsga2") return true;
#endif
#ifdef EPCLUTCH_HAVE_NLOPT
  if (method == "nelder-mead") return true;
#endif
  (void)method;
  return false;
}

FleetFigures evaluate_candidate(const io::TuneSpec& spec, const std::vector<std::string>& sets, bool holdout, int jobs) {
  TuneOptions o;
  o.jobs = jobs;
  Evaluator e(spec, o);
  return e.run(sets, holdout ? e.holdout_ : e.seed_);
}

TuneResult tune(const io::TuneSpec& spec, const TuneOptions& o) {
  if (!tune_method_available(spec.method)) {
    throw InputError(spec.file, 0, 0, "method",
                     "\"" + spec.method + "\" needs " + (spec.method != "nelder-mead" ? "pagmo (libpagmo-dev)" : "NLopt (libnlopt-cxx-dev)") +
                         ", which this build of epclutch lacks; bash tools/setup-debian.sh installs it");
  }
  const auto t0 = Clock::now();
  Evaluator e(spec, o);
  TuneResult r;
  r.configuration = e.configuration_;
  r.seed = e.seed_;
  r.holdout_seed = e.holdout_;
  r.runs = e.runs_;
  try {
#ifdef EPCLUTCH_HAVE_PAGMO
    if (spec.method == "cmaes") run_cmaes(e, spec);
    if (spec.method == "nsga2") run_nsga2(e, spec);
#endif
#ifdef EPCLUTCH_HAVE_NLOPT
    if (spec.method == "nelder-mead") run_nelder_mead(e, spec);
#endif
  } catch (const Stopped&) {
    r.complete = false;
  }
  r.history = e.history_;
  r.best = e.best_;
  if (spec.objectives.size() > 1) {
    r.pareto = pareto_front(spec, r.history);
    r.best = r.pareto.empty() ? -1 : r.pareto.front();
  }
  if (!r.complete) {
    // stopped: the history as it is; the fleets after it are for a tuning that finished
    if (r.best >= 0) r.best_tuning = r.history[static_cast<std::size_t>(r.best)].figures;
    r.evaluation_time = e.evaluation_time_;
    r.wall_time = seconds_since(t0);
    return r;
  }
  try {
    r.default_tuning = e.run({}, e.seed_);
    r.default_holdout = e.run({}, e.holdout_);
    if (r.best >= 0) {
      const auto& best = r.history[static_cast<std::size_t>(r.best)];
      r.best_tuning = best.figures;
      r.best_holdout = e.run(best.sets, e.holdout_);
      // the Pareto points on the holdout fleet: at most kParetoHoldout, evenly along the front
      r.pareto_holdout.resize(r.pareto.size());
      const std::size_t n = r.pareto.size(), m = std::min(n, kParetoHoldout);
      for (std::size_t k = 0; k < m; ++k) {
        const std::size_t i = m == 1 ? 0 : (k * (n - 1)) / (m - 1);
        const auto& p = r.history[static_cast<std::size_t>(r.pareto[i])];
        r.pareto_holdout[i] = p.index == best.index ? r.best_holdout : e.run(p.sets, e.holdout_);
      }
      // best.toml: the configuration's scenario with the best values, resolved
      for (const auto& conf : e.campaign_.configurations) {
        if (conf.name != r.configuration) continue;
        auto sets = conf.sets;
        sets.insert(sets.end(), spec.overrides.begin(), spec.overrides.end());
        sets.insert(sets.end(), best.sets.begin(), best.sets.end());
        std::ostringstream out;
        write_scenario(out, load_scenario(conf.base, sets));
        r.best_scenario = out.str();
      }
    }
  } catch (const Stopped&) {
    r.complete = false;
  }
  if (r.best < 0) r.infeasible = why_infeasible(spec, r.history);
  r.evaluation_time = e.evaluation_time_;
  r.wall_time = seconds_since(t0);
  return r;
}

}  // namespace epclutch::app
