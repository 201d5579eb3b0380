// SPDX-License-Identifier: Apache-2.0
// epclutch compare: metrics side by side, the floor, the thesis's figures, the scenario diff.
#include "epclutch/app/compare.hpp"

#include "epclutch/io/terminal.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"

#ifndef EPCLUTCH_SOURCE_SCENARIOS
#define EPCLUTCH_SOURCE_SCENARIOS ""
#endif
#ifndef EPCLUTCH_INSTALLED_SCENARIOS
#define EPCLUTCH_INSTALLED_SCENARIOS ""
#endif

namespace epclutch::app {

using io::InputError;

std::vector<ThesisFigure> thesis_figures() {
  // Table 4.6 (valve sets; its position error is the mean absolute error), Table 4.5 (load model
  // off) and Table 6.2 (observer-based control); docs/thesis-comparison.md has them beside ours
  return {
      {"thesis-ch4-local-pre-prototype", "Table 4.6", "mean_abs_position_error_m", 1.7e-3},
      {"thesis-ch4-local-pre-prototype", "Table 4.6", "input_switches", 366},
      {"thesis-ch4-local-pre-prototype", "Table 4.6", "reach_time_mean_s", 63.0e-3},
      {"thesis-ch4-local-prototype", "Table 4.6", "mean_abs_position_error_m", 1.1e-3},
      {"thesis-ch4-local-prototype", "Table 4.6", "input_switches", 231},
      {"thesis-ch4-local-prototype", "Table 4.6", "reach_time_mean_s", 42.1e-3},
      {"thesis-ch4-local-prototype", "Table 4.6", "settle_time_mean_s", 96.8e-3},
      {"thesis-ch4-global-pre-prototype", "Table 4.6", "mean_abs_position_error_m", 0.83e-3},
      {"thesis-ch4-global-pre-prototype", "Table 4.6", "input_switches", 375},
      {"thesis-ch4-global-pre-prototype", "Table 4.6", "reach_time_mean_s", 63.5e-3},
      {"thesis-ch4-global-prototype", "Table 4.6", "mean_abs_position_error_m", 0.813e-3},
      {"thesis-ch4-global-prototype", "Table 4.6", "input_switches", 245},
      {"thesis-ch4-global-prototype", "Table 4.6", "reach_time_mean_s", 43.2e-3},
      {"thesis-ch4-global-prototype", "Table 4.6", "settle_time_mean_s", 69.8e-3},
      {"thesis-ch4-dual-mode-pre-prototype", "Table 4.6", "mean_abs_position_error_m", 0.749e-3},
      {"thesis-ch4-dual-mode-pre-prototype", "Table 4.6", "input_switches", 269},
      {"thesis-ch4-dual-mode-pre-prototype", "Table 4.6", "reach_time_mean_s", 49.9e-3},
      {"thesis-ch4-dual-mode-pre-prototype", "Table 4.6", "settle_time_mean_s", 138.0e-3},
      {"thesis-ch4-dual-mode-prototype", "Table 4.6", "mean_abs_position_error_m", 0.669e-3},
      {"thesis-ch4-dual-mode-prototype", "Table 4.6", "input_switches", 115},
      {"thesis-ch4-dual-mode-prototype", "Table 4.6", "reach_time_mean_s", 61.1e-3},
      {"thesis-ch4-dual-mode-prototype", "Table 4.6", "settle_time_mean_s", 156.8e-3},
      {"thesis-ch4-local-load-low", "Table 4.5", "mean_abs_position_error_m", 0.8e-3},
      {"thesis-ch4-local-load-high", "Table 4.5", "mean_abs_position_error_m", 1.1e-3},
      {"thesis-ch4-global-load-low", "Table 4.5", "mean_abs_position_error_m", 4.7e-3},
      {"thesis-ch4-global-load-high", "Table 4.5", "mean_abs_position_error_m", 4.4e-3},
      {"thesis-ch4-dual-mode-load-low", "Table 4.5", "mean_abs_position_error_m", 3.9e-3},
      {"thesis-ch4-dual-mode-load-high", "Table 4.5", "mean_abs_position_error_m", 3.6e-3},
      {"thesis-ch6-observer-dual-mode", "Table 6.2", "mean_abs_position_error_m", 0.963e-3},
      {"thesis-ch6-observer-dual-mode", "Table 6.2", "mean_abs_pressure_error_pa", 14.03e3},
      {"thesis-ch6-observer-dual-mode", "Table 6.2", "input_switches", 247},
      {"thesis-ch6-observer-dual-mode", "Table 6.2", "controller_switches", 2163},
      {"thesis-ch6-pressure-sensor", "Table 6.2", "mean_abs_position_error_m", 0.976e-3},
      {"thesis-ch6-pressure-sensor", "Table 6.2", "input_switches", 242},
      {"thesis-ch6-pressure-sensor", "Table 6.2", "controller_switches", 2164},
  };
}

std::filesystem::path scenarios_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* env = std::getenv("EPCLUTCH_SCENARIOS"); env != nullptr && *env != '\0') return env;
  for (const char* d : {EPCLUTCH_SOURCE_SCENARIOS, EPCLUTCH_INSTALLED_SCENARIOS}) {
    if (*d != '\0' && fs::is_directory(d, ec)) return d;
  }
  return {};
}

