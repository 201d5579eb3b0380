// SPDX-License-Identifier: Apache-2.0
// epclutch report RUN... --out report.html: one self-contained HTML file (plotly.js inlined) with
// zoomable plots of the runs overlaid and their metrics.
#include "epclutch/app/report.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "epclutch/app/compare.hpp"
#include "epclutch/io/atomic_file.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"
#include "report_parts.hpp"

#ifndef EPCLUTCH_PLOTLY_JS
#define EPCLUTCH_PLOTLY_JS ""
#endif

namespace epclutch::app {

using io::InputError;
using json = nlohmann::ordered_json;
using namespace report_parts;

std::filesystem::path plotly_js() {
  std::error_code ec;
  if (const char* env = std::getenv("EPCLUTCH_PLOTLY_JS"); env != nullptr && *env != '\0') return env;
  for (const char* p : {EPCLUTCH_PLOTLY_JS, "/usr/share/python3-plotly/plotly.js", "/usr/share/javascript/plotly/plotly.min.js"}) {
    if (*p != '\0' && std::filesystem::exists(p, ec)) return p;
  }
  return {};
}

std::vector<std::size_t> envelope(const std::vector<double>& t, const std::vector<double>& y, std::size_t max_points) {
  std::vector<std::size_t> keep;
  const std::size_t n = std::min(t.size(), y.size());
  if (n <= max_points || max_points < 4) {
    keep.resize(n);
    for (std::size_t i = 0; i < n; ++i) keep[i] = i;
    return keep;
  }
  // buckets of equal rows; each keeps its first, its minimum, its maximum and its last sample in
  // time order, so that the drawn line spans every extreme
  const std::size_t buckets = max_points / 4;
  keep.reserve(4 * buckets);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = b * n / buckets, hi = (b + 1) * n / buckets;
    if (lo >= hi) continue;
    std::size_t imin = lo, imax = lo;
    for (std::size_t i = lo; i < hi; ++i) {
      if (y[i] < y[imin]) imin = i;
      if (y[i] > y[imax]) imax = i;
    }
    std::size_t pick[4] = {lo, std::min(imin, imax), std::max(imin, imax), hi - 1};
    for (const std::size_t i : pick) {
      if (keep.empty() || keep.back() < i) keep.push_back(i);
    }
  }
  return keep;
}

namespace {


struct RunData {
  std::string name;     // the folder's name
  std::string folder;
  io::CsvTable trace;
  std::optional<io::Scenario> scenario;
  std::string headline; // the title's metrics
  std::map<int, std::string> modes;  // the codes of the mode column, as metrics.json names them
};

//! The "modes" of a run's metrics.json (none where it has none, or is not JSON).
std::map<int, std::string> mode_names(const std::filesystem::path& metrics) {
  std::map<int, std::string> out;
  const auto j = nlohmann::json::parse(read_text(metrics), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("modes") || !j["modes"].is_object()) return out;
  for (const auto& [code, name] : j["modes"].items()) {
    if (name.is_string()) out[std::atoi(code.c_str())] = name.get<std::string>();
  }
  return out;
}

const std::vector<double>* col(const io::CsvTable& t, const char* name) {
  const int i = t.index(name);
  return i < 0 ? nullptr : &t.columns[static_cast<std::size_t>(i)];
}

//! A series drawn as its envelope; where that leaves samples out, every sample into `store`, for
//! the page to redraw a zoom from.
json line(const RunData& r, std::size_t run, const std::vector<double>& t, const std::vector<double>& y, const std::string& what,
          double scale, const char* dash, std::size_t max_points, SampleStore& store) {
  const auto keep = envelope(t, y, max_points);
  json xs = json::array(), ys = json::array();
  for (const std::size_t i : keep) {
    xs.push_back(t[i]);
    ys.push_back(y[i] * scale);
  }
  json l = {{"type", "scatter"}, {"mode", "lines"}, {"name", r.name + ": " + what}, {"x", std::move(xs)}, {"y", std::move(ys)},
            {"line", {{"color", kColours[run % 8]}, {"width", 1.2}, {"dash", dash}}}};
  if (keep.size() < std::min(t.size(), y.size())) l["meta"] = {{"full", {{"t", store.time(run, t)}, {"y", store.series(y, scale)}}}};
  return l;
}

}  // namespace

