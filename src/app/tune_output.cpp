// SPDX-License-Identifier: Apache-2.0
// The files of `epclutch tune` (app/tune.hpp): history.csv, summary.json, best.toml, tune.toml.
#include <fmt/core.h>

#include <cmath>
#include <cstdlib>
#include <string_view>
#include <nlohmann/json.hpp>

#include "epclutch/app/compare.hpp"
#include "epclutch/app/tune.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::app {

using io::InputError;

namespace {
//! The VALUE of KEY=VALUE.
std::string value_of(const std::string& kv) { return kv.substr(kv.find('=') + 1); }

std::string num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }

nlohmann::ordered_json nullable(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); }

nlohmann::ordered_json figures_json(const io::TuneSpec& spec, const FleetFigures& f) {
  if (f.runs == 0) return nullptr;  // not run (a stopped tuning, a Pareto point beyond those run on the holdout fleet)
  nlohmann::ordered_json c = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < spec.constraints.size() && i < f.constraints.size(); ++i) c[spec.constraints[i].text()] = nullable(f.constraints[i]);
  nlohmann::ordered_json j = {{"objective", nullable(f.objective())}};
  if (spec.objectives.size() > 1) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < spec.objectives.size() && i < f.objectives.size(); ++i) o[spec.objectives[i].stat.text()] = nullable(f.objectives[i]);
    j["objectives"] = o;
  }
  j["constraints"] = c;
  j["runs"] = f.runs;
  j["failed"] = f.failed;
  j["feasible"] = f.feasible;
  return j;
}

nlohmann::ordered_json parameters_json(const io::TuneSpec& spec, const TuneEvaluation& e) {
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) params[spec.parameters[i].key] = value_of(e.sets[i]);
  return params;
}

//! The header of history.csv and pareto.csv: evaluation, the parameters, the objectives, the constraints.
std::string columns(const io::TuneSpec& spec) {
  std::string out = "evaluation";
  for (const auto& p : spec.parameters) out += "," + io::csv_field(p.key);
  for (const auto& o : spec.objectives) out += "," + io::csv_field(o.stat.text());
  for (const auto& c : spec.constraints) out += "," + io::csv_field(c.lhs.text());
  return out;
}
std::string cells(const TuneEvaluation& e, const FleetFigures& f) {
  std::string out = std::to_string(e.index);
  for (const auto& s : e.sets) out += "," + io::csv_field(value_of(s));
  for (double v : f.objectives) out += "," + num(v);
  for (double v : f.constraints) out += "," + num(v);
  return out;
}

}  // namespace

std::string tune_history_csv(const io::TuneSpec& spec, const TuneResult& r) {
  std::string out = columns(spec) + ",failed_runs,feasible,cached\n";
  for (const auto& e : r.history) out += cells(e, e.figures) + fmt::format(",{},{},{}\n", e.figures.failed, e.figures.feasible ? 1 : 0, e.cached ? 1 : 0);
  return out;
}

std::string tune_pareto_csv(const io::TuneSpec& spec, const TuneResult& r) {
  std::string out = columns(spec);
  for (const auto& o : spec.objectives) out += "," + io::csv_field("holdout " + o.stat.text());
  out += ",holdout_feasible\n";
  for (std::size_t k = 0; k < r.pareto.size(); ++k) {
    const auto& e = r.history[static_cast<std::size_t>(r.pareto[k])];
    out += cells(e, e.figures);
    const FleetFigures* h = k < r.pareto_holdout.size() && r.pareto_holdout[k].runs > 0 ? &r.pareto_holdout[k] : nullptr;
    for (std::size_t i = 0; i < spec.objectives.size(); ++i) out += "," + (h != nullptr ? num(h->objectives[i]) : std::string());
    out += "," + (h != nullptr ? std::string(h->feasible ? "1" : "0") : std::string()) + "\n";
  }
  return out;
}

