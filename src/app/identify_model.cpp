// SPDX-License-Identifier: Apache-2.0
// `epclutch identify LOG... --fit KEY,...`: any of the actuator's parameters from one or several
// logs (identification/model_fit.hpp), the residuals' check of the model, and its files.
#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "identify_parts.hpp"

namespace epclutch::app {

using io::InputError;

namespace {
//! The keys `check_model` weighs when the model does not explain a log: what most often differs
//! between a clutch and its model.
const std::vector<std::string> kCandidates = {"plant.coulomb_friction_n", "plant.viscous_damping", "plant.conductance_exhaust",
                                              "plant.conductance_supply", "plant.conductance_restriction", "plant.supply_pressure_pa",
                                              "plant.temperature_k", "sensor.offset_m", "valves.supply_delay_s", "valves.exhaust_delay_s"};

//! A key's share of the residuals a candidate must explain to be suggested.
constexpr double kSuggestShare = 0.05;

std::string fit_keys_text() {
  std::string out;
  for (const auto& k : identification::fit_keys()) out += (out.empty() ? "" : ", ") + std::string(k.key);
  return out;
}

//! --fit's keys, "theta" expanded to the basis's weights, each known, none twice.
std::vector<std::string> fit_list(const std::vector<std::string>& fit, int weights, bool offset) {
  std::vector<std::string> keys;
  for (const auto& entry : fit) {
    std::vector<std::string> names;
    if (entry == "theta") {
      for (int i = 1; i <= weights; ++i) names.push_back(fmt::format("plant.theta_{}", i));
    } else {
      names.push_back(entry);
    }
    for (const auto& k : names) {
      if (!identification::fit_key(k)) throw InputError("--fit", 0, 0, k, "not a key the fit can move; one of theta, " + fit_keys_text());
      if (std::find(keys.begin(), keys.end(), k) != keys.end()) throw InputError("--fit", 0, 0, k, "given twice");
      keys.push_back(k);
    }
  }
  if (offset && std::find(keys.begin(), keys.end(), "sensor.offset_m") == keys.end()) keys.push_back("sensor.offset_m");
  if (keys.empty()) throw InputError("--fit", 0, 0, "", "give the keys to fit, e.g. --fit theta,plant.coulomb_friction_n");
  if (keys.size() > 8) throw InputError("--fit", 0, 0, keys[8], "at most 8 keys are fitted at once");
  return keys;
}

//! --bounds KEY=LOW:HIGH onto the parameters.
void apply_bounds(const std::vector<std::string>& bounds, std::vector<identification::FitParameter>& params) {
  for (const auto& b : bounds) {
    const auto eq = b.find('='), colon = b.find(':', eq == std::string::npos ? 0 : eq);
    if (eq == std::string::npos || colon == std::string::npos) throw InputError("--bounds", 0, 0, b, "expected KEY=LOW:HIGH");
    const std::string key = b.substr(0, eq);
    auto it = std::find_if(params.begin(), params.end(), [&](const auto& p) { return p.key == key || (key == "theta" && p.key.rfind("plant.theta_", 0) == 0); });
    if (it == params.end()) throw InputError("--bounds", 0, 0, key, "is not a fitted key (--fit)");
    char* end = nullptr;
    const std::string lo = b.substr(eq + 1, colon - eq - 1), hi = b.substr(colon + 1);
    const double low = std::strtod(lo.c_str(), &end);
    const bool low_ok = end != lo.c_str() && *end == '\0';
    const double high = std::strtod(hi.c_str(), &end);
    const bool high_ok = end != hi.c_str() && *end == '\0';
    if (!low_ok || !high_ok || !std::isfinite(low) || !std::isfinite(high)) throw InputError("--bounds", 0, 0, key, "\"" + b + "\": LOW and HIGH must be numbers");
    if (!(low < high)) throw InputError("--bounds", 0, 0, key, fmt::format("the box [{}, {}] is empty", low, high));
    for (auto& p : params) {
      if (p.key != key && !(key == "theta" && p.key.rfind("plant.theta_", 0) == 0)) continue;
      p.lower = low;
      p.upper = high;
      if (!(p.start >= low && p.start <= high)) {
        throw InputError("--bounds", 0, 0, p.key, fmt::format("the start {} (the model's value; --set it) lies outside [{}, {}]", p.start, low, high));
      }
    }
  }
}
}  // namespace

void identify_parts::check_step(double step, const Log& log) {
  if (!(step > 0.0) || !(step <= log.period * (1 + 1e-12))) {
    throw InputError("--step", 0, 0, fmt::format("{}", step), "must be > 0 and at most the log's period");
  }
  // each row is integrated in whole steps: a step that does not divide the period would integrate
  // every row for round(period / step) steps, the wrong length of time
  if (const double ratio = log.period / step; std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
    throw InputError("--step", 0, 0, fmt::format("{}", step),
                     fmt::format("must divide the log's period {:g} s (period / step = {:.6g}), e.g. {:g}", log.period, ratio,
                                 log.period / std::max(1.0, std::ceil(ratio))));
  }
}

ModelCheck identify_parts::check_model(const std::vector<double>& residuals, const std::vector<std::size_t>& starts, const std::vector<Log>& logs,
                                       double given, const plant::PlantParams& fitted, const plant::ValveSetParams& valves,
                                       const std::vector<std::string>& fitted_keys, double offset, double step, const std::string& fit_option) {
  ModelCheck c;
  double noise = given;
  if (!(given > 0.0)) {
    double ss = 0.0;
    std::size_t rows = 0;
    for (const auto& log : logs) {
      const double s = identification::sensor_noise_of(log.y);
      ss += s * s * static_cast<double>(log.y.size());
      rows += log.y.size();
    }
    noise = rows > 0 ? std::sqrt(ss / static_cast<double>(rows)) : 0.0;
  }
  c.residuals = identification::diagnose_residuals(residuals, starts, noise, !(given > 0.0));
  if (c.residuals.explained) return c;
  c.missing = identification::rank_missing(fitted, valves, logs, fitted_keys, offset, kCandidates, step);
  std::string add;
  int n = 0;
  for (const auto& m : c.missing) {
    if (m.share < kSuggestShare || n == 2) break;
    add += "," + m.key;
    ++n;
  }
  const auto& d = c.residuals;
  c.warning = noise > 0.0 ? fmt::format("the model does not explain the log: the residual is {:.1f}x the sensor noise ({:.3g} mm rms against {:.3g} mm{}) "
                                        "and autocorrelated (lag 1: {:.2f}, Ljung-Box p = {:.2g})",
                                        d.ratio, 1e3 * d.rms, 1e3 * noise, d.noise_estimated ? " estimated from the log" : "", d.lag1, d.p_value)
                          : fmt::format("the model does not explain the log: the residual ({:.3g} mm rms) is autocorrelated (lag 1: {:.2f}, "
                                        "Ljung-Box p = {:.2g}) and the log shows no sensor noise to weigh it against",
                                        1e3 * d.rms, d.lag1, d.p_value);
  if (!add.empty()) {
    c.warning += "; the model misses something: try --fit " + fit_option + add;
  } else {
    c.warning += "; no parameter weighed explains it (the load basis or the valves' duty thresholds may be wrong)";
  }
  return c;
}

void identify_parts::add_check(Record& j, const ModelCheck& c) {
  const auto& d = c.residuals;
  j.emplace_back("residual_rms_m", Value{d.rms});
  j.emplace_back("sensor_noise_m", Value{d.noise});
  j.emplace_back("sensor_noise_estimated", Value{d.noise_estimated});
  j.emplace_back("residual_to_noise", d.noise > 0.0 ? Value{d.ratio} : Value{});
  j.emplace_back("residual_lag1_autocorrelation", Value{d.lag1});
  j.emplace_back("ljung_box", Value{d.ljung_box});
  j.emplace_back("ljung_box_lags", Value{static_cast<long>(d.lags)});
  j.emplace_back("ljung_box_p", Value{d.p_value});
  j.emplace_back("model_explains_log", Value{d.explained});
  j.emplace_back("warning", c.warning.empty() ? Value{} : Value{c.warning});
  std::vector<Record> missing;
  for (const auto& m : c.missing) missing.push_back({{"key", {m.key}}, {"share_of_residual", {m.share}}});
  j.emplace_back("suggested_keys", Value{missing});
}

ModelIdentifyOutput identify_model(const std::vector<Log>& logs, const std::vector<std::string>& names, const IdentifyOptions& o) {
  if (logs.empty()) throw InputError("identify", 0, 0, "", "give one or more logs");
  if (o.method != "ballistic" || o.partitions > 1) throw InputError("--method", 0, 0, o.method, "--fit fits by the ballistic method (each log from its start)");
  for (const auto& [name, given] : {std::pair<const char*, bool>{"--theta0", !o.theta0.empty()}, {"--lower", !o.lower.empty()}, {"--upper", !o.upper.empty()},
                                    {"--pressure-weight", o.pressure_weight > 0.0}, {"--single-stage", o.single_stage}}) {
    if (given) throw InputError(name, 0, 0, "", "applies to the load fit without --fit (with --fit: --set plant.theta=[...] for the start, --bounds for the box)");
  }
  if (!(o.sensor_noise >= 0.0) || !std::isfinite(o.sensor_noise)) throw InputError("--sensor-noise", 0, 0, fmt::format("{}", o.sensor_noise), "must be a number >= 0 [m]");
  if (o.bootstrap < 0 || o.bootstrap == 1 || o.bootstrap > 10000) throw InputError("--bootstrap", 0, 0, std::to_string(o.bootstrap), "resamples: 0 (none) or 2 to 10000");
  Scenario sc = actuator_scenario(o.plant, o.sets);
  plant::PlantParams model = sc.config.plant;
  if (!o.basis.empty()) throw InputError("--basis", 0, 0, o.basis, "with --fit the basis is the model's: --set plant.load_basis=... instead");
  // the keys and their boxes first, then the logs
  const int weights = model.load.basis.kind() == physics::LoadBasisKind::Exponential ? 0 : model.load.basis.size();
  const auto keys = fit_list(o.fit, weights, o.fit_offset);
  identification::ModelFitSettings s;
  for (const auto& k : keys) {
    if (k.rfind("plant.theta_", 0) == 0 && k.back() - '0' > weights) {
      throw InputError("--fit", 0, 0, k, fmt::format("the load basis {} has {} weights", model.load.basis.name(), weights));
    }
    s.parameters.push_back(identification::default_parameter(model, sc.config.valves, k));
  }
  apply_bounds(o.bounds, s.parameters);
  if (o.profile.size() > 2) throw InputError("--profile", 0, 0, o.profile[2], "at most two keys are profiled at once");
  for (std::size_t i = 0; i < o.profile.size(); ++i) {
    const auto& k = o.profile[i];
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) throw InputError("--profile", 0, 0, k, "is not a fitted key (--fit)");
    if (i == 1 && o.profile[0] == k) throw InputError("--profile", 0, 0, k, "given twice");
  }
  for (std::size_t l = 0; l < logs.size(); ++l) {
    io::check_log_plausible(logs[l], names[l], &model);
    identify_parts::check_step(o.step, logs[l]);
    if (const std::string why = identification::check_log(logs[l], model); !why.empty()) throw InputError(names[l], 0, 0, "", why);
  }
  s.step = o.step;
  s.sensor_noise = o.sensor_noise;
  s.progress = o.progress;
  s.threads = 2;
  ModelIdentifyOutput r;
  r.logs = names;
  try {
    r.fit = identification::fit_model(model, sc.config.valves, logs, s);
  } catch (const std::invalid_argument& e) {
    throw InputError("--fit", 0, 0, "", e.what());
  }
  if (o.bootstrap > 0 && !r.fit.stopped) {
    identification::BootstrapSettings b;
    b.resamples = o.bootstrap;
    r.bootstrap = identification::bootstrap(model, sc.config.valves, logs, s, r.fit, b);
  }
  if (!o.profile.empty() && !r.fit.stopped) {
    identification::ProfileSettings ps;
    ps.keys = o.profile;
    r.profiles = identification::profile(model, sc.config.valves, logs, s, r.fit, ps);
  }
  const auto& f = r.fit;
  plant::PlantParams fitted = model;
  plant::ValveSetParams fitted_valves = sc.config.valves;
  double offset = 0.0;
  for (const auto& p : f.parameters) {
    identification::set_model_value(fitted, fitted_valves, p.key, p.value);
    if (p.key == "sensor.offset_m") offset = p.value;
  }
  std::vector<double> residuals;
  std::vector<std::size_t> starts;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    starts.push_back(residuals.size());
    for (std::size_t k = 0; k < logs[l].y.size(); ++k) residuals.push_back(f.y_sim[l][k] - (logs[l].y[k] - offset));
  }
  std::string option;
  for (const auto& k : keys) option += (option.empty() ? "" : ",") + k;
  r.check = identify_parts::check_model(residuals, starts, logs, o.sensor_noise, fitted, fitted_valves, keys, offset, o.step, option);

  // fit.json
  Record& j = r.record;
  identify_parts::add_parameters(j, r);
  identify_parts::add_check(j, r.check);
  std::vector<Record> per_log;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    per_log.push_back({{"log", {names[l]}}, {"samples", {static_cast<long>(logs[l].t.size())}}, {"position_rms_m", {f.position_rms[l]}}});
  }
  j.emplace_back("logs", Value{per_log});
  j.emplace_back("jacobian_condition", Value{f.condition});
  j.emplace_back("iterations", Value{static_cast<long>(f.iterations)});
  j.emplace_back("converged", Value{f.converged});
  j.emplace_back("cost", Value{f.cost});
  j.emplace_back("wall_time_s", Value{f.wall_time});
  j.emplace_back("plant", Value{o.plant});
  j.emplace_back("step_s", Value{o.step});
  j.emplace_back("solver_report", Value{f.report});
  r.load = identify_parts::load_band_csv(model, fitted, r);
  sc.config.plant = fitted;
  sc.config.valves = fitted_valves;
  std::string what = "The model of this fit (--plant " + o.plant + "), with the fitted";
  for (const auto& p : f.parameters) {
    if (p.key != "sensor.offset_m") what += " " + p.key;
  }
  r.model = actuator_text(sc, what + (offset != 0.0 ? fmt::format(" (and a sensor offset of {:.4g} mm, not a plant key)", 1e3 * offset) : std::string()));
  return r;
}

