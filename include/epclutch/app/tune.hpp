// SPDX-License-Identifier: Apache-2.0
#pragma once
//! `epclutch tune`: a design tuned against a fleet (io/tune.hpp). Each candidate is the tuned
//! campaign configuration with the parameters' values set, run on the tuning fleet (the same
//! clutches and noise for every candidate: common random numbers), judged by the objective and
//! the constraints over its runs; a maintained optimiser moves the candidates (CMA-ES of pagmo,
//! Nelder-Mead of NLopt, NSGA-II of pagmo for several objectives) within the budget. The best
//! feasible candidate (with several objectives: the Pareto front of the feasible candidates, the
//! best in the first objective as "best") and the configuration's default are then run on the
//! tuning fleet and on the holdout fleet the optimiser never saw.

#include <atomic>
#include <functional>
#include <memory>
#include <limits>
#include <string>
#include <vector>

#include "epclutch/io/campaign.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/runs_csv.hpp"
#include "epclutch/io/tune.hpp"

namespace epclutch::app {

//! What a fleet run of one candidate gave.
struct FleetFigures {
  std::vector<double> objectives;        //!< each objective's statistic (NaN where no finished run has the metric)
  std::vector<double> constraints;       //!< each constraint's statistic
  long runs = 0, failed = 0;             //!< a candidate with a failed run is infeasible
  bool feasible = false;                 //!< every constraint met, no run failed
  double violation = 0.0;                //!< the sum of the constraints' violations, relative to their bounds
  double objective() const noexcept { return objectives.empty() ? std::numeric_limits<double>::quiet_NaN() : objectives.front(); }
};

struct TuneEvaluation {
  long index = 0;                        //!< 0, 1, ... in the optimiser's order
  std::vector<std::string> sets;         //!< KEY=VALUE of each parameter
  FleetFigures figures;
  bool cached = false;                   //!< the same values as an earlier candidate (an integer or a choice): not run again
};

struct TuneResult {
  std::string configuration;             //!< the configuration tuned
  std::uint64_t seed = 0, holdout_seed = 0;
  long runs = 0;
  std::vector<TuneEvaluation> history;
  long best = -1;                        //!< the best feasible evaluation (-1: none was feasible); several objectives: the Pareto point best in the first
  FleetFigures default_tuning, default_holdout, best_tuning, best_holdout;
  std::vector<long> pareto;              //!< several objectives: the feasible evaluations no other dominates, by the first objective
  std::vector<FleetFigures> pareto_holdout;  //!< each Pareto point on the holdout fleet (the first kParetoHoldout of them evenly chosen; others no runs)
  bool complete = true;                  //!< false: stopped (a signal) before the budget; the history is what was done
  std::string infeasible;                //!< where no candidate was feasible: the constraint none met (or the failures)
  std::string best_scenario;             //!< best.toml: the configuration's resolved scenario with the best values
  double wall_time = 0.0;                //!< [s]
  double evaluation_time = 0.0;          //!< of it, in the fleet runs [s]
};

//! The most Pareto points run on the holdout fleet (evenly along the first objective).
inline constexpr std::size_t kParetoHoldout = 16;

//! Runs one fleet (a campaign of the tuned configuration with a candidate's values) elsewhere:
//! on an executor of Python's, say. Returns every run's row, in any order.
using FleetRunner = std::function<std::vector<io::CampaignRow>(std::shared_ptr<const class CampaignRunner>)>;

struct TuneOptions {
  int jobs = 1;                                                     //!< threads of each fleet run
  int batch = 1;                                                    //!< CampaignRunOptions::batch of each fleet run
  std::function<void(long done, long budget, double best)> progress;  //!< after each evaluation
  const std::atomic<int>* stop = nullptr;                           //!< non-zero: no new candidate; the result is incomplete
  std::vector<TuneEvaluation> resumed;                              //!< a stopped tuning's history (parse_tune_history): not run again
  FleetRunner run_fleet;                                            //!< none: on `jobs` threads here
};

//! The campaign a candidate runs: `c`'s configuration `configuration` alone, with `sets` after
//! its own, `runs` clutches from `seed`. Marked (Campaign::tuned) so that a copy pickled to
//! another process is rebuilt the same.
io::Campaign tuned_campaign(io::Campaign c, const std::string& configuration, const std::vector<std::string>& sets, long runs,
                            std::uint64_t seed);

//! Whether the figures are feasible (every objective a number, every constraint met, no run
//! failed) and by how much they are not: from their objectives, constraints, runs and failures.
void judge(const io::TuneSpec& spec, FleetFigures& f);

//! history.csv of a stopped tuning read back (its rows in order, each candidate's figures as
//! written); InputError naming the file and line where it is not this tuning's history.
std::vector<TuneEvaluation> parse_tune_history(const io::TuneSpec& spec, const std::string& text, const std::string& file);
//! The history of the stopped tuning in the output folder `out` (--resume), checked to be this
//! tuning's by summary.json's fingerprint; InputError naming --resume otherwise.
std::vector<TuneEvaluation> resumed_tune_history(const io::TuneSpec& spec, const std::filesystem::path& out);

//! Whether this build has the optimiser of `method` ("cmaes": pagmo, "nelder-mead": NLopt).
bool tune_method_available(const std::string& method) noexcept;

//! Runs the tuning. Bad input (a key the configuration lacks, a metric the runs do not have) is
//! an InputError naming the tune file and key.
TuneResult tune(const io::TuneSpec& spec, const TuneOptions& o = {});

//! One candidate (`sets`: KEY=VALUE of the parameters, or none for the default) on the tuning
//! fleet (`holdout`: the holdout fleet), as tune judges it: a dense grid to check the optimiser
//! against, or a candidate of one's own.
FleetFigures evaluate_candidate(const io::TuneSpec& spec, const std::vector<std::string>& sets, bool holdout = false, int jobs = 1);

//! history.csv, summary.json, best.toml (where a candidate was feasible), pareto.csv (several
//! objectives), tune.toml into `out`.
void write_tune(const io::TuneSpec& spec, const TuneResult& r, io::OutputDir& out);
std::string tune_history_csv(const io::TuneSpec& spec, const TuneResult& r);
std::string tune_pareto_csv(const io::TuneSpec& spec, const TuneResult& r);
std::string tune_summary_json(const io::TuneSpec& spec, const TuneResult& r);

}  // namespace epclutch::app
