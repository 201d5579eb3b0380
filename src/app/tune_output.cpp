// The files of `epclutch tune` (app/tune.hpp): history.csv, summary.json, best.toml, tune.toml.
#include <fmt/core.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "epclutch/app/tune.hpp"
#include "epclutch/io/csv.hpp"

namespace epclutch::app {

namespace {
std::string num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }

nlohmann::ordered_json nullable(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); }

nlohmann::ordered_json figures_json(const io::TuneSpec& spec, const FleetFigures& f) {
  nlohmann::ordered_json c = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < spec.constraints.size() && i < f.constraints.size(); ++i) c[spec.constraints[i].text()] = nullable(f.constraints[i]);
  return {{"objective", nullable(f.objective)}, {"constraints", c}, {"runs", f.runs}, {"failed", f.failed}, {"feasible", f.feasible}};
}

//! The VALUE of KEY=VALUE.
std::string value_of(const std::string& kv) { return kv.substr(kv.find('=') + 1); }
}  // namespace

std::string tune_history_csv(const io::TuneSpec& spec, const TuneResult& r) {
  std::string out = "evaluation";
  for (const auto& p : spec.parameters) out += "," + io::csv_field(p.key);
  out += "," + io::csv_field(spec.objective.text());
  for (const auto& c : spec.constraints) out += "," + io::csv_field(c.lhs.text());
  out += ",failed_runs,feasible,cached\n";
  for (const auto& e : r.history) {
    out += std::to_string(e.index);
    for (const auto& s : e.sets) out += "," + io::csv_field(value_of(s));
    out += "," + num(e.figures.objective);
    for (double v : e.figures.constraints) out += "," + num(v);
    out += fmt::format(",{},{},{}\n", e.figures.failed, e.figures.feasible ? 1 : 0, e.cached ? 1 : 0);
  }
  return out;
}

std::string tune_summary_json(const io::TuneSpec& spec, const TuneResult& r) {
  nlohmann::ordered_json j;
  j["tune"] = spec.file;
  j["campaign"] = spec.campaign.string();
  j["configuration"] = r.configuration;
  j["objective"] = spec.objective.text();
  j["sense"] = spec.maximize ? "maximize" : "minimize";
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
    nlohmann::ordered_json params = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < spec.parameters.size(); ++i) params[spec.parameters[i].key] = value_of(b.sets[i]);
    j["best"] = {{"evaluation", b.index}, {"parameters", params}, {"tuning", figures_json(spec, r.best_tuning)}, {"holdout", figures_json(spec, r.best_holdout)}};
  } else {
    j["best"] = nullptr;
    j["infeasible"] = r.infeasible;
  }
  j["default"] = {{"tuning", figures_json(spec, r.default_tuning)}, {"holdout", figures_json(spec, r.default_holdout)}};
  j["wall_time_s"] = r.wall_time;
  j["optimizer_share_of_wall_time"] = r.wall_time > 0.0 ? std::max(0.0, r.wall_time - r.evaluation_time) / r.wall_time : 0.0;
  j["complete"] = true;
  return j.dump(2) + "\n";
}

void write_tune(const io::TuneSpec& spec, const TuneResult& r, io::OutputDir& out) {
  io::write_text_file(out.path() / "history.csv", tune_history_csv(spec, r));
  io::write_text_file(out.path() / "summary.json", tune_summary_json(spec, r));
  io::write_text_file(out.path() / "tune.toml", spec.text);
  if (!r.best_scenario.empty()) {
    io::write_text_file(out.path() / "best.toml", "# The tuned configuration \"" + r.configuration + "\" with the best values of " + spec.file +
                                                      ": `epclutch simulate` runs it.\n" + r.best_scenario);
  }
  out.commit();
}

}  // namespace epclutch::app
