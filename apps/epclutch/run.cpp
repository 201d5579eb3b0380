// SPDX-License-Identifier: Apache-2.0
#include "run.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "commands.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/terminal.hpp"

namespace epclutch::cli {

void add_log_options(CLI::App* c, LogArgs& a) {
  c->add_option("--map", a.map,
                "LOG.csv names of the log's columns: t_s=time,y_m=pos,... (repeatable; quote a name with commas: y_m=\"Pos,filtered\")");
  c->add_option("--scale", a.scale, "factors to SI of the log's columns: y_m=1e-3,t_s=1e-3,... (repeatable; or a units row)");
  c->add_option("--offset", a.offset, "values added to the log's columns after --scale, in SI: p_a_pa=-2e3,y_m=1e-4,... (repeatable)");
  c->add_option("--gauge", a.gauge, "pressure columns measured above the atmosphere: p_a_pa (adds 101325 Pa; a unit bar(g) says so itself)");
}

Log read_log_warned(const std::string& file, const LogArgs& a) {
  Log log = io::read_log(file, io::parse_log_options(a.map, a.scale, a.offset, a.gauge));
  for (const auto& note : log.notes) fmt::print(stderr, "epclutch: warning: {}\n", epclutch::io::terminal_safe(note));
  return log;
}

std::string duration_text(double s) {
  if (s >= 3600.0) return fmt::format("{:.1f} h", s / 3600.0);
  if (s >= 60.0) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60.0), std::fmod(s, 60.0));
  return fmt::format("{:.0f} s", s);
}

std::string progress_bar(double f, double elapsed) {
  const int width = 30, full = static_cast<int>(std::clamp(f, 0.0, 1.0) * width);
  const std::string eta = f > 1e-6 ? duration_text(elapsed * (1.0 - f) / f) : "?";
  return fmt::format("[{}{}] {:5.1f} %, {} left", std::string(static_cast<std::size_t>(full), '#'),
                     std::string(static_cast<std::size_t>(width - full), '.'), 100.0 * f, eta);
}

int run_scenario(const io::Scenario& s, const RunOptions& o) {
  const bool show_progress = !o.quiet && ::isatty(STDERR_FILENO) != 0;
  const auto start = std::chrono::steady_clock::now();
  double shown_at = -1.0;
  bool shown = false;
  app::SimulateRequest request{o.out, o.force, !o.no_trace, {}};
  if (show_progress) {
    // from 2 s on, at most 5 times a second: a bar, the share done and the time left
    request.progress = [&](double f) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (t < 2.0 || t - shown_at < 0.2) return;
      shown_at = t;
      shown = true;
      fmt::print(stderr, "\r{}: {}  ", o.command, progress_bar(f, t));
    };
  }
  const app::SimulateOutput r = app::simulate(s, request);
  if (shown) fmt::print(stderr, "\r{}: [{}] 100.0 %{:12}\n", o.command, std::string(30, '#'), "");
  for (const auto& w : r.warnings) fmt::print(stderr, "epclutch: warning: {}\n", epclutch::io::terminal_safe(w));
  if (!o.quiet) {
    fmt::print("{}: {} samples, {:.3g} s simulated in {:.3g} s (real-time factor {:.0f}) -> {}\n", o.command,
               r.result.trace.rows(), r.metrics.duration_s, r.result.wall_time, r.metrics.realtime_factor, o.out.string());
  }
  return 0;
}

}  // namespace epclutch::cli
