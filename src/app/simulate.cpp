// SPDX-License-Identifier: Apache-2.0
// `epclutch simulate` and `epclutch replay` (a scenario of recorded commands on a plant): the
// work budget, the run checked for numerical trouble, its warnings, and its files.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>
#include <variant>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "bytes.hpp"

namespace epclutch::app {

using namespace io;
using detail::bytes;
using detail::check_steps;

double available_memory() { return io::available_memory(); }

void check_budget(const Scenario& s, sim::Recording recording, double memory) {
  const sim::RunCost c = sim::estimate_cost(s.config);
  const std::string where = s.file.empty() ? "scenario" : s.file;
  // the trace in memory, and its text while trace.csv is written (about 12 bytes a number)
  const double need = c.memory_bytes(recording) + (recording == sim::Recording::Trace ? 12.0 * static_cast<double>(c.samples) * c.columns : 0.0);
  if (need > 0.8 * memory) {
    const double lean = c.memory_bytes(sim::Recording::MetricsOnly);
    throw InputError(where, 0, 0, "simulation.duration_s",
                     fmt::format("the run needs {} of memory for its trace ({} samples x {} columns; {} with metrics only), {} is "
                                 "available: use a shorter simulation.duration_s or fewer reference cycles{}",
                                 bytes(need), engineering(static_cast<double>(c.samples)), c.columns, bytes(lean), bytes(memory),
                                 recording == sim::Recording::Trace && lean < 0.8 * memory ? ", or drop the trace (--no-trace)" : ""));
  }
  check_steps(s);
}

namespace {

//! Why the estimator's estimates went wrong, with the figures of its kind that likely caused it.
std::string observer_failure(const Scenario& s, const sim::SimulationResult& r) {
  const std::string head = fmt::format("{}: the run stopped at t = {:.6g} s: the ", s.file.empty() ? "scenario" : s.file, r.fail_time);
  const std::string plant = fmt::format("the plant was fine (y = {:.6g} m, p_A = {:.6g} Pa)", r.fail_state.y, r.fail_state.p_a);
  return std::visit(
      [&](const auto& q) -> std::string {
        using P = std::decay_t<decltype(q)>;
        if constexpr (requires { q.noise; }) {
          const auto& k = q.noise;
          return head + fmt::format(
                            "{} filter's estimates became non-finite or left the pressure range ({}); {}. Likely cause: its noise figures "
                            "far from the run's (measurement_std_m = {:.3g}, process_force_std_n = {:.3g}, process_flow_relative_std = "
                            "{:.3g}) or an observer model far from the plant. Nothing was written.",
                            std::is_same_v<P, estimation::ExtendedKalmanFilterParams> ? "extended Kalman" : "unscented Kalman",
                            status_name(r.status), plant, k.measurement_std, k.force_std, k.flow_relative_std);
        } else if constexpr (requires { q.base; }) {
          std::string gains = fmt::format("l_v = {:.3g}, l_m = {:.3g}", q.base.l_v, q.base.l_m);
          if constexpr (requires { q.l_y; }) gains += fmt::format(", l_y = {:.3g}", q.l_y);
          if constexpr (requires { q.adaptation; }) gains += fmt::format(", gamma = {:.3g}, gamma_d = {:.3g}", q.adaptation.gamma, q.adaptation.gamma_d);
          return head + fmt::format(
                            "observer's estimates became non-finite ({}); {}. Likely cause: observer gains too high for its Euler step "
                            "{:.3g} s ({}; Table 5.2 has l_v = 2000, l_m = 1e-5, l_y = 10, gamma = 0.1, gamma_d = 1e6). Nothing was written.",
                            status_name(r.status), plant, q.base.step, gains);
        } else {
          return head + fmt::format("estimator's estimates became non-finite ({}); {}. Nothing was written.", status_name(r.status), plant);
        }
      },
      s.config.estimator);
}

//! The result of a run, or SimulationFailure naming the time, the state and the likely cause.
sim::SimulationResult checked(const Scenario& s, sim::SimulationResult r) {
  if (r.status != Status::Ok && r.fail_in_observer) throw SimulationFailure(observer_failure(s, r));
  if (r.status != Status::Ok) {
    const auto& x = r.fail_state;
    throw SimulationFailure(fmt::format(
        "{}: the run stopped at t = {:.6g} s: {} (y = {:.6g} m, v = {:.6g} m/s, p_A = {:.6g} Pa, p_B = {:.6g} Pa, z = {:.6g}); "
        "likely cause: the plant step {:.3g} s is too large for the {} integrator with these parameters (try a smaller "
        "plant.step_s or integrator = \"rk4\"), or a parameter far from the presets. Nothing was written.",
        s.file.empty() ? "scenario" : s.file, r.fail_time, status_name(r.status), x.y, x.v, x.p_a, x.p_b, x.z,
        s.config.integrator.step, s.config.integrator.kind == plant::Integrator::Euler ? "Euler" : "chosen"));
  }
  return r;
}

}  // namespace

sim::SimulationResult run_checked(const Scenario& s, const sim::ProgressFn& progress, sim::Recording recording) {
  check_budget(s, recording, available_memory());
  return checked(s, sim::simulate(s.config, progress, recording));
}

sim::SimulationResult run_checked_with(const Scenario& s, const sim::CallbackControllerParams& controller, const sim::ProgressFn& progress) {
  check_budget(s, sim::Recording::Trace, available_memory());
  return checked(s, sim::simulate_with(s.config, controller, progress));
}

std::vector<std::string> run_warnings(const Scenario& s, const sim::SimulationResult& r) {
  std::vector<std::string> w = s.notes;  // what reading the scenario did beyond the file
  const auto* dm = std::get_if<control::DualModeControllerParams>(&s.config.controller);
  const auto* mode = r.trace.column("mode");
  if (dm == nullptr || mode == nullptr || mode->empty()) return w;
  long local = 0, global = 0;
  for (double m : *mode) {
    local += m == static_cast<double>(ControlMode::Local) ? 1 : 0;
    global += m == static_cast<double>(ControlMode::Global) ? 1 : 0;
  }
  const std::string eps = fmt::format("controller.epsilon = {:.4g}{}", dm->epsilon, s.epsilon_auto ? ", computed" : "");
  if (local == 0 && global > 0) {
    w.push_back("the dual-mode controller never entered its local mode (" + eps +
                "): the local gains (k, alpha1, beta1, lambda1) had no effect; a larger epsilon lets it switch to local");
  } else if (global == 0 && local > 0) {
    w.push_back("the dual-mode controller never used its global mode (" + eps + "): the global gains (alpha2, lambda2) had no effect");
  }
  return w;
}

sim::RunMetrics write_run(const Scenario& s, const sim::SimulationResult& r, const std::filesystem::path& target, bool force) {
  OutputDir out(target, force);
  return write_run(s, r, out);
}

namespace {
//! copy_file with the failure (a full disk) as a SimulationFailure naming the file.
void copy_checked(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::error_code ec;
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) throw SimulationFailure("cannot write " + to.string() + ": " + ec.message() + "; nothing was kept");
}
}  // namespace