json report_parts::layout(const std::string& title, const std::string& x, const std::string& y) {
  return {{"title", {{"text", title}, {"font", {{"size", 15}}}}},
          {"xaxis", {{"title", {{"text", x}}}}},
          {"yaxis", {{"title", {{"text", y}}}}},
          {"legend", {{"orientation", "h"}, {"y", -0.25}}},
          {"margin", {{"l", 70}, {"r", 20}, {"t", 50}, {"b", 90}}},
          {"height", 380}};
}

std::string report_parts::html_escape(std::string_view s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

Report build_report(const std::vector<std::filesystem::path>& folders, std::size_t max_points) {
  namespace fs = std::filesystem;
  if (folders.empty()) throw InputError("report", 0, 0, "", "give one or more run folders");
  for (const auto& f : folders) {
    if (!is_campaign_folder(f)) continue;
    if (folders.size() > 1) throw InputError(f.string(), 0, 0, "", "is a campaign folder: report it alone (epclutch report CAMPAIGN_DIR --out FILE)");
    return build_campaign_report(f);
  }
  std::vector<RunData> runs;
  for (const auto& f : folders) {
    std::error_code ec;
    if (!fs::is_directory(f, ec)) throw InputError(f.string(), 0, 0, "", "is not a run folder (the --out of simulate, replay, observe or identify)");
    if (!fs::exists(f / "trace.csv", ec)) {
      throw InputError(f.string(), 0, 0, "", "holds no trace.csv (a run with --no-trace, or not a run folder): nothing to plot");
    }
    RunData r;
    r.folder = f.string();
    r.name = fs::absolute(f).lexically_normal().filename().string();
    if (r.name.empty()) r.name = fs::absolute(f).lexically_normal().parent_path().filename().string();
    r.trace = io::read_csv(f / "trace.csv");
    if (fs::exists(f / "metrics.json", ec)) r.modes = mode_names(f / "metrics.json");
    if (fs::exists(f / "scenario.toml", ec)) {
      try {
        r.scenario = io::read_scenario(f / "scenario.toml");
      } catch (const InputError&) {
        // a scenario of another version: the plots still show the trace
      }
    }
    runs.push_back(std::move(r));
  }
  // the metrics table (the compare rows, one run or several)
  std::vector<fs::path> with_metrics;
  for (const auto& f : folders) {
    std::error_code ec;
    if (fs::exists(f / "metrics.json", ec) || fs::exists(f / "fit.json", ec)) with_metrics.push_back(f);
  }
  Comparison cmp;
  if (with_metrics.size() == folders.size()) cmp = compare_runs(with_metrics, 1);
  // each run's steps and their verdicts (steps.csv of simulate and replay)
  std::vector<TextTable> steps(runs.size());
  std::vector<std::string> run_names;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    std::error_code ec;
    if (fs::exists(folders[k] / "steps.csv", ec)) steps[k] = read_text_table(folders[k] / "steps.csv");
    run_names.push_back(runs[k].name);
  }
  for (std::size_t i = 0; i < runs.size() && i < cmp.runs.size(); ++i) {
    std::string h;
    for (const auto& row : cmp.rows) {
      const double v = row.values[i];
      if (row.metric == "mean_abs_position_error_m" && std::isfinite(v)) h += fmt::format("{}mean |e| {:.3f} mm", h.empty() ? "" : ", ", 1e3 * v);
      if (row.metric == "floor_ratio" && std::isfinite(v)) h += fmt::format("{}floor ratio {:.2f}", h.empty() ? "" : ", ", v);
      if (row.metric == "mean_abs_pressure_error_pa" && std::isfinite(v)) h += fmt::format("{}mean |p_A error| {:.2f} kPa", h.empty() ? "" : ", ", 1e-3 * v);
      if (row.metric == "valve_openings" && std::isfinite(v)) h += fmt::format("{}{:.0f} valve openings", h.empty() ? "" : ", ", v);
    }
    runs[i].headline = h;
  }
  std::string names;
  for (const auto& r : runs) names += (names.empty() ? "" : " vs ") + r.name;

  Report rep;
  rep.max_points = max_points;
  SampleStore samples;
  auto figure = [&](const std::string& id, const std::string& title, const std::string& y, json data) {
    if (data.empty()) return;
    rep.figures.push_back({id, title});
    rep.specs[id] = {{"data", std::move(data)}, {"layout", layout(title + " — " + names, "t [s]", y)}};
  };
  // position, reference and the tolerance band of 2.2.1
  {
    json data = json::array();
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto& r = runs[k];
      const auto* t = col(r.trace, "t_s");
      if (t == nullptr) continue;
      const auto* ref = col(r.trace, "ref_m");
      if (ref != nullptr && r.scenario && k == 0) {
        const auto& m = r.scenario->config.metrics;
        std::vector<double> lo(ref->size()), hi(ref->size());
        for (std::size_t i = 0; i < ref->size(); ++i) {
          const double tol = m.tolerance((*ref)[i]);
          lo[i] = (*ref)[i] - tol;
          hi[i] = (*ref)[i] + tol;
        }
        json a = line(r, k, *t, lo, "tolerance band", 1e3, "solid", max_points, samples);
        json b = line(r, k, *t, hi, "tolerance band", 1e3, "solid", max_points, samples);
        a["line"] = {{"width", 0}, {"color", "rgba(120,120,120,0.3)"}};
        a["showlegend"] = false;
        b["line"] = {{"width", 0}, {"color", "rgba(120,120,120,0.3)"}};
        b["fill"] = "tonexty";
        b["fillcolor"] = "rgba(120,120,120,0.25)";
        data.push_back(std::move(a));
        data.push_back(std::move(b));
      }
      if (ref != nullptr) data.push_back(line(r, k, *t, *ref, "reference", 1e3, "dot", max_points, samples));
      if (const auto* y = col(r.trace, "y_m")) data.push_back(line(r, k, *t, *y, "y", 1e3, "solid", max_points, samples));
      else if (const auto* ym = col(r.trace, "y_meas_m")) data.push_back(line(r, k, *t, *ym, "y measured", 1e3, "solid", max_points, samples));
      if (const auto* ys = col(r.trace, "y_sim_m")) data.push_back(line(r, k, *t, *ys, "y simulated (fit)", 1e3, "dash", max_points, samples));
      for (auto& m : step_markers(r.name, k, steps[k])) data.push_back(std::move(m));
    }
    figure("position", "Position and reference (tolerance band; each judged step's verdict at its start)", "y [mm]", std::move(data));
  }
  // every judged step from its start, against the requirement
  {
    json data = json::array();
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto* t = col(runs[k].trace, "t_s");
      const auto* y = col(runs[k].trace, "y_m") != nullptr ? col(runs[k].trace, "y_m") : col(runs[k].trace, "y_meas_m");
      if (t == nullptr || y == nullptr) continue;
      for (auto& o : step_overlays(runs[k].name, k, steps[k], *t, *y)) data.push_back(std::move(o));
    }
    figure("steps", "Each judged step from its start: green meets the requirement, red fails it", "distance to the target along the step [mm]",
           std::move(data));
    if (rep.specs.count("steps") != 0) {
      auto& l = rep.specs["steps"]["layout"];
      l["xaxis"]["title"]["text"] = "time since the step [ms]";
      mark_required_reach(l, steps[0]);
    }
  }
  // pressure with its estimate
  {
    json data = json::array();
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto& r = runs[k];
      const auto* t = col(r.trace, "t_s");
      if (t == nullptr) continue;
      if (const auto* p = col(r.trace, "p_a_pa")) data.push_back(line(r, k, *t, *p, "p_A", 1e-3, "solid", max_points, samples));
      if (const auto* p = col(r.trace, "p_a_meas_pa")) data.push_back(line(r, k, *t, *p, "p_A measured", 1e-3, "solid", max_points, samples));
      if (const auto* p = col(r.trace, "p_a_hat_pa")) data.push_back(line(r, k, *t, *p, "p_A estimate", 1e-3, "dash", max_points, samples));
      if (const auto* p = col(r.trace, "p_a_sim_pa")) data.push_back(line(r, k, *t, *p, "p_A simulated (fit)", 1e-3, "dash", max_points, samples));
    }
    figure("pressure", "Chamber pressure p_A and its estimate", "p_A [kPa]", std::move(data));
  }
  // valve commands
  {
    json data = json::array();
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto& r = runs[k];
      const auto* t = col(r.trace, "t_s");
      if (t == nullptr) continue;
      if (const auto* u = col(r.trace, "u_supply")) data.push_back(line(r, k, *t, *u, "supply duty", 1.0, "solid", max_points, samples));
      if (const auto* u = col(r.trace, "u_exhaust")) {
        std::vector<double> neg(u->size());
        for (std::size_t i = 0; i < u->size(); ++i) neg[i] = -(*u)[i];
        data.push_back(line(r, k, *t, neg, "exhaust duty (drawn negative)", 1.0, "dot", max_points, samples));
      }
    }
    figure("valves", "Valve commands", "duty [-]", std::move(data));
  }
  // controller mode
  {
    json data = json::array();
    std::map<int, std::string> mode_legend;  // the runs' own names of their codes
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto& r = runs[k];
      const auto* t = col(r.trace, "t_s");
      const auto* m = col(r.trace, "mode");
      if (t != nullptr && m != nullptr) data.push_back(line(r, k, *t, *m, "mode", 1.0, "solid", max_points, samples));
      mode_legend.insert(r.modes.begin(), r.modes.end());
    }
    std::string legend;
    for (const auto& [code, name] : mode_legend) legend += fmt::format("{}{} {}", legend.empty() ? "" : ", ", code, name);
    figure("mode", legend.empty() ? std::string("Controller mode") : "Controller mode (" + legend + ")", "mode", std::move(data));
  }
  // parameter estimates
  {
    json data = json::array();
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto& r = runs[k];
      const auto* t = col(r.trace, "t_s");
      if (t == nullptr) continue;
      for (int i = 1; i <= 4; ++i) {
        const std::string name = fmt::format("theta_hat_{}", i);
        if (const auto* th = col(r.trace, name.c_str())) data.push_back(line(r, k, *t, *th, name, 1.0, i == 1 ? "solid" : "dash", max_points, samples));
      }
      if (const auto* d = col(r.trace, "d_hat")) {
        json l = line(r, k, *t, *d, "D_hat [N s/m] (right axis)", 1.0, "dot", max_points, samples);
        l["yaxis"] = "y2";
        data.push_back(std::move(l));
      }
      // the truth where the run has one (a simulate run's plant): thin grey lines at its theta and D
      if (r.scenario && !t->empty()) {
        const auto& p = r.scenario->config.plant;
        auto truth = [&](double v, const std::string& what, bool right) {
          json l = {{"type", "scatter"}, {"mode", "lines"}, {"name", r.name + ": " + what}, {"x", {t->front(), t->back()}}, {"y", {v, v}},
                    {"line", {{"color", kColours[k % 8]}, {"width", 0.8}, {"dash", "longdashdot"}}}, {"opacity", 0.6}};
          if (right) l["yaxis"] = "y2";
          data.push_back(std::move(l));
        };
        for (int i = 1; i <= p.load.basis.size(); ++i) {
          if (col(r.trace, fmt::format("theta_hat_{}", i).c_str()) != nullptr) {
            truth(p.load.theta[static_cast<std::size_t>(i - 1)], fmt::format("theta_{} of the plant", i), false);
          }
        }
        if (col(r.trace, "d_hat") != nullptr) truth(p.friction.viscous, "D of the plant (right axis)", true);
      }
    }
    if (!data.empty()) {
      figure("estimates", "Parameter estimates theta_hat and D_hat, the plant's dash-dotted", "theta_hat [-]", std::move(data));
      // the right axis's title clear of its ticks
      rep.specs["estimates"]["layout"]["yaxis2"] = {{"title", {{"text", "D_hat [N s/m]"}, {"standoff", 12}}}, {"overlaying", "y"},
                                                    {"side", "right"}, {"automargin", true}};
    }
  }
  // the load: the plant's f_l(y) and, with an adaptive estimate, the final estimate's
  {
    json data = json::array();
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto& r = runs[k];
      if (!r.scenario) continue;
      const auto& p = r.scenario->config.plant;
      json xs = json::array(), ys = json::array(), ye = json::array();
      physics::LoadModel est = p.load;
      bool has_estimate = false;
      if (p.load.basis.kind() != physics::LoadBasisKind::Exponential) {
        for (int i = 0; i < p.load.basis.size(); ++i) {
          const std::string name = fmt::format("theta_hat_{}", i + 1);
          if (const auto* th = col(r.trace, name.c_str()); th != nullptr && !th->empty()) {
            est.theta[static_cast<std::size_t>(i)] = th->back();
            has_estimate = true;
          }
        }
      }
      for (int i = 0; i <= 250; ++i) {
        const double y = p.stroke * i / 250.0;
        xs.push_back(1e3 * y);
        ys.push_back(p.load.force(y));
        ye.push_back(est.force(y));
      }
      data.push_back({{"type", "scatter"}, {"mode", "lines"}, {"name", r.name + ": f_l of the plant"}, {"x", xs}, {"y", ys},
                      {"line", {{"color", kColours[k % 8]}}}});
      if (has_estimate) {
        data.push_back({{"type", "scatter"}, {"mode", "lines"}, {"name", r.name + ": f_l of the final estimate"}, {"x", xs}, {"y", ye},
                        {"line", {{"color", kColours[k % 8]}, {"dash", "dash"}}}});
      }
    }
    if (!data.empty()) {
      rep.figures.push_back({"load", "Clutch load f_l(y)"});
      rep.specs["load"] = {{"data", std::move(data)}, {"layout", layout("Clutch load f_l(y) — " + names, "y [mm]", "f_l [N]")}};
    }
  }
  // the page's text: runs with their headline metrics, the metrics table, the scenario diff
  std::string body;
  body += "<ul class=\"runs\">\n";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    body += fmt::format("<li><span class=\"swatch\" style=\"background:{}\"></span><b>{}</b> ({}){}{}</li>\n", kColours[k % 8],
                        html_escape(runs[k].name), html_escape(runs[k].folder), runs[k].headline.empty() ? "" : ": ",
                        html_escape(runs[k].headline));
  }
  body += "</ul>\n";
  rep.lead = std::move(body);
  body.clear();
  if (!cmp.rows.empty()) {
    body += "<h2>Metrics</h2>\n<table id=\"metrics\"><tr><th>metric</th>";
    for (const auto& r : runs) body += "<th>" + html_escape(r.name) + "</th>";
    const bool thesis = std::any_of(cmp.rows.begin(), cmp.rows.end(), [](const CompareRow& r) { return !r.thesis_source.empty(); });
    if (thesis) body += "<th>thesis</th>";
    body += "</tr>\n";
    for (const auto& row : cmp.rows) {
      body += "<tr><td>" + html_escape(row.metric) + "</td>";
      // engineering units (mm, kPa, ms) by the metric's SI suffix
      for (const double v : row.values) body += "<td>" + metric_text(row.metric, v) + "</td>";
      if (thesis) {
        std::string t;
        for (const double v : row.thesis) {
          if (!std::isnan(v)) t = metric_text(row.metric, v) + " (" + row.thesis_source + ")";
        }
        body += "<td>" + html_escape(t) + "</td>";
      }
      body += "</tr>\n";
    }
    body += "</table>\n";
    if (!cmp.differences.empty()) {
      body += "<h2>Scenario differences</h2>\n<table id=\"differences\"><tr><th>key</th>";
      for (const auto& r : runs) body += "<th>" + html_escape(r.name) + "</th>";
      body += "</tr>\n";
      for (const auto& d : cmp.differences) {
        body += "<tr><td>" + html_escape(d.key) + "</td>";
        for (const auto& v : d.values) body += "<td>" + html_escape(v.empty() ? "(none)" : v) + "</td>";
        body += "</tr>\n";
      }
      body += "</table>\n";
    }
  }
  body += steps_section(run_names, steps);
  rep.samples = samples.blobs();
  rep.title = "epclutch report: " + names;
  rep.body = std::move(body);
  return rep;
}

