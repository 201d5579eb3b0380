#include "epclutch/app/commands.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <type_traits>

#include "epclutch/control/analysis.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/physics/valve_flow.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/presets.hpp"
#include "epclutch/sim/bound.hpp"
#include "bytes.hpp"

namespace epclutch::app {

using namespace io;

std::string detail::bytes(double b) {
  if (b >= 1e9) return fmt::format("{:.3g} GB", b / 1e9);
  if (b >= 1e6) return fmt::format("{:.3g} MB", b / 1e6);
  return fmt::format("{:.3g} kB", b / 1e3);
}

namespace {
using detail::bytes;

//! The steps budget, before anything integrates (the plant probe included).
void check_steps(const Scenario& s) {
  const std::string where = s.file.empty() ? "scenario" : s.file;
  // the run's steps, or the 0.1 s probe's where the run is shorter
  const double steps = std::max(0.1, s.config.duration) / s.config.integrator.step;
  if (steps > kMaxPlantSteps) {
    throw InputError(where, 0, 0, "plant.step_s",
                     fmt::format("the run needs {} plant steps ({} s in steps of {} s), more than {} (about an hour): use a larger "
                                 "plant.step_s or a shorter simulation.duration_s",
                                 engineering(steps), engineering(s.config.duration), engineering(s.config.integrator.step),
                                 engineering(kMaxPlantSteps)));
  }
}
}  // namespace

void complete_scenario(Scenario& s, bool epsilon) {
  check_steps(s);
  const auto& c = s.config;
  // a step that makes the integration unstable for this plant is bad input, found before the
  // run: a 0.1 s probe (supply open, hold, exhaust open, hold; 26 us at 0.1 ms Euler) must stay
  // within the plant's state checks
  plant::Plant probe(c.plant, c.integrator);
  const double h = c.integrator.step;
  const long n = std::max(1L, std::lround(0.1 / h));
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * h;
    const ValveCommand u = t < 0.03 ? ValveCommand{1.0, 0.0} : (t >= 0.05 && t < 0.08) ? ValveCommand{0.0, 1.0} : ValveCommand{0.0, 0.0};
    const Status st = probe.step(u);
    if (st != Status::Ok) {
      const auto& at = s.plant_location;
      throw InputError(at.file, at.line, at.column, "plant",
                       fmt::format("step_s = {:.10g} s is too large for the {} integration of this plant: a 0.1 s probe (supply open, hold, "
                                   "exhaust open) became {} at t = {:.10g} s; use a smaller plant.step_s or integrator = \"rk4\", or "
                                   "check the parameters",
                                   h, c.integrator.kind == plant::Integrator::Euler ? "explicit Euler" : "chosen", status_name(st), t + h));
    }
  }
  // epsilon = "auto" after every other check: the analysis takes about a second
  if (auto* dm = std::get_if<control::DualModeControllerParams>(&s.config.controller); dm && s.epsilon_auto && epsilon) {
    dm->epsilon = control::attraction_level(*dm).epsilon;
  }
}

Scenario load_scenario(const std::filesystem::path& path, const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed) {
  Scenario s = io::read_scenario(path, overrides, seed);
  complete_scenario(s);
  return s;
}

Scenario parse_scenario(const std::string& text, const std::string& file, const std::vector<std::string>& overrides,
                        std::optional<std::uint64_t> seed) {
  Scenario s = io::read_scenario_text(text, file, overrides, seed);
  complete_scenario(s);
  return s;
}

Scenario scenario_from_plant_preset(const std::string& preset, const std::vector<std::string>& overrides,
                                    std::optional<std::uint64_t> seed) {
  Scenario s = io::read_plant_preset_scenario(preset, overrides, seed);
  complete_scenario(s);
  return s;
}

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

