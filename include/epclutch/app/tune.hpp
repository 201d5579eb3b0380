#pragma once
//! `epclutch tune`: a design tuned against a fleet (io/tune.hpp). Each candidate is the tuned
//! campaign configuration with the parameters' values set, run on the tuning fleet (the same
//! clutches and noise for every candidate: common random numbers), judged by the objective and
//! the constraints over its runs; a maintained optimiser moves the candidates (CMA-ES of pagmo,
//! Nelder-Mead of NLopt) within the budget. The best feasible candidate and the configuration's
//! default are then run on the tuning fleet and on the holdout fleet the optimiser never saw.

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "epclutch/io/output.hpp"
#include "epclutch/io/tune.hpp"

namespace epclutch::app {

//! What a fleet run of one candidate gave.
struct FleetFigures {
  double objective = 0.0;                //!< the statistic (NaN where no finished run has the metric)
  std::vector<double> constraints;       //!< each constraint's statistic
  long runs = 0, failed = 0;             //!< a candidate with a failed run is infeasible
  bool feasible = false;                 //!< every constraint met, no run failed
  double violation = 0.0;                //!< the sum of the constraints' violations, relative to their bounds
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
  long best = -1;                        //!< the best feasible evaluation (-1: none was feasible)
  FleetFigures default_tuning, default_holdout, best_tuning, best_holdout;
  std::string infeasible;                //!< where no candidate was feasible: the constraint none met (or the failures)
  std::string best_scenario;             //!< best.toml: the configuration's resolved scenario with the best values
  double wall_time = 0.0;                //!< [s]
  double evaluation_time = 0.0;          //!< of it, in the fleet runs [s]
};

struct TuneOptions {
  int jobs = 1;                                                     //!< threads of each fleet run
  std::function<void(long done, long budget, double best)> progress;  //!< after each evaluation
};

//! Whether this build has the optimiser of `method` ("cmaes": pagmo, "nelder-mead": NLopt).
bool tune_method_available(const std::string& method) noexcept;

//! Runs the tuning. Bad input (a key the configuration lacks, a metric the runs do not have) is
//! an InputError naming the tune file and key.
TuneResult tune(const io::TuneSpec& spec, const TuneOptions& o = {});

//! One candidate (`sets`: KEY=VALUE of the parameters, or none for the default) on the tuning
//! fleet (`holdout`: the holdout fleet), as tune judges it: a dense grid to check the optimiser
//! against, or a candidate of one's own.
FleetFigures evaluate_candidate(const io::TuneSpec& spec, const std::vector<std::string>& sets, bool holdout = false, int jobs = 1);

//! history.csv, summary.json, best.toml (where a candidate was feasible), tune.toml into `out`.
void write_tune(const io::TuneSpec& spec, const TuneResult& r, io::OutputDir& out);
std::string tune_history_csv(const io::TuneSpec& spec, const TuneResult& r);
std::string tune_summary_json(const io::TuneSpec& spec, const TuneResult& r);

}  // namespace epclutch::app