std::vector<TuneEvaluation> parse_tune_history(const io::TuneSpec& spec, const std::string& text, const std::string& file) {
  const std::string header = columns(spec) + ",failed_runs,feasible,cached";
  std::vector<TuneEvaluation> out;
  std::vector<std::string_view> cells;
  std::string scratch;
  std::size_t at = 0;
  long line = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view row(text.data() + at, end - at);
    at = end + 1;
    ++line;
    if (line == 1) {
      if (row != header) throw InputError(file, 1, 0, "", "is not the history of this tune file (its columns differ)");
      continue;
    }
    if (row.empty()) continue;
    io::split_csv_line(row, cells, scratch);
    const std::size_t p = spec.parameters.size(), o = spec.objectives.size(), c = spec.constraints.size();
    if (cells.size() != 1 + p + o + c + 3) throw InputError(file, line, 0, "", "has " + std::to_string(cells.size()) + " cells, not the header's");
    auto number = [&](std::string_view cell) {
      if (cell.empty()) return std::nan("");
      char* stop = nullptr;
      const std::string v(cell);
      const double x = std::strtod(v.c_str(), &stop);
      if (stop == v.c_str() || *stop != '\0') throw InputError(file, line, 0, "", "\"" + v + "\" is not a number");
      return x;
    };
    TuneEvaluation e;
    e.index = static_cast<long>(number(cells[0]));
    if (e.index != static_cast<long>(out.size())) throw InputError(file, line, 0, "evaluation", "the evaluations must run 0, 1, ...");
    for (std::size_t i = 0; i < p; ++i) e.sets.push_back(spec.parameters[i].key + "=" + std::string(cells[1 + i]));
    for (std::size_t i = 0; i < o; ++i) e.figures.objectives.push_back(number(cells[1 + p + i]));
    for (std::size_t i = 0; i < c; ++i) e.figures.constraints.push_back(number(cells[1 + p + o + i]));
    e.figures.failed = static_cast<long>(number(cells[1 + p + o + c]));
    e.figures.feasible = cells[2 + p + o + c] == "1";
    e.cached = cells[3 + p + o + c] == "1";
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<TuneEvaluation> resumed_tune_history(const io::TuneSpec& spec, const std::filesystem::path& out) {
  std::error_code ec;
  const auto summary = out / "summary.json";
  const auto history = out / "history.csv";
  if (!std::filesystem::exists(summary, ec) || !std::filesystem::exists(history, ec)) {
    throw InputError("--resume", 0, 0, out.string(), "holds no tuning to resume (no summary.json and history.csv)");
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text(summary));
  } catch (const nlohmann::json::exception&) {
    throw InputError(summary.string(), 0, 0, "", "is not a tuning's summary (not JSON)");
  }
  if (!j.contains("fingerprint") || !j["fingerprint"].is_string() || j["fingerprint"].get<std::string>() != spec.fingerprint()) {
    throw InputError("--resume", 0, 0, out.string(),
                     "holds another tuning (its tune file, --set, runs, seed or budget differ): resume it with what started it, or "
                     "start this one in a new folder");
  }
  return parse_tune_history(spec, read_text(history), history.string());
}

std::string tune_summary_json(const io::TuneSpec& spec, const TuneResult& r) {
  nlohmann::ordered_json j;
  j["tune"] = spec.file;
  j["campaign"] = spec.campaign.string();
  j["configuration"] = r.configuration;
  j["objective"] = spec.objectives.front().stat.text();
  j["sense"] = spec.objectives.front().maximize ? "maximize" : "minimize";
  if (spec.objectives.size() > 1) {
    nlohmann::ordered_json obs = nlohmann::ordered_json::array();
    for (const auto& o : spec.objectives) obs.push_back({{"objective", o.stat.text()}, {"sense", o.maximize ? "maximize" : "minimize"}});
    j["objectives"] = obs;
  }
  nlohmann::ordered_json cons = nlohmann::ordered_json::array();
  for (const auto& c : spec.constraints) cons.push_back(c.text());
  j["constraints"] = cons;
  j["method"] = spec.method;
  j["budget"] = spec.budget;
  j["evaluations"] = r.history.size();
  j["runs"] = r.runs;
  j["seed"] = r.seed;
  j["holdout_seed"] = r.holdout_seed;
  if (r.best >= 0) {
    const auto& b = r.history[static_cast<std::size_t>(r.best)];
    j["best"] = {{"evaluation", b.index}, {"parameters", parameters_json(spec, b)}, {"tuning", figures_json(spec, r.best_tuning)},
                 {"holdout", figures_json(spec, r.best_holdout)}};
  } else {
    j["best"] = nullptr;
    if (r.complete) j["infeasible"] = r.infeasible;
  }
  if (spec.objectives.size() > 1) {
    nlohmann::ordered_json front = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < r.pareto.size(); ++k) {
      const auto& e = r.history[static_cast<std::size_t>(r.pareto[k])];
      front.push_back({{"evaluation", e.index}, {"parameters", parameters_json(spec, e)}, {"tuning", figures_json(spec, e.figures)},
                       {"holdout", k < r.pareto_holdout.size() ? figures_json(spec, r.pareto_holdout[k]) : nullptr}});
    }
    j["pareto"] = front;
  }
  j["default"] = r.complete ? nlohmann::ordered_json{{"tuning", figures_json(spec, r.default_tuning)}, {"holdout", figures_json(spec, r.default_holdout)}}
                           : nlohmann::ordered_json(nullptr);
  j["wall_time_s"] = r.wall_time;
  j["optimizer_share_of_wall_time"] = r.wall_time > 0.0 ? std::max(0.0, r.wall_time - r.evaluation_time) / r.wall_time : 0.0;
  j["complete"] = r.complete;
  j["fingerprint"] = spec.fingerprint();
  return j.dump(2) + "\n";
}

void write_tune(const io::TuneSpec& spec, const TuneResult& r, io::OutputDir& out) {
  io::write_text_file(out.path() / "history.csv", tune_history_csv(spec, r));
  io::write_text_file(out.path() / "summary.json", tune_summary_json(spec, r));
  io::write_text_file(out.path() / "tune.toml", spec.text);
  if (spec.objectives.size() > 1) io::write_text_file(out.path() / "pareto.csv", tune_pareto_csv(spec, r));
  if (!r.best_scenario.empty()) {
    io::write_text_file(out.path() / "best.toml", "# The tuned configuration \"" + r.configuration + "\" with the best values of " + spec.file +
                                                      ": `epclutch simulate` runs it.\n" + r.best_scenario);
  }
  out.commit();
}

}  // namespace epclutch::app