std::string report_html(const Report& r, const std::string& plotly) {
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + html_escape(r.title) + "</title>\n";
  h += "<style>body{font-family:sans-serif;margin:1.5em;max-width:1400px}table{border-collapse:collapse;font-size:13px}"
       "td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}td:first-child,th:first-child{text-align:left}"
       ".plot{width:100%;min-height:380px;margin-bottom:1em}.swatch{display:inline-block;width:1em;height:1em;margin-right:.4em;"
       "vertical-align:middle}table.steps td:last-child,table.worst td:last-child{text-align:left}</style>\n";
  // the library inlined: the page opens offline
  h += "<script>\n" + plotly + "\n</script>\n</head>\n<body>\n";
  // the plots first, the tables below them
  h += "<h1>" + html_escape(r.title) + "</h1>\n" + r.lead;
  h += "<h2>Plots</h2>\n<p>Drag to zoom, double-click to reset; long runs are drawn as min/max envelopes, and a zoom is redrawn "
       "from every sample in view.</p>\n";
  for (const auto& [id, title] : r.figures) h += "<div class=\"plot\" id=\"" + id + "\" title=\"" + html_escape(title) + "\"></div>\n";
  h += r.body;
  json specs = json::object();
  for (const auto& [id, title] : r.figures) specs[id] = r.specs.at(id);
  escape_plotly_text(specs);  // a run's name is text, never markup
  // every sample of the envelopes (base64), redrawn on zoom; no '<' reaches the HTML parser
  h += "<script>\nconst EPCLUTCH_SAMPLES = " + r.samples.dump() + ";\n" + zoom_script(r.max_points) +
       "const EPCLUTCH_FIGURES = " + script_json(specs) + ";\n"
       "for (const [id, f] of Object.entries(EPCLUTCH_FIGURES)) {\n"
       "  Plotly.newPlot(id, f.data, f.layout, {responsive: true, displaylogo: false}).then(() => epclutchZoom(id));\n"
       "}\n</script>\n</body>\n</html>\n";
  return h;
}

