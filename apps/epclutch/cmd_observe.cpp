// SPDX-License-Identifier: Apache-2.0
// epclutch observe LOG.csv --observer KIND [--set observer.KEY=VALUE]... [--window T0,T1] --out DIR
// Runs an observer of Chapter 5 or a Kalman filter over a log; writes trace.csv (estimates), metrics.json and the
// fully resolved observer settings observer.toml.

#include <fmt/core.h>
#include <unistd.h>

#include <charconv>
#include <fstream>
#include <memory>

#include "commands.hpp"
#include "run.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"

namespace epclutch::cli {

std::function<int()> register_observe(CLI::App& app) {
  struct Args {
    std::string file, kind, window, plant;
    std::vector<std::string> sets;
    LogArgs log;
    std::filesystem::path out;
    bool force = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("observe", "Run an observer of Chapter 5 or a Kalman filter over a log (LOG.csv or a simulate trace.csv)");
  c->add_option("log", a->file, "LOG.csv or LOG.mat: t_s, y_m (or y_meas_m), u_supply,u_exhaust (or u); p_a_pa, v_m_s validate")->required();
  c->add_option("--observer", a->kind, "reduced-order, adaptive-reduced-order, full-order, gradient (Chapter 5), full-order-filtered (7.2), ekf or ukf")->required();
  c->add_option("--plant", a->plant, "The actuator whose plant is the observer's model: a plant preset or a scenario file (default: observer.model, thesis-ch5)");
  c->add_option("-s,--set", a->sets, "observer.KEY=VALUE (e.g. observer.theta0=[10,10], observer.d0=50); plant.KEY, valves.KEY of the actuator");
  c->add_option("--window", a->window, "T0,T1: the interval of the error metrics (Table 5.3 uses 140,150)");
  add_log_options(c, a->log);
  c->add_option("-o,--out", a->out, "Output folder")->required();
  c->add_flag("-f,--force", a->force, "Replace an existing output folder");
  c->add_flag("-q,--quiet", a->quiet, "No summary");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const auto [t0, t1] = parse_window(a->window);
    const Log log = read_log_warned(a->file, a->log);
    const auto o = app::observe(log, a->file, {a->kind, a->sets, t0, t1, a->plant, a->out, a->force});
    const auto& r = o.result;
    const auto& m = o.metrics;
    if (!a->quiet) {
      fmt::print("observe: {} samples, {} observer", r.trace.rows(), a->kind);
      if (m.mean_abs_pressure_error_pa) {
        fmt::print(", pressure error mean {:.2f} kPa / max {:.2f} kPa", 1e-3 * *m.mean_abs_pressure_error_pa,
                   1e-3 * m.max_abs_pressure_error_pa.value_or(0.0));
      }
      fmt::print(", real-time factor {:.0f} -> {}\n", m.realtime_factor, a->out.string());
    }
    return 0;
  };
}

}  // namespace epclutch::cli