sim::Metrics write_run(const Scenario& s, const sim::SimulationResult& r, const std::filesystem::path& target, bool force) {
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

sim::Metrics write_run(const Scenario& s, const sim::SimulationResult& r, OutputDir& out, bool with_trace) {
  sim::Metrics m = write_run_files(s, r, out.path(), with_trace);
  out.commit();
  return m;
}

sim::Metrics write_run_files(const Scenario& s, const sim::SimulationResult& r, const std::filesystem::path& dir, bool with_trace) {
  if (with_trace) write_trace_csv(dir / "trace.csv", r.trace);
  sim::Metrics m = sim::run_metrics(s.config, r);
  write_metrics_json(dir / "metrics.json", m, modes_of(s.config.controller));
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

bool names_a_file(const std::string& plant) {
  std::error_code ec;
  return plant.find(".toml") != std::string::npos || std::filesystem::exists(plant, ec);
}

Scenario actuator_scenario(const std::string& plant, const std::vector<std::string>& overrides) {
  for (const auto& kv : overrides) {
    if (kv.rfind("plant.", 0) != 0 && kv.rfind("valves.", 0) != 0) {
      throw InputError("--set", 0, 0, kv, "the actuator takes plant.KEY=VALUE and valves.KEY=VALUE overrides only");
    }
  }
  if (names_a_file(plant)) return io::read_actuator(plant, overrides);
  // the simulation table is not used: its duration only satisfies the scenario's own checks
  std::vector<std::string> sets = overrides;
  sets.emplace_back("simulation.duration_s=1");
  return io::read_plant_preset_scenario(plant, sets);
}

Scenario load_scenario_on_actuator(const std::filesystem::path& path, const std::string& plant, const std::vector<std::string>& overrides) {
  std::vector<std::string> actuator_sets, rest;
  for (const auto& kv : overrides) (kv.rfind("plant.", 0) == 0 || kv.rfind("valves.", 0) == 0 ? actuator_sets : rest).push_back(kv);
  Scenario s = io::read_scenario_with_actuator(path, actuator_scenario(plant, actuator_sets), rest);
  complete_scenario(s);
  return s;
}

std::string actuator_text(const Scenario& s, const std::string& what) {
  std::ostringstream o;
  o << "# " << what << "\n# Every parameter in force; `--plant` of this file gives the same actuator.\n\n";
  io::write_plant_tables(o, s);
  return o.str();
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

namespace {
nlohmann::ordered_json json_of(const Record& r);
nlohmann::ordered_json json_of(const Value& x) {
  return std::visit(
      [](const auto& v) -> nlohmann::ordered_json {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, std::monostate>) {
          return nullptr;
        } else if constexpr (std::is_same_v<V, std::vector<Record>>) {
          auto a = nlohmann::ordered_json::array();
          for (const auto& r : v) a.push_back(json_of(r));
          return a;
        } else {
          return nlohmann::ordered_json(v);
        }
      },
      x.v);
}
nlohmann::ordered_json json_of(const Record& r) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : r) j[k] = json_of(v);
  return j;
}
}  // namespace

std::string to_json(const Record& r) { return json_of(r).dump(2); }

