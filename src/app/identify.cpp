// SPDX-License-Identifier: Apache-2.0
// `epclutch identify`: the off-line fit of the load (Appendix A) over a log, and its files.
#include "epclutch/app/commands.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/plant/presets.hpp"
#include "identify_parts.hpp"

namespace epclutch::app {

using namespace io;

namespace {
void set_weights(const char* option, const std::vector<double>& v, int n, std::array<double, 4>& dst) {
  if (static_cast<int>(v.size()) != n) {
    std::string text;
    for (std::size_t i = 0; i < v.size(); ++i) text += (i > 0 ? "," : "") + fmt::format("{}", v[i]);
    throw InputError(option, 0, 0, text, fmt::format("the basis has {} weights, {} were given", n, v.size()));
  }
  for (int i = 0; i < n; ++i) {
    const double x = v[static_cast<std::size_t>(i)];
    if (!std::isfinite(x)) throw InputError(option, 0, 0, fmt::format("{}", x), "weights must be finite");
    dst[static_cast<std::size_t>(i)] = x;
  }
}
}  // namespace

IdentifyOutput identify_log(const Log& log, const std::string& log_name, const IdentifyOptions& o) {
  if (o.method != "ballistic" && o.method != "partitioned") {
    throw InputError("--method", 0, 0, o.method, "expected ballistic or partitioned");
  }
  const bool partitioned = o.method == "partitioned";
  if (partitioned && o.partitions < 2) {
    throw InputError("--partitions", 0, 0, std::to_string(o.partitions), "the partitioned method needs --partitions N with N >= 2");
  }
  if (!partitioned && o.partitions > 1) {
    throw InputError("--partitions", 0, 0, std::to_string(o.partitions), "--partitions applies to --method partitioned only");
  }
  if (!(o.pressure_weight >= 0.0) || !std::isfinite(o.pressure_weight)) {
    throw InputError("--pressure-weight", 0, 0, fmt::format("{}", o.pressure_weight), "must be a finite number >= 0");
  }
  // the model of the fit: the plant preset or scenario file's actuator with the overrides
  Scenario sc = actuator_scenario(o.plant, o.sets);
  plant::PlantParams model = sc.config.plant;
  check_log_plausible(log, log_name, &model);  // the period before the step is compared with it
  if (partitioned && static_cast<std::size_t>(o.partitions) * 10 > log.t.size()) {
    throw InputError("--partitions", 0, 0, std::to_string(o.partitions),
                     fmt::format("{} partitions of a {}-row log leave fewer than 10 rows each", o.partitions, log.t.size()));
  }
  identify_parts::check_step(o.step, log);
  if (!(o.sensor_noise >= 0.0) || !std::isfinite(o.sensor_noise)) throw InputError("--sensor-noise", 0, 0, fmt::format("{}", o.sensor_noise), "must be a number >= 0 [m]");
  if (!o.basis.empty()) {
    const auto kind = physics::LoadBasis::kind_of(o.basis);
    if (!kind || *kind == physics::LoadBasisKind::Exponential) {
      throw InputError("--basis", 0, 0, o.basis, "expected appendix-a or thesis-ch3 (the exponential load has no weights to fit)");
    }
    model.load.basis = *kind == physics::LoadBasisKind::AppendixA ? physics::LoadBasis::appendix_a() : physics::LoadBasis::thesis_ch3();
  }
  if (model.load.basis.kind() == physics::LoadBasisKind::Exponential) {
    throw InputError("--basis", 0, 0, "exponential", "the exponential load has no weights to fit: choose appendix-a or thesis-ch3");
  }
  IdentifyOutput r;
  const int n = model.load.basis.size();
  r.n = n;
  identification::FitSettings s = identification::default_settings(model.load.basis);
  if (!o.theta0.empty()) set_weights("--theta0", o.theta0, n, s.theta0);
  if (!o.lower.empty()) set_weights("--lower", o.lower, n, s.lower);
  if (!o.upper.empty()) set_weights("--upper", o.upper, n, s.upper);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!(s.lower[k] < s.upper[k])) {
      throw InputError("--lower", 0, 0, fmt::format("{}", s.lower[k]), fmt::format("the lower bound of theta_{} is not below its upper bound", i + 1));
    }
  }
  s.method = partitioned ? identification::Method::Partitioned : identification::Method::Ballistic;
  s.partitions = partitioned ? o.partitions : 1;
  s.pressure_weight = o.pressure_weight;
  s.step = o.step;
  s.two_stage = !o.single_stage;
  s.fit_offset = o.fit_offset;
  s.progress = o.progress;
  if (const std::string why = identification::check_log(log, model); !why.empty()) throw InputError(log_name, 0, 0, "", why);
  if (s.pressure_weight > 0.0 && log.p_a.empty()) {
    throw InputError("--pressure-weight", 0, 0, fmt::format("{}", s.pressure_weight), log_name + " has no p_a_pa column to fit pressures to");
  }
  try {
    r.fit = identification::fit_load(model, sc.config.valves, log, s);
  } catch (const std::invalid_argument& e) {
    throw InputError(log_name, 0, 0, "", e.what());
  }
  const auto& f = r.fit;
  auto first_n = [n](const std::array<double, 4>& v) { return std::vector<double>(v.begin(), v.begin() + n); };
  auto number_or_null = [](double v) { return v >= 0.0 ? Value{v} : Value{}; };
  Record& j = r.record;
  auto add = [&j](const char* k, Value v) { j.emplace_back(k, std::move(v)); };
  add("theta", {first_n(f.theta)});
  add("method", {o.method});
  add("partitions", {static_cast<long>(s.partitions)});
  add("position_error", {f.position_error});
  add("pressure_error", number_or_null(f.pressure_error));
  add("iterations", {static_cast<long>(f.iterations)});
  add("wall_time_s", {f.wall_time});
  add("theta_std", {first_n(f.theta_std)});
  add("converged", {f.converged});
  add("fit_offset", {s.fit_offset});
  add("offset_m", {f.offset});
  if (s.fit_offset) add("offset_std_m", {f.offset_std});
  add("basis", {std::string(model.load.basis.name())});
  add("plant", {o.plant});
  add("log", {log_name});
  add("samples", {static_cast<long>(log.t.size())});
  add("position_rms_m", {f.position_rms});
  add("pressure_rms_pa", number_or_null(f.pressure_rms));
  add("pressure_error_a26", number_or_null(f.pressure_error_a26));
  add("pressure_rms_a26_pa", number_or_null(f.pressure_rms_a26));
  add("jacobian_condition", {f.condition});
  add("cost", {f.cost});
  add("two_stage", {s.two_stage});
  if (s.two_stage) {
    add("theta_coarse", {first_n(f.theta_coarse)});
    add("regressor_condition", {f.regressor_condition});
  }
  add("start", {f.start});
  add("theta_start", {first_n(f.theta_start)});
  add("step_s", {s.step});
  add("pressure_weight", {s.pressure_weight});
  add("theta0", {first_n(s.theta0)});
  add("solver_report", {f.report});
  // what the residuals say about the model: the load alone may not explain the log
  {
    std::vector<double> residuals(log.y.size());
    for (std::size_t k = 0; k < log.y.size(); ++k) residuals[k] = f.y_sim[k] - (log.y[k] - f.offset);
    plant::PlantParams fitted = model;
    std::copy(f.theta.begin(), f.theta.begin() + n, fitted.load.theta.begin());
    std::vector<std::string> keys;
    for (int i = 1; i <= n; ++i) keys.push_back(fmt::format("plant.theta_{}", i));
    if (s.fit_offset) keys.push_back("sensor.offset_m");
    r.check = identify_parts::check_model(residuals, {0}, {log}, o.sensor_noise, fitted, sc.config.valves, keys, f.offset, s.step,
                                          s.fit_offset ? "theta,sensor.offset_m" : "theta");
    identify_parts::add_check(j, r.check);
  }
  sc.config.plant.load = model.load;  // the fitted basis and weights
  std::copy(f.theta.begin(), f.theta.begin() + n, sc.config.plant.load.theta.begin());
  r.model = actuator_text(sc, "The model of this fit (--plant " + o.plant + "), its load weights theta the fitted ones");
  return r;
}

