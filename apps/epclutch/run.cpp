#include "run.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::cli {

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
  io::OutputDir out(o.out, o.force, s.inputs());  // a bad --out fails before the run
  const bool show_progress = !o.quiet && ::isatty(STDERR_FILENO) != 0;
  const auto start = std::chrono::steady_clock::now();
  double shown_at = -1.0;
  bool shown = false;
  sim::ProgressFn progress;
  if (show_progress) {
    // from 2 s on, at most 5 times a second: a bar, the share done and the time left
    progress = [&](double f) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (t < 2.0 || t - shown_at < 0.2) return;
      shown_at = t;
      shown = true;
      fmt::print(stderr, "\r{}: {}  ", o.command, progress_bar(f, t));
    };
  }
  const sim::SimulationResult r = app::run_checked(s, progress, o.no_trace ? sim::Recording::MetricsOnly : sim::Recording::Trace);
  if (shown) fmt::print(stderr, "\r{}: [{}] 100.0 %{:12}\n", o.command, std::string(30, '#'), "");
  const sim::Metrics m = app::write_run(s, r, out, !o.no_trace);
  for (const auto& w : app::run_warnings(s, r)) fmt::print(stderr, "epclutch: warning: {}\n", w);
  if (!o.quiet) {
    fmt::print("{}: {} samples, {:.3g} s simulated in {:.3g} s (real-time factor {:.0f}) -> {}\n", o.command,
               r.trace.rows(), m.number("duration_s"), r.wall_time, m.number("realtime_factor"), o.out.string());
  }
  return 0;
}

}  // namespace epclutch::cli
