// SPDX-License-Identifier: Apache-2.0
// The steps' verdicts in `epclutch report` (report_parts.hpp): markers on the position plot and
// the "Steps" section, from each run's steps.csv.
#include <fmt/core.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <algorithm>
#include <map>
#include <set>

#include "epclutch/app/compare.hpp"
#include "epclutch/io/csv.hpp"
#include "report_parts.hpp"

namespace epclutch::app::report_parts {

int TextTable::index(std::string_view name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

double TextTable::number(const std::vector<std::string>& row, int column) const {
  if (column < 0 || static_cast<std::size_t>(column) >= row.size() || row[static_cast<std::size_t>(column)].empty()) return std::nan("");
  const std::string& cell = row[static_cast<std::size_t>(column)];
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() || *end != '\0' ? std::nan("") : v;
}

TextTable read_text_table(const std::filesystem::path& path) {
  TextTable t;
  std::ifstream in(path, std::ios::binary);
  std::string line, scratch;
  std::vector<std::string_view> cells;
  bool first = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    io::split_csv_line(line, cells, scratch);
    std::vector<std::string> row(cells.begin(), cells.end());
    if (first) {
      t.header = std::move(row);
      first = false;
    } else if (row.size() == t.header.size()) {
      t.rows.push_back(std::move(row));
    }
  }
  return t;
}

namespace {
//! Why a step failed, with its figures: "reach: 134 ms, required 100 ms".
std::string failure_text(const TextTable& s, const std::vector<std::string>& row) {
  const int f = s.index("failed");
  const std::string why = f >= 0 ? row[static_cast<std::size_t>(f)] : std::string();
  auto ms = [&](const char* c) { return 1e3 * s.number(row, s.index(c)); };
  auto mm = [&](const char* c) { return 1e3 * s.number(row, s.index(c)); };
  if (why == "reach") {
    const double reach = ms("reach_time_s");
    return fmt::format("reach: {}, required {:.0f} ms", std::isfinite(reach) ? fmt::format("{:.0f} ms", reach) : "never", ms("required_reach_time_s"));
  }
  if (why == "steady-state") return fmt::format("steady-state: {:.3f} mm, band {:.3f} mm", mm("steady_state_error_m"), mm("band_m"));
  if (why == "overshoot") return fmt::format("overshoot: {:.3f} mm", mm("overshoot_m"));
  if (why == "openings") return fmt::format("openings: {:.0f}", s.number(row, s.index("valve_openings")));
  if (why == "pressure") return fmt::format("pressure: {:.1f} kPa", 1e-3 * s.number(row, s.index("max_abs_pressure_error_pa")));
  return why;
}
}  // namespace

json step_markers(const std::string& run_name, std::size_t run, const TextTable& steps) {
  const int t0 = steps.index("t_start_s"), to = steps.index("to_m"), judged = steps.index("judged"), meets = steps.index("meets");
  if (t0 < 0 || to < 0 || judged < 0 || meets < 0) return json::array();
  json out = json::array();
  for (const bool met : {true, false}) {
    json xs = json::array(), ys = json::array(), text = json::array();
    for (const auto& row : steps.rows) {
      if (steps.number(row, judged) != 1.0 || (steps.number(row, meets) == 1.0) != met) continue;
      xs.push_back(steps.number(row, t0));
      ys.push_back(1e3 * steps.number(row, to));
      text.push_back(met ? std::string("meets the requirement") : failure_text(steps, row));
    }
    if (xs.empty()) continue;
    out.push_back({{"type", "scatter"}, {"mode", "markers"}, {"name", run_name + (met ? ": step meets" : ": step fails")}, {"x", std::move(xs)},
                   {"y", std::move(ys)}, {"text", std::move(text)}, {"hoverinfo", "x+y+text"},
                   {"marker", {{"color", met ? "#2ca02c" : "#d62728"}, {"symbol", met ? "circle-open" : "x"}, {"size", met ? 6 : 8}}},
                   {"legendgroup", "steps" + std::to_string(run)}});
  }
  return out;
}

json step_overlays(const std::string& run_name, std::size_t run, const TextTable& steps, const std::vector<double>& t,
                   const std::vector<double>& y, double window) {
  const int t0 = steps.index("t_start_s"), from = steps.index("from_m"), to = steps.index("to_m"), judged = steps.index("judged"),
            meets = steps.index("meets");
  json out = json::array();
  if (t0 < 0 || from < 0 || to < 0 || judged < 0 || meets < 0 || t.empty() || y.size() != t.size()) return out;
  static constexpr const char* kDashes[] = {"solid", "dot", "dash", "longdash", "dashdot"};
  for (const bool met : {false, true}) {  // the meeting ones drawn over the failing ones
    json xs = json::array(), ys = json::array();
    long n = 0;
    for (std::size_t k = 0; k < steps.rows.size(); ++k) {
      const auto& row = steps.rows[k];
      if (steps.number(row, judged) != 1.0 || (steps.number(row, meets) == 1.0) != met) continue;
      const double start = steps.number(row, t0), target = steps.number(row, to), dir = target >= steps.number(row, from) ? 1.0 : -1.0;
      double end = start + window;
      if (k + 1 < steps.rows.size()) end = std::min(end, steps.number(steps.rows[k + 1], t0));
      const auto first = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), start - 1e-9) - t.begin());
      for (std::size_t i = first; i < t.size() && t[i] < end - 1e-9; ++i) {
        // to 1 us and 0.1 um: the page's text stays short
        xs.push_back(std::round(1e6 * (t[i] - start)) / 1e3);
        ys.push_back(std::round(1e7 * dir * (y[i] - target)) / 1e4);
      }
      xs.push_back(nullptr);  // a gap before the next step
      ys.push_back(nullptr);
      ++n;
    }
    if (n == 0) continue;
    out.push_back({{"type", "scatter"}, {"mode", "lines"}, {"name", fmt::format("{}: {} step{} {}", run_name, n, n == 1 ? "" : "s", met ? "meeting" : "failing")},
                   {"x", std::move(xs)}, {"y", std::move(ys)}, {"connectgaps", false}, {"opacity", met ? 0.45 : 0.7},
                   {"line", {{"color", met ? "#2ca02c" : "#d62728"}, {"width", 1.0}, {"dash", kDashes[run % 5]}}}});
  }
  return out;
}

