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

namespace epclutch::app {

using namespace io;

namespace {
std::string bytes(double b) {
  if (b >= 1e9) return fmt::format("{:.3g} GB", b / 1e9);
  if (b >= 1e6) return fmt::format("{:.3g} MB", b / 1e6);
  return fmt::format("{:.3g} kB", b / 1e3);
}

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

sim::SimulationResult run_checked(const Scenario& s, const sim::ProgressFn& progress, sim::Recording recording) {
  check_budget(s, recording, available_memory());
  sim::SimulationResult r = sim::simulate(s.config, progress, recording);
  const bool kalman = std::holds_alternative<estimation::ExtendedKalmanFilterParams>(s.config.estimator) ||
                      std::holds_alternative<estimation::UnscentedKalmanFilterParams>(s.config.estimator);
  if (r.status != Status::Ok && r.fail_in_observer && kalman && s.observer) {
    const auto& k = s.observer->kalman;
    throw SimulationFailure(fmt::format(
        "{}: the run stopped at t = {:.6g} s: the {} filter's estimates became non-finite or left the pressure range ({}); the plant "
        "was fine (y = {:.6g} m, p_A = {:.6g} Pa). Likely cause: its noise figures far from the run's (measurement_std_m = {:.3g}, "
        "process_force_std_n = {:.3g}, process_flow_relative_std = {:.3g}) or an observer model far from the plant. Nothing was "
        "written.",
        s.file.empty() ? "scenario" : s.file, r.fail_time, std::holds_alternative<estimation::ExtendedKalmanFilterParams>(s.config.estimator) ? "extended Kalman" : "unscented Kalman",
        status_name(r.status), r.fail_state.y, r.fail_state.p_a, k.measurement_std, k.force_std, k.flow_relative_std));
  }
  if (r.status != Status::Ok && r.fail_in_observer) {
    const ObserverSettings o = s.observer.value_or(ObserverSettings{});
    throw SimulationFailure(fmt::format(
        "{}: the run stopped at t = {:.6g} s: the observer's estimates became non-finite ({}); the plant was fine (y = {:.6g} m, "
        "p_A = {:.6g} Pa). Likely cause: observer gains too high for its Euler step {:.3g} s (l_v = {:.3g}, l_m = {:.3g}, l_y = "
        "{:.3g}, gamma = {:.3g}, gamma_d = {:.3g}; Table 5.2 has 2000, 1e-5, 10, 0.1, 1e6). Nothing was written.",
        s.file.empty() ? "scenario" : s.file, r.fail_time, status_name(r.status), r.fail_state.y, r.fail_state.p_a, o.step,
        o.gains.l_v, o.gains.l_m, o.gains.l_y, o.gains.gamma, o.gains.gamma_d));
  }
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

namespace {
//! The analysis of a switched controller's gains and model; the thesis's figures where `preset`
//! names the controller preset it is (unchanged).
Analysis analyze_params(const control::SwitchedControllerParams& p, const std::string& name, const std::string& preset) {
  Analysis a;
  a.preset = name;
  a.attraction_thesis = a.attraction_with_printed_beta1 = a.beta1_printed = std::numeric_limits<double>::quiet_NaN();
  for (const auto& info : control::controller_presets()) {
    if (info.name == preset) a.beta1_printed = info.beta1_printed;
  }
  const auto t0 = std::chrono::steady_clock::now();
  a.attraction = control::attraction_level(p);
  a.evaluations = a.attraction.evaluations;
  if (!preset.empty()) {
    auto printed = p;
    printed.local.beta1 = a.beta1_printed;
    const auto eps_printed = control::attraction_level(printed);
    a.attraction_with_printed_beta1 = eps_printed.epsilon;
    a.evaluations += eps_printed.evaluations;
    a.attraction_thesis = preset == "pre-prototype" ? 9.7e-7 : 4.5e-7;
  }
  a.alpha_bound = control::alpha_ratio_bound(p.model);
  a.ml_bound = control::ml_bound(p.model);
  a.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  a.alpha_ratio = p.global.alpha2 / p.global.lambda2;
  // M_l of (4.27) is the exponential load's (4.2); a spline load has none (its steepest slope is reported)
  a.ml = p.model.load.basis.kind() == physics::LoadBasisKind::Exponential ? p.model.load.basis.exponential_params().m
                                                                           : std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i <= 250; ++i) a.load_slope_max = std::max(a.load_slope_max, p.model.load.force_slope(1e-4 * i));
  a.beta1_used = p.local.beta1;
  // the design needs alpha_1 = beta_1 k^2: the printed beta_1 of a preset, else the one in force
  const double beta1 = preset.empty() ? p.local.beta1 : a.beta1_printed;
  a.alpha1_equals_beta1_k2 = std::abs(p.local.alpha1 - beta1 * p.local.k * p.local.k) <= 1e-9 * p.local.alpha1;
  a.method =
      "epsilon: min of V1 on the boundary |a(xi)| = R T0 Umax over rays from xi = 0 (first crossing by march + "
      "bisection), multistart (400 directions x 26 references) + Nelder-Mead over (direction, x1*); alpha bound: min of "
      "the right-hand side of (4.32) on a 201 x 201 grid of (x1, x1*) in [0, 25 mm]^2 refined by Nelder-Mead, L'Hospital "
      "limit on the diagonal";
  return a;
}
}  // namespace

Analysis analyze(const std::string& preset) {
  const auto p = control::controller_preset(preset);
  if (!p) throw InputError("--preset", 0, 0, preset, "unknown controller preset (pre-prototype, prototype)");
  return analyze_params(*p, preset, preset);
}

Analysis analyze(const Scenario& s) {
  const control::SwitchedControllerParams* p = nullptr;
  std::visit(
      [&](const auto& c) {
        if constexpr (std::is_base_of_v<control::SwitchedControllerParams, std::decay_t<decltype(c)>>) p = &c;
      },
      s.config.controller);
  const std::string where = s.file.empty() ? "scenario" : s.file;
  if (p == nullptr) {
    throw InputError(where, 0, 0, "controller.kind",
                     "\"" + s.controller_kind() + "\" has no Chapter 4 analysis: analyze takes a local, global or dual-mode controller");
  }
  // the thesis's figures apply where the gains and model are the preset's own
  const auto preset = control::controller_preset(s.controller_preset);
  const bool as_preset = preset && std::memcmp(&preset->local, &p->local, sizeof p->local) == 0 &&
                         std::memcmp(&preset->global, &p->global, sizeof p->global) == 0 &&
                         p->model.load.basis.kind() == physics::LoadBasisKind::Exponential &&
                         preset->model.mass == p->model.mass && preset->model.supply_pressure == p->model.supply_pressure &&
                         preset->model.conductance == p->model.conductance && preset->model.volume0 == p->model.volume0;
  return analyze_params(*p, where, as_preset ? s.controller_preset : "");
}

Record Analysis::record() const {
  const auto& xi = attraction.xi_worst;
  return {{"preset", {preset}},
          {"attraction_level", {attraction.epsilon}},
          {"attraction_level_thesis", {attraction_thesis}},
          {"attraction_level_with_printed_beta1", {attraction_with_printed_beta1}},
          {"attraction_reference_worst_m", {attraction.x1s_worst}},
          {"attraction_boundary_xi", {std::vector<double>{xi.xi1, xi.xi2, xi.xi3}}},
          {"attraction_evaluations", {evaluations}},
          {"alpha_ratio_bound", {alpha_bound.bound}},
          {"alpha_ratio_bound_at_m", {std::vector<double>{alpha_bound.x1, alpha_bound.x1s}}},
          {"alpha_ratio", {alpha_ratio}},
          {"alpha_ratio_ok", {alpha_ratio < alpha_bound.bound}},
          {"ml_bound", {ml_bound.at_x_max}},
          {"ml_bound_worst", {ml_bound.worst}},
          {"ml", {ml}},
          {"ml_ok", std::isfinite(ml) ? Value{ml < ml_bound.worst} : Value{}},
          {"load_slope_max", {load_slope_max}},
          {"beta1_used", {beta1_used}},
          {"beta1_printed", {beta1_printed}},
          {"alpha1_equals_beta1_k2", {alpha1_equals_beta1_k2}},
          {"method", {method}},
          {"wall_time_s", {wall_time}}};
}

BoundReport bound(const Scenario& s, const std::string& name) {
  if (!s.config.reference) throw InputError(name, 0, 0, "reference", "the bound needs a [reference]");
  BoundReport b;
  b.scenario = name;
  b.plant = s.plant_preset;
  b.supply_delay = s.config.valves.supply_delay;
  b.exhaust_delay = s.config.valves.exhaust_delay;
  b.bound = sim::physical_floor(s.config);
  b.cycle_length = s.config.reference->length;
  return b;
}

Record BoundReport::record() const {
  std::vector<Record> steps;
  for (const auto& st : bound.steps) {
    if (st.t_start >= cycle_length) continue;  // one cycle's steps (the cycles repeat)
    steps.push_back({{"t_start_s", {st.t_start}}, {"from_m", {st.from}}, {"to_m", {st.to}}, {"tolerance_m", {st.tolerance}},
                     {"reached", {st.reached}}, {"min_reach_time_s", {st.reach_time}}, {"error_integral_m_s", {st.error_integral}}});
  }
  return {{"scenario", {scenario}},
          {"plant", {plant}},
          {"supply_delay_s", {supply_delay}},
          {"exhaust_delay_s", {exhaust_delay}},
          {"duration_s", {bound.duration}},
          {"floor_mean_abs_position_error_m", {bound.floor_mean_abs_error}},
          {"steps", {steps}}};
}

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

ObserveOutput observe_log(const Log& log, const std::string& log_name, const std::string& kind,
                          const std::vector<std::string>& overrides, double t0, double t1, const std::string& plant) {
  ObserveOutput o;
  // observer.KEY for the observer; plant.KEY and valves.KEY for the actuator (its plant is the model)
  std::vector<std::string> observer_sets, actuator_sets;
  for (const auto& kv : overrides) {
    if (kv.rfind("observer.", 0) == 0) {
      observer_sets.push_back(kv);
    } else if (kv.rfind("plant.", 0) == 0 || kv.rfind("valves.", 0) == 0) {
      actuator_sets.push_back(kv);
    } else {
      throw InputError("--set", 0, 0, kv.substr(0, kv.find('=')), "observe takes observer.KEY=VALUE, plant.KEY=VALUE and valves.KEY=VALUE");
    }
  }
  std::optional<Scenario> actuator;
  if (!plant.empty() || !actuator_sets.empty()) {
    actuator = actuator_scenario(plant.empty() ? "thesis-ch5" : plant, actuator_sets);
    o.model = actuator_text(*actuator, "The actuator of this observe run (--plant " + (plant.empty() ? std::string("thesis-ch5") : plant) + ")");
  }
  if (!log.t.empty() && (t0 > log.t.back() || t1 < log.t.front())) {
    throw InputError("--window", 0, 0, fmt::format("{:g},{:g}", t0, t1),
                     fmt::format("lies outside the log's time, {:g} to {:g} s", log.t.front(), log.t.back()));
  }
  // the period first: a log in milliseconds is named as such, not blamed on observer.step_s; the
  // settings then give the observer's model, against which the positions and pressures are checked
  const bool period_ok = log_problems(log, nullptr).empty();
  const auto p = observer_settings(kind, observer_sets, period_ok ? log.period : 1e-3, &o.resolved, actuator ? &*actuator : nullptr);
  const plant::PlantParams model = std::visit([](const auto& q) { return q.base.model; }, p);
  check_log_plausible(log, log_name, &model);
  // the estimates' trace (at most 32 columns) beside the log, and its text while it is written
  if (const double need = 20.0 * 32.0 * static_cast<double>(log.t.size()), have = available_memory(); need > 0.8 * have) {
    throw InputError(log_name, 0, 0, "", fmt::format("observing {} rows needs about {} of memory, {} is available: split the log",
                                                      log.t.size(), bytes(need), bytes(have)));
  }
  o.result = sim::observe(p, log);
  if (o.result.status != Status::Ok) {
    throw SimulationFailure(fmt::format("{}: the observer's estimates became non-finite at t = {:.6g} s ({}); nothing was written",
                                        log_name, o.result.fail_time, status_name(o.result.status)));
  }
  o.metrics = sim::observe_metrics(o.result, t0, t1);
  return o;
}

void write_observe(const ObserveOutput& o, const std::string& kind, OutputDir& out) {
  write_trace_csv(out.path() / "trace.csv", o.result.trace);
  write_metrics_json(out.path() / "metrics.json", o.metrics);
  {
    write_text_file(out.path() / "observer.toml",
                    "# Fully resolved observer settings of this run (observe with the " + kind + " observer)\n" + o.resolved);
  }
  if (!o.model.empty()) write_text_file(out.path() / "model.toml", o.model);
  out.commit();
}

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
  if (!(o.step > 0.0) || !(o.step <= log.period * (1 + 1e-12))) {
    throw InputError("--step", 0, 0, fmt::format("{}", o.step), "must be > 0 and at most the log's period");
  }
  // each row is integrated in whole steps: a step that does not divide the period would integrate
  // every row for round(period / step) steps, the wrong length of time
  if (const double ratio = log.period / o.step; std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
    throw InputError("--step", 0, 0, fmt::format("{}", o.step),
                     fmt::format("must divide the log's period {:g} s (period / step = {:.6g}), e.g. {:g}", log.period, ratio,
                                 log.period / std::max(1.0, std::ceil(ratio))));
  }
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
  sc.config.plant.load = model.load;  // the fitted basis and weights
  std::copy(f.theta.begin(), f.theta.begin() + n, sc.config.plant.load.theta.begin());
  r.model = actuator_text(sc, "The model of this fit (--plant " + o.plant + "), its load weights theta the fitted ones");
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

Log log_from_columns(const std::vector<std::string>& names, const std::vector<std::vector<double>>& columns, const std::string& name) {
  if (names.size() != columns.size()) throw InputError(name, 0, 0, "", "as many column names as columns are needed");
  CsvTable t;
  t.file = name;
  t.header = names;
  t.columns = columns;
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c].size() != rows) throw InputError(name, 0, 0, names[c], "every column must have the same length");
    for (std::size_t i = 0; i < rows; ++i) {
      // rows are numbered as in a CSV file: line 1 is the header
      if (!std::isfinite(columns[c][i])) throw InputError(name, static_cast<long>(i) + 2, 0, names[c], "not a finite number");
    }
  }
  if (rows == 0) throw InputError(name, 0, 0, "t_s", "the log is empty");
  t.lines.resize(rows);
  for (std::size_t i = 0; i < rows; ++i) t.lines[i] = static_cast<long>(i) + 2;
  return log_from_csv(t);
}

}  // namespace epclutch::app
