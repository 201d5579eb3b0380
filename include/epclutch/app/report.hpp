// SPDX-License-Identifier: Apache-2.0
#pragma once
//! `epclutch report RUN... --out report.html`: one self-contained HTML file (plotly.js from
//! Debian's python3-plotly inlined, so it opens offline) with zoomable plots of the runs overlaid:
//! position and reference with the tolerance band of 2.2.1, pressure with its estimate, valve
//! commands, controller mode, parameter estimates, the load; and the metrics table of compare
//! (with the thesis's figures where a run is a thesis experiment) and the scenario differences.

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace epclutch::app {

//! The plotly.js the report inlines: $EPCLUTCH_PLOTLY_JS, else python3-plotly's; empty if none.
std::filesystem::path plotly_js();

//! The rows of a series to draw: all of them up to `max_points`, else per bucket of rows the
//! first, the smallest, the largest and the last (a min/max envelope in time order).
std::vector<std::size_t> envelope(const std::vector<double>& t, const std::vector<double>& y, std::size_t max_points);

struct Report {
  std::string title;
  std::string lead;                                      //!< above the plots: the runs with their colours and headlines (HTML)
  std::string body;                                      //!< below the plots: the metrics table, the differences, the steps (HTML)
  std::vector<std::pair<std::string, std::string>> figures;  //!< element id, title, in page order
  std::map<std::string, nlohmann::ordered_json> specs;   //!< id -> {data, layout} for Plotly.newPlot
  //! Every sample of the series drawn as envelopes (id -> packed values; report_samples.cpp),
  //! which the page redraws a zoom from; and the most points a series is drawn with.
  nlohmann::json samples = nlohmann::json::object();
  std::size_t max_points = 6000;
};
//! The report of the run folders (each with trace.csv; metrics.json and scenario.toml where the
//! run wrote them). InputError naming a folder that is not a run or has no trace.
Report build_report(const std::vector<std::filesystem::path>& folders, std::size_t max_points = 6000);
//! The page, with `plotly` (the library's text) inlined.
std::string report_html(const Report& r, const std::string& plotly);
//! Builds and writes the page to `out` (whole or not at all; an existing file only with `force`).
void write_report(const std::vector<std::filesystem::path>& folders, const std::filesystem::path& out, bool force,
                  std::size_t max_points = 6000);

}  // namespace epclutch::app