LoadCurve load_curve(const std::string& basis, const std::vector<double>& theta, double from, double to, double step,
                     const std::vector<double>& knots) {
  const auto named = physics::LoadBasis::kind_of(basis);
  if (!named) throw InputError("--basis", 0, 0, basis, "expected thesis-ch3, appendix-a or exponential");
  const physics::LoadBasisKind kind = *named;
  physics::LoadModel m = plant::default_load(kind);
  if (!knots.empty()) {
    if (kind == physics::LoadBasisKind::Exponential) throw InputError("--knots", 0, 0, "knots", "the exponential load has no knots");
    if (const char* why = physics::LoadBasis::knots_problem(kind, knots)) throw InputError("--knots", 0, 0, "knots", why);
    m.basis = kind == physics::LoadBasisKind::AppendixA ? *physics::LoadBasis::appendix_a(knots) : *physics::LoadBasis::thesis_ch3(knots);
  }
  const int n = m.basis.size();
  if (!theta.empty()) {
    if (static_cast<int>(theta.size()) != n) {
      throw InputError("--theta", 0, 0, "theta", fmt::format("basis {} has {} functions, got {} weights", basis, n, theta.size()));
    }
    for (double v : theta) {
      if (!std::isfinite(v)) throw InputError("--theta", 0, 0, "theta", "weights must be finite");
    }
    std::copy(theta.begin(), theta.end(), m.theta.begin());
  }
  if (!std::isfinite(from) || !std::isfinite(to) || !(to >= from)) throw InputError("--from/--to", 0, 0, "range", "need finite --from <= --to");
  if (!(step > 0.0) || (to - from) / step > 1e7) throw InputError("--step", 0, 0, "step", "must be > 0 and give at most 1e7 points");
  LoadCurve c;
  c.names.emplace_back("y_m");
  for (int i = 1; i <= n; ++i) c.names.push_back(fmt::format("phi_{}", i));
  c.names.emplace_back("f_l_N");
  const long points = std::lround(std::floor((to - from) / step + 1e-9)) + 1;
  c.columns.assign(c.names.size(), std::vector<double>(static_cast<std::size_t>(points)));
  double phi[physics::kMaxBasisFunctions];
  for (long k = 0; k < points; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const double y = from + static_cast<double>(k) * step;
    m.basis.evaluate(y, phi);
    c.columns[0][kk] = y;
    for (int i = 0; i < n; ++i) c.columns[static_cast<std::size_t>(i) + 1][kk] = phi[i];
    c.columns.back()[kk] = m.force(y);
  }
  return c;
}

LoadCurve flow_curves(const std::string& plant, const std::vector<double>& pressures) {
  const auto p = plant::plant_preset(plant);
  if (!p) throw InputError("--plant", 0, 0, plant, "unknown plant preset");
  LoadCurve c;
  c.names = {"p_pa", "w_v_supply_kg_s", "w_v_exhaust_kg_s", "w_r_kg_s"};
  c.columns.assign(4, {});
  const double p0 = p->chamber.ambient_pressure;
  for (double x : pressures) {
    if (!(x > 0.0) || !std::isfinite(x)) throw InputError("pressures", 0, 0, fmt::format("{}", x), "pressures must be finite and > 0");
    c.columns[0].push_back(x);
    c.columns[1].push_back(physics::valve_flow(p->flow, p0, x, 1.0, 0.0));
    c.columns[2].push_back(physics::valve_flow(p->flow, p0, x, 0.0, 1.0));
    c.columns[3].push_back(physics::restriction_flow(p->flow, p0, x));
  }
  return c;
}

std::vector<double> alpha_ratio_curve(const std::string& preset, const std::vector<double>& x1, double x1s) {
  const auto p = control::controller_preset(preset);
  if (!p) throw InputError("--preset", 0, 0, preset, "unknown controller preset (pre-prototype, prototype)");
  std::vector<double> out;
  out.reserve(x1.size());
  for (double x : x1) out.push_back(control::alpha_ratio_limit(p->model, x, x1s));
  return out;
}

std::vector<PresetRow> preset_rows() {
  std::vector<PresetRow> rows;
  for (const auto& p : plant::plant_presets()) rows.push_back({"plant", std::string(p.name), std::string(p.source)});
  for (const auto& p : plant::valve_presets()) rows.push_back({"valves", std::string(p.name), std::string(p.source)});
  for (const auto& p : control::controller_presets()) rows.push_back({"controller", std::string(p.name), std::string(p.source)});
  rows.push_back({"basis", "thesis-ch3", "two B-splines of 3.5, knots 0 / 0.5 / 8 mm, (3.25)/(3.26)"});
  rows.push_back({"basis", "appendix-a", "three B-splines of Appendix A, knots 0 / 2 / 8.5 / 11.5 mm, (A.14)-(A.21)"});
  rows.push_back({"basis", "exponential", "K_l (1 - e^{-L_l y}) - M_l y, (4.2), Table 4.3"});
  return rows;
}

}  // namespace epclutch::app
