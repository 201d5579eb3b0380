// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Tune files (docs/tuning.md): a campaign and the configuration of it to tune, the fleet the
//! candidates are judged on (its runs and seed: the same clutches and noise for every candidate)
//! and a second fleet never shown to the optimiser (holdout_seed), the parameters with their
//! ranges, the objective and the constraints over the fleet's runs, the optimiser and its budget.
//! Read and validated here, every message naming the file, the line and the key.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace epclutch::io {

//! A tuned scenario key: a number in [low, high] (on a log scale, or rounded to an integer), or
//! one of a list of choices (names or numbers, as TOML values).
struct TuneParameter {
  std::string key;
  double low = 0.0, high = 1.0;
  bool log = false;
  bool integer = false;
  std::vector<std::string> choices;  //!< TOML values (a name quoted); empty: a number
  long line = 0;
  //! The value at u in [0, 1] of the search space: KEY=VALUE for the scenario.
  std::string value_at(double u) const;
};

//! STAT(METRIC) over a fleet's runs: mean, p5, p50, p95, min, max of the finished runs' metric,
//! or share: the share of all runs whose metric is at least 1 (a failed run counts as 0).
struct FleetStatistic {
  std::string stat;    //!< mean | p5 | p50 | p95 | min | max | share
  std::string metric;  //!< a runs.csv metric column
  std::string text() const { return stat + "(" + metric + ")"; }
};

//! One objective: the statistic, minimised or maximised.
struct TuneObjective {
  FleetStatistic stat;
  bool maximize = false;
  long line = 0;
};

//! `STAT(METRIC) OP BOUND`, OP one of <=, >=, <, >.
struct TuneConstraint {
  FleetStatistic lhs;
  std::string op;
  double bound = 0.0;
  long line = 0;
  std::string text() const;
  //! How far a value is from meeting it (0: met), in the metric's units.
  double violation(double value) const noexcept;
};

struct TuneSpec {
  std::string file;                      //!< the tune file as named
  std::string text;
  std::filesystem::path campaign;        //!< the campaign file (relative to the tune file)
  std::string configuration;             //!< the campaign configuration tuned
  long runs = 0;                         //!< clutches per evaluation (0: the campaign's)
  std::optional<std::uint64_t> seed;     //!< the tuning fleet's seed (none: the campaign's)
  std::optional<std::uint64_t> holdout_seed;  //!< the holdout fleet's (none: the tuning seed + 1)
  std::vector<TuneParameter> parameters;
  std::vector<TuneObjective> objectives;  //!< one; several (method nsga2): a Pareto front
  std::vector<TuneConstraint> constraints;
  std::string method = "cmaes";          //!< cmaes | nelder-mead (one objective) | nsga2 (several)
  long budget = 60;                      //!< candidate evaluations
  std::uint64_t optimizer_seed = 1;
  std::vector<std::string> overrides;    //!< --set: scenario keys of the tuned configuration
  //! The file's text, its --set and the keys --set may change: a tuning --resume may continue.
  std::string fingerprint() const;
};

inline constexpr std::array<std::string_view, 7> kFleetStatistics = {"mean", "p5", "p50", "p95", "min", "max", "share"};

//! Reads and validates a tune file; `overrides` are --set: `runs=N`, `seed=N`, `budget=N` set
//! the tune file's own keys, every other KEY=VALUE a scenario key of the tuned configuration.
TuneSpec read_tune(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});
TuneSpec read_tune_text(const std::string& text, const std::string& file, const std::vector<std::string>& overrides = {});

//! A statistic written as STAT(METRIC); throws InputError naming `file`, `line` and `key`.
FleetStatistic parse_statistic(const std::string& text, const std::string& file, long line, const std::string& key);

}  // namespace epclutch::io
