// SPDX-License-Identifier: Apache-2.0
#pragma once
//! `epclutch compare RUN_A RUN_B ...`: the metrics of simulate output folders side by side (the
//! first run is the base of the differences and ratios), the physical floor each met, the thesis's
//! own figures where a run is a thesis experiment unchanged, and how each scenario differs from
//! the first one's, key by key.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "epclutch/app/commands.hpp"

namespace epclutch::app {

//! A figure the thesis reports for one of its experiments (the scenario file of that name).
struct ThesisFigure {
  const char* scenario;  //!< the file under scenarios/ without .toml
  const char* source;    //!< where the thesis reports it ("Table 6.2")
  const char* metric;    //!< the metrics.json key
  double value;          //!< in the key's unit (SI)
};
//! Every figure compare knows (Tables 4.5, 4.6 and 6.2).
std::vector<ThesisFigure> thesis_figures();

//! The folder of the scenario files the thesis figures belong to: $EPCLUTCH_SCENARIOS, else the
//! source tree's or the installed scenarios/.
std::filesystem::path scenarios_dir();

//! A number as compare and report print it: an integer as such, else 5 significant digits, "-" for NaN.
std::string metric_text(double v);
//! A metric's value in engineering units by its name's SI suffix: _m in mm, _m_s in mm/s, _pa in
//! kPa, _s in ms (s from 1 s on), _n in N; others as metric_text(v).
std::string metric_text(std::string_view name, double v);
//! A file's text ("" when it cannot be read).
std::string read_text(const std::filesystem::path& p);

struct CompareRun {
  std::string folder;                          //!< as given
  std::string thesis_scenario;                 //!< the thesis experiment it is, unchanged ("" for none)
  std::vector<std::pair<std::string, std::string>> scenario;  //!< "table.key" -> value, as resolved
  sim::Metrics metrics;                        //!< metrics.json (numbers and booleans)
  std::string requirement;                     //!< the steps' requirement: the scenario's requirements.* and metrics.* keys ("" without a scenario)
};
struct CompareRow {
  std::string metric;
  std::vector<double> values;     //!< per run; NaN where a run has no such metric
  std::vector<double> thesis;     //!< per run: the thesis's figure for that run's experiment, NaN for none
  std::string thesis_source;      //!< where the first figure of the row comes from
};
struct ScenarioDifference {
  std::string key;                    //!< "plant.theta"
  std::vector<std::string> values;    //!< per run; "" where the run's scenario has no such key
};
struct Comparison {
  std::vector<CompareRun> runs;
  std::vector<CompareRow> rows;
  std::vector<ScenarioDifference> differences;  //!< the keys whose values are not all equal
  Record record() const;                        //!< the fields of `compare --json`
  std::string text() const;                     //!< the table compare prints
};

//! Reads the run folders (each with metrics.json; scenario.toml where the run wrote one; an
//! observe folder's observer.toml and an identify folder's fit.json are taken as well). InputError
//! naming the folder when it holds no metrics.json, or fewer than `at_least` folders are given
//! (compare: two; the report's table of one run: one).
Comparison compare_runs(const std::vector<std::filesystem::path>& folders, std::size_t at_least = 2);

}  // namespace epclutch::app