void write_identify_model(const ModelIdentifyOutput& r, const std::vector<Log>& logs, OutputDir& out) {
  io::write_text_file(out.path() / "fit.json", to_json(r.record) + "\n");
  io::write_text_file(out.path() / "model.toml", r.model);
  if (!r.profiles.empty()) io::write_text_file(out.path() / "profile.csv", identify_parts::profile_csv(r.profiles));
  if (!r.load.empty()) io::write_text_file(out.path() / "load.csv", r.load);
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const auto path = out.path() / (logs.size() == 1 ? std::string("trace.csv") : fmt::format("trace-{}.csv", l + 1));
    std::ofstream f(path, std::ios::binary);
    const auto& log = logs[l];
    f << "t_s,y_meas_m,y_sim_m,p_a_sim_pa" << (log.p_a.empty() ? "" : ",p_a_meas_pa") << '\n';
    fmt::memory_buffer line;
    for (std::size_t k = 0; k < log.t.size(); ++k) {
      line.clear();
      fmt::format_to(std::back_inserter(line), "{},{},{},{}", log.t[k], log.y[k], r.fit.y_sim[l][k], r.fit.p_a_sim[l][k]);
      if (!log.p_a.empty()) fmt::format_to(std::back_inserter(line), ",{}", log.p_a[k]);
      line.push_back('\n');
      f.write(line.data(), static_cast<std::streamsize>(line.size()));
    }
    f.close();
    if (!f) throw io::SimulationFailure("cannot write " + path.string() + ": " + std::strerror(errno) + "; nothing was kept");
  }
  out.commit();
}

ModelIdentifyOutput identify(const std::vector<Log>& logs, const std::vector<std::string>& names, const IdentifyOptions& o,
                             const std::optional<std::filesystem::path>& out, bool force) {
  std::optional<OutputDir> dir;
  std::vector<std::filesystem::path> inputs(names.begin(), names.end());
  inputs.emplace_back(o.plant);
  if (out) dir.emplace(*out, force, inputs);
  ModelIdentifyOutput r = identify_model(logs, names, o);
  if (dir && !r.fit.stopped) write_identify_model(r, logs, *dir);
  return r;
}

}  // namespace epclutch::app