void write_report(const std::vector<std::filesystem::path>& folders, const std::filesystem::path& out, bool force,
                  std::size_t max_points) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(out, ec)) throw InputError("--out", 0, 0, out.string(), "is a folder: give the report's file name (report.html)");
  if (fs::exists(out, ec) && !force) throw InputError("--out", 0, 0, out.string(), "exists; pass --force to replace it");
  if (fs::exists(out, ec)) {
    // --force replaces a report, not a device or what the report reads
    if (!fs::is_regular_file(out, ec)) throw InputError("--out", 0, 0, out.string(), "is not a regular file: --force replaces only a file");
    for (const auto& f : folders) {
      for (const char* n : {"trace.csv", "metrics.json", "steps.csv", "scenario.toml", "fit.json", "model.toml", "runs.csv", "summary.json",
                            "sensitivity.json"}) {
        if (fs::equivalent(out, f / n, ec)) {
          throw InputError("--out", 0, 0, out.string(), fmt::format("is the {} of {}: the report does not replace what it reads", n, f.string()));
        }
      }
    }
  }
  const fs::path js = plotly_js();
  if (js.empty()) {
    throw InputError("report", 0, 0, "plotly.js",
                     "not found: install Debian's python3-plotly (it bundles plotly.js), or set EPCLUTCH_PLOTLY_JS to a plotly.js file");
  }
  const Report r = build_report(folders, max_points);
  const std::string html = report_html(r, read_text(js));
  // whole or not at all, under a temporary name of its own (two calls to one file do not mix)
  io::write_file_atomically(out, html);
}

}  // namespace epclutch::app