IdentifyOutput identify(const Log& log, const std::string& log_name, const IdentifyOptions& o, const std::optional<std::filesystem::path>& out,
                        bool force) {
  std::optional<OutputDir> dir;
  if (out) dir.emplace(*out, force, std::vector<std::filesystem::path>{log_name, o.plant});
  IdentifyOutput r = identify_log(log, log_name, o);
  if (dir && !r.fit.stopped) write_identify(r, log, *dir);
  return r;
}

void write_identify(const IdentifyOutput& r, const Log& log, const std::filesystem::path& target, bool force) {
  OutputDir out(target, force);
  write_identify(r, log, out);
}

void write_identify(const IdentifyOutput& r, const Log& log, OutputDir& out) {
  {
    write_text_file(out.path() / "fit.json", to_json(r.record) + "\n");
  }
  if (!r.model.empty()) write_text_file(out.path() / "model.toml", r.model);
  {
    std::ofstream f(out.path() / "trace.csv", std::ios::binary);
    f << "t_s,y_meas_m,y_sim_m,p_a_sim_pa,p_a_est_pa" << (log.p_a.empty() ? "" : ",p_a_meas_pa") << '\n';
    fmt::memory_buffer line;
    for (std::size_t k = 0; k < log.t.size(); ++k) {
      line.clear();
      fmt::format_to(std::back_inserter(line), "{},{},{},{},{}", log.t[k], log.y[k], r.fit.y_sim[k], r.fit.p_a_sim[k], r.fit.p_a_est[k]);
      if (!log.p_a.empty()) fmt::format_to(std::back_inserter(line), ",{}", log.p_a[k]);
      line.push_back('\n');
      f.write(line.data(), static_cast<std::streamsize>(line.size()));
    }
    f.close();
    if (!f) throw SimulationFailure("cannot write " + (out.path() / "trace.csv").string() + ": " + std::strerror(errno) + "; nothing was kept");
  }
  out.commit();
}
}  // namespace epclutch::app
