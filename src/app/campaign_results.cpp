// A campaign's results: runs.csv (written and read back, for --resume), the worst runs, and the
// summary (summary.json and the text the CLI prints).
#include "epclutch/app/campaign.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/sim/metrics.hpp"

namespace epclutch::app {

using io::InputError;

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string number_text(double v) { return fmt::format("{}", v); }

//! Every metric name any row has, first seen in run order.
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

//! Splits one CSV line (quotes as runs_csv writes them).
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        f.back() += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        f.back() += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      f.emplace_back();
    } else {
      f.back() += ch;
    }
  }
  return f;
}

const double* metric(const CampaignRow& r, const std::string& name) {
  for (const auto& [k, v] : r.metrics) {
    if (k == name) return &v;
  }
  return nullptr;
}

//! The linear-interpolation percentile of sorted values (numpy's default).
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

std::string runs_csv(const io::Campaign& c, std::vector<CampaignRow> rows) {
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
      } else if (const double* v = metric(r, m)) {
        out += number_text(*v);
      }
    }
    out += "\n";
  }
  return out;
}

std::vector<CampaignRow> parse_runs_csv(const io::Campaign& c, const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(file, 1, 0, "", "empty: not the runs.csv of a campaign");
  const auto header = split_csv(line);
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
    const auto f = split_csv(line);
    auto bad = [&](const std::string& why) { throw InputError(file, ln, 0, "", why + ": resume only the campaign that wrote it, as it wrote it"); };
    if (f.size() != header.size()) bad(fmt::format("{} fields where the header has {}", f.size(), header.size()));
    CampaignRow r;
    char* end = nullptr;
    r.run = std::strtol(f[0].c_str(), &end, 10);
    if (f[0].empty() || *end != '\0' || r.run < 0 || r.run >= c.runs) bad("run \"" + io::echo(f[0]) + "\" is not a run of this campaign");
    r.config = -1;
    for (std::size_t k = 0; k < c.configurations.size(); ++k) {
      if (c.configurations[k].name == f[1]) r.config = static_cast<int>(k);
    }
    if (r.config < 0) bad("configuration \"" + io::echo(f[1]) + "\" is not one of this campaign's");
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
    if (r.status != "ok" && r.status != "failed") bad("status \"" + io::echo(r.status) + "\" is neither ok nor failed");
    for (std::size_t k = fixed; k < header.size(); ++k) {
      if (f[k].empty()) continue;
      const double v = std::strtod(f[k].c_str(), &end);
      if (*end != '\0') bad("\"" + io::echo(f[k]) + "\" in column " + header[k] + " is not a number");
      r.metrics.emplace_back(header[k], v);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<const CampaignRow*> worst_rows(const std::vector<CampaignRow>& rows, int config, int n) {
  std::vector<std::pair<double, const CampaignRow*>> v;
  for (const auto& r : rows) {
    if (r.config != config || r.status != "ok") continue;
    const double* x = metric(r, "floor_ratio");
    if (x == nullptr) x = metric(r, "mean_abs_position_error_m");
    if (x != nullptr) v.emplace_back(*x, &r);
  }
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<const CampaignRow*> out;
  for (std::size_t i = 0; i < v.size() && static_cast<int>(i) < n; ++i) out.push_back(v[i].second);
  return out;
}

bool lost_track(const CampaignRow& r) {
  const double* fr = metric(r, "floor_ratio");
  const double* loss = metric(r, "longest_estimate_loss_s");
  return (fr != nullptr && !(*fr <= kLostFloorRatio)) || (loss != nullptr && *loss >= kLostEstimateTime);
}

std::string summary_json(const io::Campaign& c, const std::vector<CampaignRow>& rows, bool complete, int worst, double wall_time) {
  nlohmann::ordered_json j;
  j["campaign"] = c.file;
  j["runs"] = c.runs;
  j["seed"] = c.seed;
  j["complete"] = complete;
  j["tasks_done"] = rows.size();
  j["tasks"] = c.runs * static_cast<long>(c.configurations.size());
  j["fingerprint"] = c.fingerprint();
  j["wall_time_s"] = wall_time;
  nlohmann::ordered_json confs = nlohmann::ordered_json::array();
  const auto columns = metric_columns(rows);
  for (std::size_t k = 0; k < c.configurations.size(); ++k) {
    const auto& conf = c.configurations[k];
    nlohmann::ordered_json cj;
    cj["name"] = conf.name;
    cj["base"] = conf.base.string();
    cj["set"] = conf.sets;
    long done = 0, failed = 0, meeting = 0, with_steps = 0, lost = 0;
    double steps_share = 0.0, steps_share_finished = 0.0;
    long steps_runs = 0, steps_finished = 0;
    nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
    nlohmann::ordered_json failed_runs = nlohmann::ordered_json::array();
    nlohmann::ordered_json lost_runs = nlohmann::ordered_json::array();
    for (const auto& r : rows) {
      if (r.config != static_cast<int>(k)) continue;
      ++done;
      // the share of engagement steps meeting 2.2.1: a failed run, or one that lost track,
      // meets none (the headline); the finished runs' own figure beside it
      const double* steps = metric(r, "engagement_steps_meeting_requirement");
      if (r.status == "ok" && steps != nullptr) {
        steps_share_finished += *steps;
        ++steps_finished;
      }
      const bool is_lost = r.status == "ok" && lost_track(r);
      if (r.status != "ok" || steps != nullptr) {
        steps_share += (r.status == "ok" && !is_lost && steps != nullptr) ? *steps : 0.0;
        ++steps_runs;
      }
      if (is_lost) {
        ++lost;
        if (lost_runs.size() < 20) {
          const double* fr = metric(r, "floor_ratio");
          const double* loss = metric(r, "longest_estimate_loss_s");
          lost_runs.push_back({{"run", r.run}, {"floor_ratio", fr != nullptr ? nlohmann::ordered_json(*fr) : nlohmann::ordered_json(nullptr)},
                               {"longest_estimate_loss_s", loss != nullptr ? nlohmann::ordered_json(*loss) : nlohmann::ordered_json(0.0)},
                               {"command", c.reproduce_command(static_cast<int>(k), r.run, r.values, fmt::format("run-{}-{}", conf.name, r.run))}});
        }
      }
      if (r.status != "ok") {
        ++failed;
        reasons[r.reason] = reasons.value(r.reason, 0L) + 1;
        if (failed_runs.size() < 20) {
          failed_runs.push_back({{"run", r.run}, {"reason", r.reason},
                                 {"command", c.reproduce_command(static_cast<int>(k), r.run, r.values, fmt::format("run-{}-{}", conf.name, r.run))}});
        }
        ++with_steps;  // a failed run meets nothing
        continue;
      }
      if (const double* share = metric(r, "engagement_steps_meeting_requirement")) {
        ++with_steps;
        if (*share >= 1.0 && !is_lost) ++meeting;
      }
    }
    cj["runs"] = done;
    cj["finished"] = done - failed;
    cj["failed"] = failed;
    cj["lost_track"] = lost;
    cj["failures_by_reason"] = reasons;
    const auto share_or_null = [](double sum, long n) { return n > 0 ? nlohmann::ordered_json(sum / static_cast<double>(n)) : nlohmann::ordered_json(nullptr); };
    cj["engagement_steps_meeting_2_2_1"] = share_or_null(steps_share, steps_runs);
    cj["engagement_steps_meeting_2_2_1_finished_only"] = share_or_null(steps_share_finished, steps_finished);
    if (with_steps > 0) {
      cj["share_meeting_2_2_1_on_every_engagement_step"] = static_cast<double>(meeting) / static_cast<double>(with_steps);
    } else {
      cj["share_meeting_2_2_1_on_every_engagement_step"] = nullptr;
    }
    // every metric's values over the finished runs, in one pass over the rows
    std::map<std::string, std::vector<double>> values;
    for (const auto& r : rows) {
      if (r.config != static_cast<int>(k) || r.status != "ok") continue;
      for (const auto& [name, x] : r.metrics) values[name].push_back(x);
    }
    nlohmann::ordered_json mj = nlohmann::ordered_json::object();
    for (const auto& name : columns) {
      const auto it = values.find(name);
      if (it == values.end()) continue;
      auto& v = it->second;
      std::sort(v.begin(), v.end());
      double sum = 0.0;
      for (double x : v) sum += x;
      mj[name] = {{"mean", sum / static_cast<double>(v.size())}, {"min", v.front()}, {"p5", percentile(v, 0.05)}, {"p50", percentile(v, 0.5)},
                  {"p95", percentile(v, 0.95)}, {"max", v.back()}, {"n", v.size()}};
    }
    cj["metrics"] = mj;
    nlohmann::ordered_json wj = nlohmann::ordered_json::array();
    for (const CampaignRow* r : worst_rows(rows, static_cast<int>(k), worst)) {
      const double* fr = metric(*r, "floor_ratio");
      wj.push_back({{"run", r->run},
                    {"seed", r->seed},
                    {"floor_ratio", fr != nullptr ? nlohmann::ordered_json(*fr) : nlohmann::ordered_json(nullptr)},
                    {"values", c.value_overrides(r->values)},
                    {"command", c.reproduce_command(static_cast<int>(k), r->run, r->values, fmt::format("run-{}-{}", conf.name, r->run))}});
    }
    cj["worst"] = wj;
    cj["failed_runs"] = failed_runs;
    cj["lost_runs"] = lost_runs;
    confs.push_back(cj);
  }
  j["configurations"] = confs;
  return j.dump(2) + "\n";
}

std::string summary_text(const io::Campaign& c, const std::vector<CampaignRow>& rows) {
  std::string out;
  for (std::size_t k = 0; k < c.configurations.size(); ++k) {
    long done = 0, failed = 0, lost = 0, with_steps = 0;
    double meeting = 0.0;
    std::vector<double> fr, op;
    for (const auto& r : rows) {
      if (r.config != static_cast<int>(k)) continue;
      ++done;
      if (r.status != "ok") {
        ++failed;
        ++with_steps;
        continue;
      }
      const bool is_lost = lost_track(r);
      lost += is_lost ? 1 : 0;
      if (const double* s = metric(r, "engagement_steps_meeting_requirement")) {
        ++with_steps;
        meeting += is_lost ? 0.0 : *s;
      }
      if (const double* x = metric(r, "floor_ratio")) fr.push_back(*x);
      if (const double* x = metric(r, "valve_openings_per_step")) op.push_back(*x);
    }
    std::sort(fr.begin(), fr.end());
    std::sort(op.begin(), op.end());
    out += fmt::format("  {:<14} {} runs, {} failed, {} lost track", c.configurations[k].name, done, failed, lost);
    if (with_steps > 0) out += fmt::format("; engagement steps meeting 2.2.1: {:.1f} %", 100.0 * meeting / static_cast<double>(with_steps));
    if (!fr.empty()) out += fmt::format("; floor ratio P50 {:.3f}, P95 {:.3f}", percentile(fr, 0.5), percentile(fr, 0.95));
    if (!op.empty()) out += fmt::format("; openings per step P50 {:.2f}, P95 {:.2f}", percentile(op, 0.5), percentile(op, 0.95));
    out += "\n";
  }
  return out;
}

void write_campaign(const CampaignRunner& r, const std::vector<CampaignRow>& rows, bool complete, int keep_traces, double wall_time,
                    io::OutputDir& out) {
  const io::Campaign& c = r.campaign();
  io::write_text_file(out.path() / "runs.csv", runs_csv(c, rows));
  io::write_text_file(out.path() / "summary.json", summary_json(c, rows, complete, std::max(keep_traces, 5), wall_time));
  io::write_text_file(out.path() / "campaign.toml", c.text);
  if (complete && keep_traces > 0) {
    const auto nc = static_cast<long>(c.configurations.size());
    for (std::size_t k = 0; k < c.configurations.size(); ++k) {
      for (const CampaignRow* w : worst_rows(rows, static_cast<int>(k), keep_traces)) {
        const io::Scenario s = r.scenario(w->run * nc + static_cast<long>(k));
        const sim::SimulationResult res = sim::simulate(s.config, {}, sim::Recording::Trace);
        const auto dir = out.path() / "worst" / fmt::format("{}-run-{}", c.configurations[k].name, w->run);
        std::filesystem::create_directories(dir);
        write_run_files(s, res, dir, true);
      }
    }
  }
  out.commit();
}

}  // namespace epclutch::app
