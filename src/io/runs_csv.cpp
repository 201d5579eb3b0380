// SPDX-License-Identifier: Apache-2.0
// runs.csv: a campaign's table of runs, written and read back (campaign --resume).
#include "epclutch/io/runs_csv.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string_view>

#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/sim/sampler.hpp"

namespace epclutch::io {

namespace {

std::string number_text(double v) { return fmt::format("{}", v); }

}  // namespace

std::vector<std::string> metric_columns(const std::vector<CampaignRow>& rows) {
  std::vector<std::string> names;
  std::map<std::string, bool> seen;
  for (const auto& row : rows) {
    for (const auto& [name, v] : row.metrics) {
      if (seen.emplace(name, true).second) names.push_back(name);
    }
  }
  return names;
}

bool row_before(const CampaignRow& a, const CampaignRow& b) noexcept { return a.run != b.run ? a.run < b.run : a.config < b.config; }

std::string runs_csv(const Campaign& c, std::vector<CampaignRow> rows) {
  std::sort(rows.begin(), rows.end(), row_before);
  const auto metrics = metric_columns(rows);
  std::string out = "run,configuration,seed";
  for (const auto& v : c.value_columns()) out += "," + csv_field(v);
  out += ",status,reason";
  for (const auto& m : metrics) out += "," + csv_field(m);
  out += "\n";
  for (const auto& r : rows) {
    out += fmt::format("{},{},{}", r.run, csv_field(c.configurations.at(static_cast<std::size_t>(r.config)).name), r.seed);
    for (const auto& v : r.values) {
      for (double x : v) out += "," + number_text(x);
    }
    out += "," + r.status + "," + csv_field(r.reason);
    // a row's metrics come in the columns' order (the columns are their first-seen union): one
    // walk, with a search only where a row differs
    std::size_t j = 0;
    for (const auto& m : metrics) {
      out += ",";
      if (j < r.metrics.size() && r.metrics[j].first == m) {
        out += number_text(r.metrics[j++].second);
      } else if (const double* v = r.metric(m)) {
        out += number_text(*v);
      }
    }
    out += "\n";
  }
  return out;
}

std::vector<CampaignRow> parse_runs_csv(const Campaign& c, const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(file, 1, 0, "", "empty: not the runs.csv of a campaign");
  std::vector<std::string_view> cells;
  std::string scratch;
  split_csv_line(line, cells, scratch);
  const std::vector<std::string> header(cells.begin(), cells.end());
  const auto values = c.value_columns();
  const std::size_t fixed = 3 + values.size() + 2;
  bool ok = header.size() >= fixed && header[0] == "run" && header[1] == "configuration" && header[2] == "seed";
  for (std::size_t i = 0; ok && i < values.size(); ++i) ok = header[3 + i] == values[i];
  ok = ok && header[3 + values.size()] == "status" && header[4 + values.size()] == "reason";
  if (!ok) throw InputError(file, 1, 0, "", "its columns are not this campaign's ([vary] keys differ): resume only the campaign that wrote it");
  std::vector<CampaignRow> rows;
  long ln = 1;
  std::vector<char> seen(static_cast<std::size_t>(c.runs) * c.configurations.size(), 0);
  while (std::getline(in, line)) {
    ++ln;
    if (line.empty()) continue;
    split_csv_line(line, cells, scratch);
    const std::vector<std::string> f(cells.begin(), cells.end());
    auto bad = [&](const std::string& why) { throw InputError(file, ln, 0, "", why + ": resume only the campaign that wrote it, as it wrote it"); };
    if (f.size() != header.size()) bad(fmt::format("{} fields where the header has {}", f.size(), header.size()));
    CampaignRow r;
    char* end = nullptr;
    r.run = std::strtol(f[0].c_str(), &end, 10);
    if (f[0].empty() || *end != '\0' || r.run < 0 || r.run >= c.runs) bad("run \"" + echo(f[0]) + "\" is not a run of this campaign");
    r.config = -1;
    for (std::size_t k = 0; k < c.configurations.size(); ++k) {
      if (c.configurations[k].name == f[1]) r.config = static_cast<int>(k);
    }
    if (r.config < 0) bad("configuration \"" + echo(f[1]) + "\" is not one of this campaign's");
    r.seed = std::strtoull(f[2].c_str(), &end, 10);
    if (r.seed != c.run_seed(r.run)) bad("the seed of run " + std::to_string(r.run) + " is not this campaign's (another seed)");
    auto& s = seen[static_cast<std::size_t>(r.run) * c.configurations.size() + static_cast<std::size_t>(r.config)];
    if (s != 0) bad("run " + std::to_string(r.run) + " of \"" + f[1] + "\" appears twice");
    s = 1;
    // the sampled values are the campaign's own (sampled again: the same numbers)
    r.values = sim::sample_run(c.vary, c.seed, r.run);
    std::size_t col = 3;
    for (const auto& v : r.values) {
      for (double x : v) {
        if (f[col] != number_text(x)) bad("the sampled values of run " + std::to_string(r.run) + " are not this campaign's");
        ++col;
      }
    }
    r.status = f[col];
    r.reason = f[col + 1];
    if (r.status != "ok" && r.status != "failed") bad("status \"" + echo(r.status) + "\" is neither ok nor failed");
    for (std::size_t k = fixed; k < header.size(); ++k) {
      if (f[k].empty()) continue;
      const double v = std::strtod(f[k].c_str(), &end);
      if (*end != '\0') bad("\"" + echo(f[k]) + "\" in column " + header[k] + " is not a number");
      r.metrics.emplace_back(header[k], v);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace epclutch::io
