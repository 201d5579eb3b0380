// SPDX-License-Identifier: Apache-2.0
// epclutch identify LOG.csv --method ballistic|partitioned [--partitions N] [--basis NAME] --out DIR
// epclutch identify LOG... --fit KEY,KEY,... [--bounds KEY=LOW:HIGH]... --out DIR
// Off-line estimation of the clutch load (Appendix A): fits the load weights theta to a log by
// nonlinear least squares on simulated positions; writes fit.json and trace.csv (the fitted
// simulation and the pressure estimate (A.26) beside the log). With --fit: any of the model's
// parameters from one or several logs, and model.toml with every fitted value. Either way the
// residuals are judged against the log's sensor noise, with a warning where the model does not
// explain the log.

#include <fmt/core.h>
#include <fmt/format.h>

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "run.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/scenario.hpp"

namespace epclutch::cli {
namespace {
//! The printout of a fit of --fit keys: each value with its standard error, the logs' rms, the
//! check of the model; exit 1 where it did not converge.
int print_model_fit(const app::ModelIdentifyOutput& r, bool quiet, bool shown, const std::filesystem::path& out) {
  if (shown) fmt::print(stderr, "\n");
  const auto& f = r.fit;
  if (!quiet) {
    fmt::print("identify: {} parameters from {} log{} in {} iterations, {:.2f} s -> {}\n", f.parameters.size(), r.logs.size(),
               r.logs.size() == 1 ? "" : "s", f.iterations, f.wall_time, out.string());
    for (std::size_t i = 0; i < f.parameters.size(); ++i) {
      const auto& p = f.parameters[i];
      const auto& iv = r.intervals[i];
      fmt::print("  {:<32} {:>14.6g} +- {:<10.2g} 95 % [{:.6g}, {:.6g}] ({}){}\n", p.key, p.value, p.std_error, iv.low, iv.high, iv.from,
                 p.at_bound ? "  (on its bound)" : "");
    }
    if (r.bootstrap) {
      fmt::print("  bootstrap: {} resamples of {} blocks in {:.1f} s\n", r.bootstrap->resamples, r.bootstrap->blocks, r.bootstrap->wall_time);
    }
    for (const auto& pr : r.profiles) {
      fmt::print("  profile of {}: [{:.6g}{}, {:.6g}{}] ({} points, {:.1f} s){}\n", pr.key, pr.low, pr.low_open ? " or below" : "", pr.high,
                 pr.high_open ? " or above" : "", pr.points.size(), pr.wall_time, pr.agrees ? ", agrees with the Jacobian's" : "");
    }
    fmt::print("  intervals: {}\n", r.intervals_why);
    for (std::size_t l = 0; l < r.logs.size(); ++l) fmt::print("  position rms {:.3g} mm: {}\n", 1e3 * f.position_rms[l], r.logs[l]);
    const auto& d = r.check.residuals;
    fmt::print("  residual {:.3g} mm rms, {} the sensor noise ({:.3g} mm{}), lag-1 autocorrelation {:.2f}\n", 1e3 * d.rms,
               d.noise > 0.0 ? fmt::format("{:.2f}x", d.ratio) : std::string("no"), 1e3 * d.noise, d.noise_estimated ? ", estimated" : "", d.lag1);
    for (std::size_t i = 0; i < f.parameters.size(); ++i) {
      for (std::size_t k = i + 1; k < f.parameters.size(); ++k) {
        if (std::abs(f.correlation[i][k]) > 0.95) {
          fmt::print("  {} and {} are correlated ({:+.3f}): fix one (--set) or excite more\n", f.parameters[i].key, f.parameters[k].key, f.correlation[i][k]);
        }
      }
    }
  }
  if (!r.check.warning.empty()) fmt::print(stderr, "epclutch: warning: identify: {}\n", r.check.warning);
  if (!f.converged) {
    fmt::print(stderr, "epclutch: identify: the fit did not converge ({}; Jacobian condition {:.3g}); {} holds the last iterate\n", f.report,
               f.condition, (out / "fit.json").string());
    return 1;
  }
  return 0;
}
//! KEY,KEY,... as its keys (none for "").
std::vector<std::string> split_keys(const std::string& list) {
  std::vector<std::string> keys;
  for (std::size_t at = 0; !list.empty() && at <= list.size();) {
    const auto comma = std::min(list.find(',', at), list.size());
    keys.push_back(list.substr(at, comma - at));
    at = comma + 1;
  }
  return keys;
}
}  // namespace

std::function<int()> register_identify(CLI::App& app) {
  struct Args {
    app::IdentifyOptions o;
    std::vector<std::string> logs;
    std::string theta0, lower, upper, fit, profile;
    LogArgs log;
    bool force = false, quiet = false;
    std::filesystem::path out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("identify", "Fit the clutch load weights theta to a log (Appendix A)");
  c->add_option("logs", a->logs, "LOG.csv or LOG.mat: t_s, y_m (or y_meas_m), u_supply,u_exhaust (or u); p_a_pa for the pressure errors; "
                                 "several with --fit (one parameter set, each log from its own start)")->required();
  c->add_option("--fit", a->fit, "the keys to fit, KEY,KEY,...: theta (every weight), plant.theta_N, sensor.offset_m, plant.coulomb_friction_n, "
                                 "plant.viscous_damping, plant.conductance_supply, ... (`docs/identification.md`); default: the load weights");
  c->add_option("--bounds", a->o.bounds, "KEY=LOW:HIGH, the box of a fitted key (repeatable; default: a quarter to 4 times the model's value)");
  c->add_option("--bootstrap", a->o.bootstrap, "with --fit: N resamples of a block bootstrap over the clutch sequences beside the Jacobian's intervals (e.g. 50)");
  c->add_option("--profile", a->profile, "with --fit: KEY[,KEY], the cost's profile of one or two fitted keys (the others refitted): "
                                         "the likelihood-ratio interval beside the Jacobian's; profile.csv");
  c->add_option("--sensor-noise", a->o.sensor_noise, "the log's position-sensor noise std [m] the residuals are judged against (default: estimated from the log)");
  c->add_option("--method", a->o.method, "ballistic (one run over the log) or partitioned (re-initialised from the measured position)")
      ->check(CLI::IsMember({"ballistic", "partitioned"}));
  c->add_option("--partitions", a->o.partitions, "N of the partitioned method (>= 2)");
  c->add_option("--basis", a->o.basis, "load basis: appendix-a (three splines, A.14-A.21) or thesis-ch3 (two splines, 3.5); default: the plant's");
  c->add_option("--plant", a->o.plant, "the model inside the fit: a plant preset or a scenario file, its [plant] and [valves] (default thesis-appendix-a)");
  c->add_option("-s,--set", a->o.sets, "plant.KEY=VALUE or valves.KEY=VALUE overrides of the model");
  c->add_option("--theta0", a->theta0, "start weights a,b[,c] (default: Appendix A Table 1 ballistic, or [4,5] for thesis-ch3)");
  c->add_option("--lower", a->lower, "lower bounds of the weights");
  c->add_option("--upper", a->upper, "upper bounds of the weights");
  c->add_option("--pressure-weight", a->o.pressure_weight, "> 0 adds pressure residuals (p_A,sim - p_A,log) * W [m/Pa] to the cost");
  c->add_option("--step", a->o.step, "Euler step of the simulation inside the fit [s] (default 1e-4)");
  c->add_flag("--single-stage", a->o.single_stage, "skip the coarse stage");
  c->add_flag("--fit-offset", a->o.fit_offset, "also fit a constant position-sensor offset (|b| <= 1 mm; not in the thesis)");
  add_log_options(c, a->log);
  c->add_option("-o,--out", a->out, "Output folder")->required();
  c->add_flag("-f,--force", a->force, "Replace an existing output folder");
  c->add_flag("-q,--quiet", a->quiet, "No summary");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    a->o.theta0 = parse_numbers("--theta0", a->theta0);
    a->o.lower = parse_numbers("--lower", a->lower);
    a->o.upper = parse_numbers("--upper", a->upper);
    std::vector<Log> logs;
    for (const auto& name : a->logs) logs.push_back(read_log_warned(name, a->log));
    a->o.fit = split_keys(a->fit);
    a->o.profile = split_keys(a->profile);
    if (!a->o.profile.empty() && a->o.fit.empty()) throw io::InputError("--profile", 0, 0, a->profile, "profiles a key of --fit: give --fit");
    if (a->o.fit.empty() && logs.size() > 1) a->o.fit = {"theta"};  // several logs: the weights, fitted to them all
    // on a terminal, from 2 s on: the solver's iteration and cost
    const auto start = std::chrono::steady_clock::now();
    bool shown = false;
    if (!a->quiet && ::isatty(STDERR_FILENO) != 0) {
      a->o.progress = [&](int it, double cost) {
        if (std::chrono::steady_clock::now() - start < std::chrono::seconds(2)) return true;
        shown = true;
        fmt::print(stderr, "\ridentify: iteration {} of at most {}, cost {:.6g}   ", it, identification::FitSettings{}.max_iterations, cost);
        return true;
      };
    }
    if (!a->o.fit.empty()) return print_model_fit(app::identify(logs, a->logs, a->o, a->out, a->force), a->quiet, shown, a->out);
    const auto r = app::identify(logs.front(), a->logs.front(), a->o, a->out, a->force);
    if (shown) fmt::print(stderr, "\n");
    const auto& f = r.fit;
    if (!a->quiet) {
      std::string th;
      for (int i = 0; i < r.n; ++i) {
        th += fmt::format("{}{:.5g} +- {:.2g}", i > 0 ? ", " : "", f.theta[static_cast<std::size_t>(i)], f.theta_std[static_cast<std::size_t>(i)]);
      }
      fmt::print("identify: theta = [{}]", th);
      if (a->o.fit_offset) fmt::print(", sensor offset {:.4f} +- {:.4f} mm", 1e3 * f.offset, 1e3 * f.offset_std);
      fmt::print(", position rms {:.3g} mm", 1e3 * f.position_rms);
      if (f.pressure_rms >= 0.0) {
        fmt::print(", pressure rms {:.2f} kPa simulated / {:.2f} kPa (A.26)", 1e-3 * f.pressure_rms, 1e-3 * f.pressure_rms_a26);
      }
      fmt::print(", {} iterations in {:.2f} s -> {}\n", f.iterations, f.wall_time, a->out.string());
    }
    if (!r.check.warning.empty()) fmt::print(stderr, "epclutch: warning: identify: {}\n", r.check.warning);
    if (!f.converged) {
      fmt::print(stderr, "epclutch: identify: the fit did not converge ({}; Jacobian condition {:.3g}); {} holds the last iterate\n",
                 f.report, f.condition, (a->out / "fit.json").string());
      return 1;
    }
    return 0;
  };
}

}  // namespace epclutch::cli
