// SPDX-License-Identifier: Apache-2.0
#pragma once
// The parts of `epclutch report` (report.cpp) shared by the report of runs, their steps'
// verdicts (report_steps.cpp) and the report of a campaign folder (report_campaign.cpp):
// internal to the application floor.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "epclutch/app/report.hpp"

namespace epclutch::app::report_parts {

using json = nlohmann::ordered_json;

inline constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

//! Every sample of the report's series, for the page to redraw a zoom at full resolution
//! (report_samples.cpp): a run's times once, each series' values (times its scale) once.
class SampleStore {
 public:
  //! The id of run `run`'s times (stored on the first call).
  std::string time(std::size_t run, const std::vector<double>& t);
  //! The id of a series' values times `scale`.
  std::string series(const std::vector<double>& y, double scale);
  const nlohmann::json& blobs() const noexcept { return blobs_; }

 private:
  nlohmann::json blobs_ = nlohmann::json::object();
};
//! Every text Plotly draws (trace names, hover texts, titles) escaped as HTML entities: Plotly
//! reads its strings as pseudo-HTML (<b>, <a href>, <span style>), and a run folder's name may be
//! anything. The figures' JSON for a <script>: every '<' written \u003c.
void escape_plotly_text(json& j);
std::string script_json(const json& j);
//! The page's script that redraws each series with "meta.full" from EPCLUTCH_SAMPLES on a zoom
//! (epclutchZoom(id) per plot).
std::string zoom_script(std::size_t max_points);

//! A plot's layout: its title, the axes' titles, the legend below.
json layout(const std::string& title, const std::string& x, const std::string& y);
std::string html_escape(std::string_view s);

//! A CSV file of the product's own (steps.csv, runs.csv) whose cells may be text: its header and
//! rows as written; a row of another length than the header is left out.
struct TextTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int index(std::string_view name) const;
  //! The cell as a number (NaN where empty or not a number).
  double number(const std::vector<std::string>& row, int column) const;
};
TextTable read_text_table(const std::filesystem::path& path);

//! Each judged step of a run's steps.csv as a marker on the position plot: a circle where it met
//! the requirement, a cross where it did not, its hover text the criterion missed.
json step_markers(const std::string& run_name, std::size_t run, const TextTable& steps);
//! Each judged step of a run overlaid from its start (x: ms since the step, y: the distance to
//! its target in the direction of the step, mm: every step starts at minus its size and ends near
//! 0, an overshoot above it), `window` long or to the next step; green where it met the
//! requirement, red where not (two traces, the steps apart by gaps), the run's dash.
json step_overlays(const std::string& run_name, std::size_t run, const TextTable& steps, const std::vector<double>& t,
                   const std::vector<double>& y, double window = 0.3);
//! A dotted line at the reach time the steps are judged by, on the overlays' layout `l` (where
//! one reach time holds for every judged step).
void mark_required_reach(json& l, const TextTable& steps);
//! The "Steps" section: per run the judged steps, how many met the requirement, the failures by
//! criterion, and the failed steps (the first `rows`) with their figures.
std::string steps_section(const std::vector<std::string>& run_names, const std::vector<TextTable>& steps, std::size_t rows = 40);

//! Whether a folder is a campaign's output (runs.csv and summary.json, no trace.csv).
bool is_campaign_folder(const std::filesystem::path& dir);
//! The report of a campaign folder: per configuration the requirement's shares and the metrics'
//! percentiles, the distributions, the tornado of what drives the headline metric and scatter
//! panels of its strongest keys (sensitivity.json), the worst runs with their commands.
Report build_campaign_report(const std::filesystem::path& dir);

}  // namespace epclutch::app::report_parts
