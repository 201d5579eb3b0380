#include "run.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/sim/metrics.hpp"

namespace epclutch::cli {

int run_scenario(const io::Scenario& s, const RunOptions& o) {
  io::OutputDir out(o.out, o.force);
  const bool show_progress = !o.quiet && ::isatty(STDERR_FILENO) != 0;
  sim::ProgressFn progress;
  if (show_progress) {
    progress = [&](double f) { fmt::print(stderr, "\r{}: {:5.1f} %", o.command, 100.0 * f); };
  }
  const sim::SimulationResult r = sim::simulate(s.config, progress);
  if (show_progress) fmt::print(stderr, "\r{}: 100.0 %\n", o.command);
  if (r.status != Status::Ok) {
    const auto& x = r.fail_state;
    throw io::SimulationFailure(fmt::format(
        "{}: the run stopped at t = {:.6g} s: {} (y = {:.6g} m, v = {:.6g} m/s, p_A = {:.6g} Pa, p_B = {:.6g} Pa, z = {:.6g}); "
        "likely cause: the plant step {:.3g} s is too large for the {} integrator with these parameters (try a smaller "
        "plant.step_s or integrator = \"rk4\"), or a parameter far from the presets. Nothing was written.",
        s.file.empty() ? "scenario" : s.file, r.fail_time, status_name(r.status), x.y, x.v, x.p_a, x.p_b, x.z,
        s.config.integrator.step, s.config.integrator.kind == plant::Integrator::Euler ? "Euler" : "chosen"));
  }
  namespace fs = std::filesystem;
  io::write_trace_csv(out.path() / "trace.csv", r.trace);
  const sim::Metrics m = sim::run_metrics(s.config, r);
  io::write_metrics_json(out.path() / "metrics.json", m);
  std::string commands_name, reference_name;
  if (!s.commands_file.empty()) {
    commands_name = "commands.csv";
    fs::copy_file(s.commands_file, out.path() / commands_name, fs::copy_options::overwrite_existing);
  }
  if (!s.reference_file.empty()) {
    reference_name = "reference.csv";
    fs::copy_file(s.reference_file, out.path() / reference_name, fs::copy_options::overwrite_existing);
  }
  {
    std::ofstream f(out.path() / "scenario.toml", std::ios::binary);
    io::write_scenario(f, s, commands_name, reference_name);
    if (!f) throw std::runtime_error("cannot write scenario.toml");
  }
  out.commit();
  if (!o.quiet) {
    fmt::print("{}: {} samples, {:.3g} s simulated in {:.3g} s (real-time factor {:.0f}) -> {}\n", o.command,
               r.trace.rows(), m.number("duration_s"), r.wall_time, m.number("realtime_factor"), o.out.string());
  }
  return 0;
}

}  // namespace epclutch::cli
