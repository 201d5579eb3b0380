// SPDX-License-Identifier: Apache-2.0
// `epclutch observe`: an observer over a log (a file or named columns), checked, with its metrics
// and its files.
#include "epclutch/app/commands.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "bytes.hpp"

namespace epclutch::app {

using namespace io;
using detail::bytes;

ObserveOutput observe_log(const Log& log, const std::string& log_name, const std::string& kind,
                          const std::vector<std::string>& overrides, double t0, double t1, const std::string& plant) {
  ObserveOutput o;
  // observer.KEY for the observer; plant.KEY and valves.KEY for the actuator (its plant is the model)
  std::vector<std::string> observer_sets, actuator_sets;
  for (const auto& kv : overrides) {
    if (kv.rfind("observer.", 0) == 0) {
      observer_sets.push_back(kv);
    } else if (kv.rfind("plant.", 0) == 0 || kv.rfind("valves.", 0) == 0) {
      actuator_sets.push_back(kv);
    } else {
      throw InputError("--set", 0, 0, kv.substr(0, kv.find('=')), "observe takes observer.KEY=VALUE, plant.KEY=VALUE and valves.KEY=VALUE");
    }
  }
  std::optional<Scenario> actuator;
  if (!plant.empty() || !actuator_sets.empty()) {
    actuator = actuator_scenario(plant.empty() ? "thesis-ch5" : plant, actuator_sets);
    o.model = actuator_text(*actuator, "The actuator of this observe run (--plant " + (plant.empty() ? std::string("thesis-ch5") : plant) + ")");
  }
  if (!log.t.empty() && (t0 > log.t.back() || t1 < log.t.front())) {
    throw InputError("--window", 0, 0, fmt::format("{:g},{:g}", t0, t1),
                     fmt::format("lies outside the log's time, {:g} to {:g} s", log.t.front(), log.t.back()));
  }
  // the period first: a log in milliseconds is named as such, not blamed on observer.step_s; the
  // settings then give the observer's model, against which the positions and pressures are checked
  const bool period_ok = log_problems(log, nullptr).empty();
  const auto p = observer_settings(kind, observer_sets, period_ok ? log.period : 1e-3, &o.resolved, actuator ? &*actuator : nullptr);
  const plant::PlantParams model = std::visit([](const auto& q) { return q.base.model; }, p);
  check_log_plausible(log, log_name, &model);
  // the estimates' trace (at most 32 columns) beside the log, and its text while it is written
  if (const double need = 20.0 * 32.0 * static_cast<double>(log.t.size()), have = available_memory(); need > 0.8 * have) {
    throw InputError(log_name, 0, 0, "", fmt::format("observing {} rows needs about {} of memory, {} is available: split the log",
                                                      log.t.size(), bytes(need), bytes(have)));
  }
  o.result = sim::observe(p, log);
  if (o.result.status != Status::Ok) {
    throw SimulationFailure(fmt::format("{}: the observer's estimates became non-finite at t = {:.6g} s ({}); nothing was written",
                                        log_name, o.result.fail_time, status_name(o.result.status)));
  }
  o.metrics = sim::observe_metrics(o.result, t0, t1);
  return o;
}

void write_observe(const ObserveOutput& o, const std::string& kind, OutputDir& out) {
  write_trace_csv(out.path() / "trace.csv", o.result.trace);
  write_metrics_json(out.path() / "metrics.json", o.metrics.record());
  {
    write_text_file(out.path() / "observer.toml",
                    "# Fully resolved observer settings of this run (observe with the " + kind + " observer)\n" + o.resolved);
  }
  if (!o.model.empty()) write_text_file(out.path() / "model.toml", o.model);
  out.commit();
}

ObserveOutput observe(const Log& log, const std::string& log_name, const ObserveRequest& request) {
  std::optional<OutputDir> out;
  if (request.out) out.emplace(*request.out, request.force, std::vector<std::filesystem::path>{log_name, request.plant});
  ObserveOutput o = observe_log(log, log_name, request.kind, request.overrides, request.t0, request.t1, request.plant);
  if (out) write_observe(o, request.kind, *out);
  return o;
}

Log log_from_columns(const std::vector<std::string>& names, const std::vector<std::vector<double>>& columns, const std::string& name) {
  if (names.size() != columns.size()) throw InputError(name, 0, 0, "", "as many column names as columns are needed");
  CsvTable t;
  t.file = name;
  t.header = names;
  t.columns = columns;
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c].size() != rows) throw InputError(name, 0, 0, names[c], "every column must have the same length");
    for (std::size_t i = 0; i < rows; ++i) {
      // rows are numbered as in a CSV file: line 1 is the header
      if (!std::isfinite(columns[c][i])) throw InputError(name, static_cast<long>(i) + 2, 0, names[c], "not a finite number");
    }
  }
  if (rows == 0) throw InputError(name, 0, 0, "t_s", "the log is empty");
  t.lines.resize(rows);
  for (std::size_t i = 0; i < rows; ++i) t.lines[i] = static_cast<long>(i) + 2;
  return log_from_csv(t);
}

}  // namespace epclutch::app