void mark_required_reach(json& l, const TextTable& steps) {
  std::set<double> required;
  const int rr = steps.index("required_reach_time_s"), judged = steps.index("judged");
  for (const auto& row : steps.rows) {
    if (rr >= 0 && judged >= 0 && steps.number(row, judged) == 1.0) required.insert(steps.number(row, rr));
  }
  if (required.size() != 1 || !std::isfinite(*required.begin())) return;
  const double x = 1e3 * *required.begin();
  l["shapes"] = json::array({{{"type", "line"}, {"xref", "x"}, {"yref", "paper"}, {"x0", x}, {"x1", x}, {"y0", 0}, {"y1", 1},
                              {"line", {{"color", "#555"}, {"width", 1}, {"dash", "dot"}}}}});
  l["annotations"] = json::array({{{"x", x}, {"y", 1}, {"xref", "x"}, {"yref", "paper"}, {"text", fmt::format("required reach {:.0f} ms", x)},
                                   {"showarrow", false}, {"xanchor", "left"}, {"yanchor", "top"}}});
}

std::string steps_section(const std::vector<std::string>& run_names, const std::vector<TextTable>& steps, std::size_t rows) {
  std::string body;
  for (std::size_t k = 0; k < steps.size() && k < run_names.size(); ++k) {
    const TextTable& s = steps[k];
    const int judged = s.index("judged"), meets = s.index("meets"), failed = s.index("failed");
    if (judged < 0 || meets < 0 || failed < 0) continue;
    long n = 0, met = 0;
    std::map<std::string, long> by;
    std::vector<const std::vector<std::string>*> failures;
    for (const auto& row : s.rows) {
      if (s.number(row, judged) != 1.0) continue;
      ++n;
      if (s.number(row, meets) == 1.0) {
        ++met;
      } else {
        ++by[row[static_cast<std::size_t>(failed)]];
        failures.push_back(&row);
      }
    }
    if (body.empty()) body += "<h2>Steps</h2>\n";
    std::string why;
    for (const auto& [k2, v] : by) why += fmt::format("{}{} {}", why.empty() ? "" : ", ", v, k2);
    body += fmt::format("<p><b>{}</b>: {} of {} judged steps meet the requirement ({}){}</p>\n", html_escape(run_names[k]), met, n,
                        n > 0 ? fmt::format("{:.1f} %", 100.0 * static_cast<double>(met) / static_cast<double>(n)) : "-",
                        why.empty() ? "" : "; failed by " + why);
    if (failures.empty()) continue;
    body += "<table class=\"steps\"><tr><th>t [s]</th><th>from [mm]</th><th>to [mm]</th><th>failed</th></tr>\n";
    for (std::size_t i = 0; i < failures.size() && i < rows; ++i) {
      const auto& row = *failures[i];
      body += fmt::format("<tr><td>{}</td><td>{:.2f}</td><td>{:.2f}</td><td>{}</td></tr>\n", metric_text(s.number(row, s.index("t_start_s"))),
                          1e3 * s.number(row, s.index("from_m")), 1e3 * s.number(row, s.index("to_m")), html_escape(failure_text(s, row)));
    }
    body += "</table>\n";
    if (failures.size() > rows) body += fmt::format("<p>... and {} more failed steps (steps.csv)</p>\n", failures.size() - rows);
  }
  return body;
}

}  // namespace epclutch::app::report_parts
