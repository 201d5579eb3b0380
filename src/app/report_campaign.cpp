// SPDX-License-Identifier: Apache-2.0
// The report of a campaign folder (report_parts.hpp): `epclutch report CAMPAIGN_DIR --out FILE`.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cctype>

#include "epclutch/app/compare.hpp"
#include "epclutch/io/errors.hpp"
#include "report_parts.hpp"

namespace epclutch::app::report_parts {

namespace fs = std::filesystem;

namespace {
//! The metrics whose distributions the report draws, and the sensitivity's headline metric: the
//! first of kHeadline that the sensitivity has (as python3 -m epclutch.plot ranks).
constexpr const char* kDistributions[] = {"floor_ratio", "steps_meeting_requirement", "valve_openings_per_step", "mean_abs_pressure_error_pa"};
constexpr const char* kHeadline[] = {"floor_ratio", "steps_meeting_requirement", "engagement_steps_meeting_requirement", "mean_abs_position_error_m",
                                     "valve_openings_per_step", "failed"};
constexpr const char* kPercentiles[] = {"floor_ratio", "mean_abs_position_error_m", "valve_openings_per_step", "mean_abs_pressure_error_pa"};

json read_json(const fs::path& p) {
  json j = json::parse(read_text(p), nullptr, false);
  if (j.is_discarded()) throw io::InputError(p.string(), 0, 0, "", "is not JSON: not a campaign's output");
  return j;
}

std::string number_or_dash(const json& v, double scale = 1.0, const char* unit = "") {
  return v.is_number() ? metric_text(scale * v.get<double>()) + unit : std::string("-");
}
}  // namespace

bool is_campaign_folder(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && fs::exists(dir / "runs.csv", ec) && fs::exists(dir / "summary.json", ec) && !fs::exists(dir / "trace.csv", ec);
}

Report build_campaign_report(const fs::path& dir) {
  const json summary = read_json(dir / "summary.json");
  if (!summary.contains("configurations") || !summary["configurations"].is_array()) {
    throw io::InputError((dir / "summary.json").string(), 0, 0, "configurations", "missing: not a campaign's summary");
  }
  std::error_code ec;
  const json sens = fs::exists(dir / "sensitivity.json", ec) ? read_json(dir / "sensitivity.json") : json::object();
  const TextTable runs = read_text_table(dir / "runs.csv");
  const int conf_col = runs.index("configuration"), status_col = runs.index("status");
  Report rep;
  const std::string campaign = summary.value("campaign", dir.string());
  rep.title = fmt::format("epclutch report: campaign {} ({} runs x {} configurations{})", campaign, summary.value("runs", 0L),
                          summary["configurations"].size(), summary.value("complete", true) ? "" : ", stopped");
  std::string body = "<h2>Configurations</h2>\n<table id=\"configurations\"><tr><th>configuration</th><th>runs</th><th>failed</th>"
                     "<th>lost track</th><th>steps meeting the requirement</th><th>runs meeting it on every step</th>";
  for (const char* m : kPercentiles) body += fmt::format("<th>{} P5 / P50 / P95</th>", m);
  body += "</tr>\n";
  for (const auto& c : summary["configurations"]) {
    body += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>", html_escape(c.value("name", "")),
                        c.value("runs", 0L), c.value("failed", 0L), c.value("lost_track", 0L), number_or_dash(c.value("steps_meeting_requirement", json())),
                        number_or_dash(c.value("runs_meeting_requirement", json())));
    for (const char* m : kPercentiles) {
      const json& s = c.contains("metrics") && c["metrics"].contains(m) ? c["metrics"][m] : json();
      body += s.is_object() ? fmt::format("<td>{} / {} / {}</td>", number_or_dash(s.value("p5", json())), number_or_dash(s.value("p50", json())),
                                          number_or_dash(s.value("p95", json())))
                            : std::string("<td>-</td>");
    }
    body += "</tr>\n";
  }
  body += "</table>\n";
  // the worst runs and what they have in common
  for (const auto& c : summary["configurations"]) {
    const std::string name = c.value("name", "");
    if (c.contains("worst") && c["worst"].is_array() && !c["worst"].empty()) {
      body += "<h3>Worst runs of " + html_escape(name) + " (by floor ratio)</h3>\n<table class=\"worst\"><tr><th>run</th><th>floor ratio</th><th>command</th></tr>\n";
      for (const auto& w : c["worst"]) {
        body += fmt::format("<tr><td>{}</td><td>{}</td><td><code>{}</code></td></tr>\n", w.value("run", 0L), number_or_dash(w.value("floor_ratio", json())),
                            html_escape(w.value("command", "")));
      }
      body += "</table>\n";
    }
    if (c.contains("worst_in_common") && c["worst_in_common"].is_array() && !c["worst_in_common"].empty()) {
      body += "<p>What they have in common (the mean percentile of their values in the fleet; 0.5: like any run): ";
      std::string items;
      for (const auto& w : c["worst_in_common"]) {
        items += fmt::format("{}{} at {:.2f} (their mean {}, the fleet's {})", items.empty() ? "" : "; ", html_escape(w.value("key", "")),
                             w.value("mean_percentile", 0.5), number_or_dash(w.value("worst_mean", json())), number_or_dash(w.value("fleet_mean", json())));
      }
      body += items + "</p>\n";
    }
  }
  rep.body = std::move(body);
  auto figure = [&](const std::string& id, const std::string& title, json data, json lay) {
    if (data.empty()) return;
    rep.figures.push_back({id, title});
    rep.specs[id] = {{"data", std::move(data)}, {"layout", std::move(lay)}};
  };
  // the distributions, one histogram per configuration
  std::vector<std::string> names;
  for (const auto& c : summary["configurations"]) names.push_back(c.value("name", ""));
  for (const char* metric : kDistributions) {
    const int col = runs.index(metric);
    if (col < 0 || conf_col < 0) continue;
    json data = json::array();
    for (std::size_t k = 0; k < names.size(); ++k) {
      json xs = json::array();
      for (const auto& row : runs.rows) {
        const double v = runs.number(row, col);
        if (row[static_cast<std::size_t>(conf_col)] == names[k] && (status_col < 0 || row[static_cast<std::size_t>(status_col)] == "ok") && std::isfinite(v)) {
          xs.push_back(v);
        }
      }
      if (xs.empty()) continue;
      data.push_back({{"type", "histogram"}, {"name", names[k]}, {"x", std::move(xs)}, {"opacity", 0.6}, {"marker", {{"color", kColours[k % 8]}}}});
    }
    json lay = layout(std::string(metric) + " over the runs that finished", metric, "runs");
    lay["barmode"] = "overlay";
    figure(std::string("dist-") + metric, std::string("Distribution of ") + metric, std::move(data), std::move(lay));
  }
  // what drives the headline metric: a tornado per configuration and the strongest keys run by run
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (!sens.contains(names[k]) || !sens[names[k]].is_object()) continue;
    const json& by_metric = sens[names[k]];
    const char* metric = nullptr;
    for (const char* m : kHeadline) {
      if (by_metric.contains(m) && by_metric[m].is_array() && !by_metric[m].empty()) {
        metric = m;
        break;
      }
    }
    if (metric == nullptr) continue;
    const json& keys = by_metric[metric];
    std::string id = names[k];  // an element id: letters, digits, _ and - only
    for (char& ch : id) {
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-') ch = '_';
    }
    json ks = json::array(), rho = json::array(), text = json::array();
    for (auto it = keys.rbegin(); it != keys.rend(); ++it) {  // the strongest on top
      ks.push_back(it->value("key", ""));
      rho.push_back(it->value("rank_correlation", 0.0));
      const json share = it->value("variance_share", json());
      text.push_back(share.is_number() ? fmt::format("variance share {:.2f}", share.get<double>()) : std::string());
    }
    json lay = layout(fmt::format("{}: what drives {} (Spearman's rank correlation)", names[k], metric), "rank correlation", "");
    lay["xaxis"]["range"] = {-1.0, 1.0};
    lay["margin"]["l"] = 220;
    lay["height"] = std::max(260, 60 + 28 * static_cast<int>(keys.size()));
    figure("tornado-" + id, names[k] + ": what drives " + metric,
           json::array({{{"type", "bar"}, {"orientation", "h"}, {"x", rho}, {"y", ks}, {"text", text}, {"marker", {{"color", kColours[k % 8]}}}}}),
           std::move(lay));
    const int mcol = runs.index(metric);
    for (std::size_t i = 0; i < keys.size() && i < 3; ++i) {
      const std::string key = keys[i].value("key", "");
      const int kcol = runs.index(key);
      if (kcol < 0 || mcol < 0) continue;
      json xs = json::array(), ys = json::array(), bx = json::array(), by = json::array();
      for (const auto& row : runs.rows) {
        if (conf_col >= 0 && row[static_cast<std::size_t>(conf_col)] != names[k]) continue;
        const double x = runs.number(row, kcol), y = runs.number(row, mcol);
        if (std::isfinite(x) && std::isfinite(y)) {
          xs.push_back(x);
          ys.push_back(y);
        }
      }
      for (const auto& b : keys[i].value("bins", json::array())) {
        bx.push_back(0.5 * (b.value("low", 0.0) + b.value("high", 0.0)));
        by.push_back(b.value("mean", 0.0));
      }
      figure(fmt::format("scatter-{}-{}", id, i), fmt::format("{}: {} against {}", names[k], metric, key),
             json::array({{{"type", "scatter"}, {"mode", "markers"}, {"name", "runs"}, {"x", xs}, {"y", ys},
                           {"marker", {{"size", 4}, {"opacity", 0.6}, {"color", kColours[k % 8]}}}},
                          {{"type", "scatter"}, {"mode", "lines+markers"}, {"name", "binned mean"}, {"x", bx}, {"y", by}, {"line", {{"color", "#000"}}}}}),
             layout(fmt::format("{}: {} against {} (rho = {:+.2f})", names[k], metric, key, keys[i].value("rank_correlation", 0.0)), key, metric));
    }
  }
  return rep;
}

}  // namespace epclutch::app::report_parts