namespace {

using Flat = std::vector<std::pair<std::string, std::string>>;

//! "table.key" -> value of a TOML file as epclutch writes it (one key per line); the note that
//! epsilon was computed becomes the key controller.epsilon_computed.
Flat flatten(const std::string& text) {
  Flat out;
  std::istringstream in(text);
  std::string table;
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty()) continue;
    if (line.rfind("# epsilon computed", 0) == 0) {
      out.emplace_back(table + ".epsilon_computed", "true");
      continue;
    }
    if (line.front() == '#') continue;
    if (line.front() == '[') {
      table = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    out.emplace_back(table.empty() ? line.substr(0, eq) : table + "." + line.substr(0, eq), line.substr(eq + 3));
  }
  return out;
}


//! The numbers and booleans of a metrics.json (or fit.json); arrays as key[1], key[2], ...
sim::Metrics read_metrics(const std::filesystem::path& file) {
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(read_text(file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string(), 0, 0, "", std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(file.string(), 0, 0, "", "not a JSON object of metrics");
  sim::Metrics m;
  for (const auto& [k, v] : j.items()) {
    if (v.is_boolean()) {
      m.set(k, v.get<bool>());
    } else if (v.is_number_integer()) {
      m.set(k, v.get<long>());
    } else if (v.is_number()) {
      m.set(k, v.get<double>());
    } else if (v.is_null()) {
      m.set(k, std::numeric_limits<double>::quiet_NaN());
    } else if (v.is_array() && v.size() <= 8) {
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (v[i].is_number()) m.set(fmt::format("{}[{}]", k, i + 1), v[i].get<double>());
      }
    }
  }
  return m;
}

double value_of(const sim::Metrics& m, const std::string& key) {
  const auto* v = m.find(key);
  if (v == nullptr) return std::numeric_limits<double>::quiet_NaN();
  return std::visit(
      [](const auto& x) -> double {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_arithmetic_v<T>) {
          return static_cast<double>(x);
        } else {
          return std::numeric_limits<double>::quiet_NaN();
        }
      },
      *v);
}

//! Which thesis experiment the run is, unchanged (epsilon excepted where both computed it).
std::string thesis_experiment(const Flat& run) {
  if (run.empty()) return {};
  const auto dir = scenarios_dir();
  if (dir.empty()) return {};
  std::set<std::string> names;
  for (const auto& f : thesis_figures()) names.insert(f.scenario);
  const std::map<std::string, std::string> r0(run.begin(), run.end());
  for (const auto& name : names) {
    const auto path = dir / (name + ".toml");
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) continue;
    Flat thesis;
    try {
      std::ostringstream o;
      io::write_scenario(o, io::read_scenario(path));
      thesis = flatten(o.str());
    } catch (const InputError&) {
      continue;
    }
    std::map<std::string, std::string> t(thesis.begin(), thesis.end()), r = r0;
    if (t.count("controller.epsilon_computed") > 0 && r.count("controller.epsilon_computed") > 0) {
      t.erase("controller.epsilon");
      r.erase("controller.epsilon");
    }
    if (t == r) return name;
  }
  return {};
}


}  // namespace

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string metric_text(double v) {
  if (std::isnan(v)) return "-";
  if (v == std::round(v) && std::abs(v) < 1e9) return fmt::format("{:.0f}", v);
  return fmt::format("{:.5g}", v);
}

