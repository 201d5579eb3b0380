#include "run.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include "epclutch/io/commands.hpp"

namespace epclutch::cli {

int run_scenario(const io::Scenario& s, const RunOptions& o) {
  io::OutputDir out(o.out, o.force);  // a bad --out fails before the run
  const bool show_progress = !o.quiet && ::isatty(STDERR_FILENO) != 0;
  sim::ProgressFn progress;
  if (show_progress) {
    progress = [&](double f) { fmt::print(stderr, "\r{}: {:5.1f} %", o.command, 100.0 * f); };
  }
  const sim::SimulationResult r = io::run_checked(s, progress);
  if (show_progress) fmt::print(stderr, "\r{}: 100.0 %\n", o.command);
  const sim::Metrics m = io::write_run(s, r, out);
  if (!o.quiet) {
    fmt::print("{}: {} samples, {:.3g} s simulated in {:.3g} s (real-time factor {:.0f}) -> {}\n", o.command,
               r.trace.rows(), m.number("duration_s"), r.wall_time, m.number("realtime_factor"), o.out.string());
  }
  return 0;
}

}  // namespace epclutch::cli