sim::RunMetrics write_run(const Scenario& s, const sim::SimulationResult& r, OutputDir& out, bool with_trace) {
  sim::RunMetrics m = write_run_files(s, r, out.path(), with_trace);
  out.commit();
  return m;
}

sim::RunMetrics write_run_files(const Scenario& s, const sim::SimulationResult& r, const std::filesystem::path& dir, bool with_trace) {
  if (with_trace) write_trace_csv(dir / "trace.csv", r.trace);
  const sim::RunMetrics m = sim::run_metrics(s.config, r);
  write_metrics_json(dir / "metrics.json", m.record(), modes_of(s.config.controller));
  if (s.config.reference) write_text_file(dir / "steps.csv", io::steps_csv(sim::step_responses(s.config.metrics, r.trace)));
  std::string commands_name, reference_name;
  if (!s.commands_file.empty()) {
    commands_name = "commands.csv";
    copy_checked(s.commands_file, dir / commands_name);
  }
  if (!s.reference_file.empty()) {
    reference_name = "reference.csv";
    copy_checked(s.reference_file, dir / reference_name);
  }
  {
    std::ostringstream f;
    write_scenario(f, s, commands_name, reference_name);
    write_text_file(dir / "scenario.toml", f.str());
  }
  return m;
}

Scenario replay_scenario(const std::filesystem::path& commands, const std::string& plant, std::vector<std::string> overrides,
                         std::optional<std::uint64_t> seed) {
  namespace fs = std::filesystem;
  const bool is_file = names_a_file(plant);
  overrides.insert(overrides.begin(),
                   {"controller.kind=\"open-loop\"", "controller.commands=" + io::toml_quoted(fs::absolute(commands).generic_string())});
  const bool duration_set = std::any_of(overrides.begin(), overrides.end(),
                                        [](const std::string& o) { return o.rfind("simulation.duration_s=", 0) == 0; });
  Scenario s = is_file ? load_scenario(plant, overrides, seed) : scenario_from_plant_preset(plant, overrides, seed);
  const double end = std::get<control::OpenLoopParams>(s.config.controller).commands.end();  // every row held for one period
  if (!duration_set) {
    s.config.duration = end;
  } else if (s.config.duration > end * (1 + 1e-12)) {
    throw InputError("--set", 0, 0, fmt::format("simulation.duration_s={:g}", s.config.duration),
                     fmt::format("the commands end at {:g} s: replay runs at most that long", end));
  }
  return s;
}

SimulateOutput simulate(const Scenario& s, const SimulateRequest& request) {
  std::optional<OutputDir> out;
  if (request.out) out.emplace(*request.out, request.force, s.inputs());  // a bad folder fails before the run
  SimulateOutput o;
  o.result = run_checked(s, request.progress, request.with_trace ? sim::Recording::Trace : sim::Recording::MetricsOnly);
  o.metrics = out ? write_run(s, o.result, *out, request.with_trace) : sim::run_metrics(s.config, o.result);
  o.warnings = run_warnings(s, o.result);
  o.modes = modes_of(s.config.controller);
  return o;
}

}  // namespace epclutch::app