std::string metric_text(std::string_view name, double v) {
  if (std::isnan(v)) return "-";
  auto ends = [&](std::string_view suffix) { return name.size() > suffix.size() && name.substr(name.size() - suffix.size()) == suffix; };
  if (ends("_m_s")) return fmt::format("{:.4g} mm/s", 1e3 * v);
  if (ends("_m")) return fmt::format("{:.4g} mm", 1e3 * v);
  if (ends("_pa")) return fmt::format("{:.4g} kPa", 1e-3 * v);
  if (ends("_s")) return std::abs(v) < 1.0 ? fmt::format("{:.4g} ms", 1e3 * v) : fmt::format("{:.4g} s", v);
  if (ends("_n")) return fmt::format("{:.4g} N", v);
  return metric_text(v);
}

Comparison compare_runs(const std::vector<std::filesystem::path>& folders, std::size_t at_least) {
  namespace fs = std::filesystem;
  if (folders.size() < std::max<std::size_t>(1, at_least)) {
    throw InputError("compare", 0, 0, "", at_least > 1 ? "give two or more run folders (RUN_A RUN_B ...)" : "give a run folder");
  }
  Comparison c;
  for (const auto& f : folders) {
    std::error_code ec;
    if (!fs::is_directory(f, ec)) throw InputError(f.string(), 0, 0, "", "is not a run folder (the --out of simulate, replay, observe or identify)");
    CompareRun r;
    r.folder = f.string();
    const fs::path metrics = fs::exists(f / "metrics.json", ec) ? f / "metrics.json" : f / "fit.json";
    if (!fs::exists(metrics, ec)) throw InputError(f.string(), 0, 0, "", "holds no metrics.json (or fit.json): not a run folder");
    r.metrics = read_metrics(metrics);
    for (const char* name : {"scenario.toml", "observer.toml", "model.toml"}) {
      if (fs::exists(f / name, ec)) {
        const Flat part = flatten(read_text(f / name));
        r.scenario.insert(r.scenario.end(), part.begin(), part.end());
      }
    }
    if (fs::exists(f / "scenario.toml", ec)) r.thesis_scenario = thesis_experiment(flatten(read_text(f / "scenario.toml")));
    // the requirement each step was judged by: the scenario's [requirements] and the zone and bands of [metrics]
    for (const auto& [k, v] : r.scenario) {
      if (k.rfind("requirements.", 0) == 0 || k.rfind("metrics.", 0) == 0) r.requirement += (r.requirement.empty() ? "" : ", ") + k + " = " + v;
    }
    c.runs.push_back(std::move(r));
  }
  // rows: every metric of any run, in the first appearance's order; wall-clock figures last
  std::vector<std::string> keys;
  std::set<std::string> seen;
  for (const auto& r : c.runs) {
    for (const auto& [k, v] : r.metrics.items) {
      if (seen.insert(k).second) keys.push_back(k);
    }
  }
  std::stable_partition(keys.begin(), keys.end(), [](const std::string& k) { return k != "wall_time_s" && k != "realtime_factor"; });
  const auto figures = thesis_figures();
  for (const auto& k : keys) {
    CompareRow row;
    row.metric = k;
    for (const auto& r : c.runs) {
      row.values.push_back(value_of(r.metrics, k));
      double t = std::numeric_limits<double>::quiet_NaN();
      for (const auto& f : figures) {
        if (f.scenario == r.thesis_scenario && f.metric == k) {
          t = f.value;
          if (row.thesis_source.empty()) row.thesis_source = f.source;
        }
      }
      row.thesis.push_back(t);
    }
    c.rows.push_back(std::move(row));
  }
  // the scenario keys whose values differ
  std::vector<std::string> skeys;
  std::set<std::string> sseen;
  for (const auto& r : c.runs) {
    for (const auto& [k, v] : r.scenario) {
      if (sseen.insert(k).second) skeys.push_back(k);
    }
  }
  for (const auto& k : skeys) {
    ScenarioDifference d;
    d.key = k;
    for (const auto& r : c.runs) {
      std::string v;
      for (const auto& [rk, rv] : r.scenario) {
        if (rk == k) v = rv;
      }
      d.values.push_back(v);
    }
    if (std::any_of(d.values.begin(), d.values.end(), [&](const std::string& v) { return v != d.values.front(); })) {
      c.differences.push_back(std::move(d));
    }
  }
  return c;
}

