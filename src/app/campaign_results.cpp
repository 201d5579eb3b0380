// SPDX-License-Identifier: Apache-2.0
// A campaign's results: the worst runs and the summary (summary.json and the text the CLI
// prints); runs.csv is io's (io/runs_csv.hpp).
#include "epclutch/app/campaign.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "epclutch/app/commands.hpp"
#include "epclutch/app/sensitivity.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/sim/metrics.hpp"

namespace epclutch::app {

using io::InputError;

double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

std::vector<const CampaignRow*> worst_rows(const std::vector<CampaignRow>& rows, int config, int n) {
  std::vector<std::pair<double, const CampaignRow*>> v;
  for (const auto& r : rows) {
    if (r.config != config || r.status != "ok") continue;
    const double* x = r.metric("floor_ratio");
    if (x == nullptr) x = r.metric("mean_abs_position_error_m");
    if (x != nullptr) v.emplace_back(*x, &r);
  }
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<const CampaignRow*> out;
  for (std::size_t i = 0; i < v.size() && static_cast<int>(i) < n; ++i) out.push_back(v[i].second);
  return out;
}

bool lost_track(const CampaignRow& r) {
  const double* fr = r.metric("floor_ratio");
  const double* loss = r.metric("longest_estimate_loss_s");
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
  const auto columns = io::metric_columns(rows);
  for (std::size_t k = 0; k < c.configurations.size(); ++k) {
    const auto& conf = c.configurations[k];
    nlohmann::ordered_json cj;
    cj["name"] = conf.name;
    cj["base"] = conf.base.string();
    cj["set"] = conf.sets;
    long done = 0, failed = 0, meeting = 0, with_steps = 0, lost = 0;
    double steps_share = 0.0, steps_share_finished = 0.0;
    // the scenario's own requirement ([requirements]; 2.2.1 by default): a failed or lost run meets none
    double judged_share = 0.0;
    long judged_runs = 0, runs_met = 0, runs_judged = 0;
    long steps_runs = 0, steps_finished = 0;
    nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
    nlohmann::ordered_json failed_runs = nlohmann::ordered_json::array();
    nlohmann::ordered_json lost_runs = nlohmann::ordered_json::array();
    for (const auto& r : rows) {
      if (r.config != static_cast<int>(k)) continue;
      ++done;
      // the share of engagement steps meeting 2.2.1: a failed run, or one that lost track,
      // meets none (the headline); the finished runs' own figure beside it
      const double* steps = r.metric("engagement_steps_meeting_requirement");
      if (r.status == "ok" && steps != nullptr) {
        steps_share_finished += *steps;
        ++steps_finished;
      }
      const bool is_lost = r.status == "ok" && lost_track(r);
      if (const double* share = r.metric("steps_meeting_requirement"); r.status != "ok" || share != nullptr) {
        judged_share += (r.status == "ok" && !is_lost && share != nullptr) ? *share : 0.0;
        ++judged_runs;
      }
      if (const double* met = r.metric("requirement_met"); r.status != "ok" || met != nullptr) {
        runs_met += (r.status == "ok" && !is_lost && met != nullptr && *met >= 1.0) ? 1 : 0;
        ++runs_judged;
      }
      if (r.status != "ok" || steps != nullptr) {
        steps_share += (r.status == "ok" && !is_lost && steps != nullptr) ? *steps : 0.0;
        ++steps_runs;
      }
      if (is_lost) {
        ++lost;
        if (lost_runs.size() < 20) {
          const double* fr = r.metric("floor_ratio");
          const double* loss = r.metric("longest_estimate_loss_s");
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
      if (const double* share = r.metric("engagement_steps_meeting_requirement")) {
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
    cj["steps_meeting_requirement"] = share_or_null(judged_share, judged_runs);
    cj["runs_meeting_requirement"] = share_or_null(static_cast<double>(runs_met), runs_judged);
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
      const double* fr = r->metric("floor_ratio");
      wj.push_back({{"run", r->run},
                    {"seed", r->seed},
                    {"floor_ratio", fr != nullptr ? nlohmann::ordered_json(*fr) : nlohmann::ordered_json(nullptr)},
                    {"values", c.value_overrides(r->values)},
                    {"command", c.reproduce_command(static_cast<int>(k), r->run, r->values, fmt::format("run-{}-{}", conf.name, r->run))}});
    }
    cj["worst"] = wj;
    // what drives each metric (the full bins: sensitivity.json), what the worst runs share
    nlohmann::ordered_json sj = nlohmann::ordered_json::object();
    for (const auto& ms : sensitivities(c, rows, static_cast<int>(k))) {
      nlohmann::ordered_json keys = nlohmann::ordered_json::array();
      for (const auto& ks : ms.keys) {
        keys.push_back({{"key", ks.key},
                        {"rank_correlation", ks.rank_correlation},
                        {"variance_share", ks.variance_share >= 0.0 ? nlohmann::ordered_json(ks.variance_share) : nlohmann::ordered_json(nullptr)}});
      }
      sj[ms.metric] = keys;
    }
    cj["sensitivity"] = sj;
    nlohmann::ordered_json common = nlohmann::ordered_json::array();
    for (const auto& w : worst_in_common(c, rows, static_cast<int>(k), worst_rows(rows, static_cast<int>(k), worst))) {
      common.push_back({{"key", w.key}, {"mean_percentile", w.mean_percentile}, {"worst_mean", w.worst_mean}, {"fleet_mean", w.fleet_mean}});
    }
    cj["worst_in_common"] = common;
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
      if (const double* s = r.metric("engagement_steps_meeting_requirement")) {
        ++with_steps;
        meeting += is_lost ? 0.0 : *s;
      }
      if (const double* x = r.metric("floor_ratio")) fr.push_back(*x);
      if (const double* x = r.metric("valve_openings_per_step")) op.push_back(*x);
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

std::string sensitivity_json(const io::Campaign& c, const std::vector<CampaignRow>& rows) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < c.configurations.size(); ++k) {
    nlohmann::ordered_json cj = nlohmann::ordered_json::object();
    for (const auto& ms : sensitivities(c, rows, static_cast<int>(k))) {
      nlohmann::ordered_json keys = nlohmann::ordered_json::array();
      for (const auto& ks : ms.keys) {
        nlohmann::ordered_json bins = nlohmann::ordered_json::array();
        for (const auto& b : ks.bins) bins.push_back({{"low", b.low}, {"high", b.high}, {"mean", b.mean}, {"n", b.n}});
        keys.push_back({{"key", ks.key},
                        {"rank_correlation", ks.rank_correlation},
                        {"variance_share", ks.variance_share >= 0.0 ? nlohmann::ordered_json(ks.variance_share) : nlohmann::ordered_json(nullptr)},
                        {"n", ks.n},
                        {"bins", bins}});
      }
      cj[ms.metric] = keys;
    }
    j[c.configurations[k].name] = cj;
  }
  return j.dump(1) + "\n";
}

void write_campaign(const CampaignRunner& r, const std::vector<CampaignRow>& rows, bool complete, int keep_traces, double wall_time,
                    io::OutputDir& out) {
  const io::Campaign& c = r.campaign();
  io::write_text_file(out.path() / "runs.csv", runs_csv(c, rows));
  io::write_text_file(out.path() / "summary.json", summary_json(c, rows, complete, std::max(keep_traces, 5), wall_time));
  io::write_text_file(out.path() / "campaign.toml", c.text);
  io::write_text_file(out.path() / "sensitivity.json", sensitivity_json(c, rows));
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