Record Comparison::record() const {
  std::vector<Record> run_records, row_records, diff_records;
  for (const auto& r : runs) {
    run_records.push_back({{"folder", {r.folder}},
                           {"thesis_experiment", r.thesis_scenario.empty() ? Value{} : Value{r.thesis_scenario}},
                           {"requirement", r.requirement.empty() ? Value{} : Value{r.requirement}}});
  }
  auto nullable = [](const std::vector<double>& v) {
    // NaN has no JSON: the record keeps the numbers, absent ones as NaN -> null by the writer
    return Value{v};
  };
  for (const auto& row : rows) {
    Record rr{{"metric", {row.metric}}, {"values", nullable(row.values)}};
    if (!row.thesis_source.empty()) {
      rr.emplace_back("thesis", nullable(row.thesis));
      rr.emplace_back("thesis_source", Value{row.thesis_source});
    }
    row_records.push_back(std::move(rr));
  }
  for (const auto& d : differences) {
    Record dr{{"key", {d.key}}};
    std::vector<Record> vals;
    for (const auto& v : d.values) vals.push_back({{"value", v.empty() ? Value{} : Value{v}}});
    dr.emplace_back("values", Value{vals});
    diff_records.push_back(std::move(dr));
  }
  return {{"runs", {run_records}}, {"metrics", {row_records}}, {"scenario_differences", {diff_records}}};
}

std::string Comparison::text() const {
  std::string out;
  const char letters[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZ";
  auto letter = [&](std::size_t i) { return i < 26 ? std::string(1, letters[i]) : std::to_string(i + 1); };
  for (std::size_t i = 0; i < runs.size(); ++i) {
    out += fmt::format("{} = {}{}\n", letter(i), runs[i].folder,
                       runs[i].thesis_scenario.empty() ? "" : " (the thesis experiment " + runs[i].thesis_scenario + ", unchanged)");
    if (!runs[i].requirement.empty()) out += "    requirement: " + runs[i].requirement + "\n";
  }
  // the table: metric, each run, then B/A ... (each against the first), then the thesis's figures
  std::size_t w = 6;
  for (const auto& r : rows) w = std::max(w, r.metric.size());
  out += fmt::format("\n{:<{}}", "metric", w);
  for (std::size_t i = 0; i < runs.size(); ++i) out += fmt::format(" {:>12}", letter(i));
  for (std::size_t i = 1; i < runs.size(); ++i) out += fmt::format(" {:>9}", letter(i) + "/" + letter(0));
  const bool any_thesis = std::any_of(rows.begin(), rows.end(), [](const CompareRow& r) { return !r.thesis_source.empty(); });
  if (any_thesis) out += "  thesis";
  out += "\n";
  for (const auto& r : rows) {
    out += fmt::format("{:<{}}", r.metric, w);
    for (const double v : r.values) out += fmt::format(" {:>12}", metric_text(v));
    for (std::size_t i = 1; i < r.values.size(); ++i) {
      const double a = r.values[0], b = r.values[i];
      out += fmt::format(" {:>9}", (std::isfinite(a) && std::isfinite(b) && a != 0.0) ? fmt::format("{:.3f}", b / a) : "-");
    }
    if (!r.thesis_source.empty()) {
      std::string t;
      for (std::size_t i = 0; i < r.thesis.size(); ++i) {
        if (!std::isnan(r.thesis[i])) t += fmt::format("{}{}: {}", t.empty() ? "" : ", ", letter(i), metric_text(r.thesis[i]));
      }
      out += "  " + t + " (" + r.thesis_source + ")";
    }
    out += "\n";
  }
  if (rows.end() != std::find_if(rows.begin(), rows.end(), [](const CompareRow& r) { return r.metric == "floor_ratio"; })) {
    out += "(floor_mean_abs_position_error_m is the physical floor of the run's plant, valves and reference; floor_ratio = achieved / floor)\n";
  }
  out += "\nscenario differences";
  if (differences.empty()) {
    out += ": none\n";
  } else {
    out += fmt::format(" ({} keys):\n", differences.size());
    for (const auto& d : differences) {
      out += "  " + d.key + ":";
      for (std::size_t i = 0; i < d.values.size(); ++i) {
        out += fmt::format(" {} {}", i == 0 ? letter(i) : "| " + letter(i), d.values[i].empty() ? "(none)" : d.values[i]);
      }
      out += "\n";
    }
  }
  return io::terminal_safe(out);  // names and values as text, never a terminal's escape sequence
}

}  // namespace epclutch::app
