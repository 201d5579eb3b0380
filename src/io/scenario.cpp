#include "epclutch/io/scenario.hpp"

#include <cmath>
#include <algorithm>
#include <array>
#include <fstream>
#include <limits>
#include <set>
#include <span>
#include <type_traits>
#include <variant>
#include <sstream>
#include <toml++/toml.h>

#include "epclutch/control/analysis.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/presets.hpp"

namespace epclutch::io {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;  //!< lo itself is excluded
  bool hi_open = false;
  std::string describe() const {
    std::ostringstream s;
    s.precision(6);
    if (lo > -kInf && hi < kInf) {
      s << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    } else if (lo > -kInf) {
      s << (lo_open ? "> " : ">= ") << lo;
    } else {
      s << (hi_open ? "< " : "<= ") << hi;
    }
    return s.str();
  }
  bool contains(double v) const {
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
};
const Range kPositive{0.0, kInf, true, false};
const Range kNonNegative{0.0, kInf, false, false};

std::string show(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

//! What all readers of one scenario share: the file, where --set put values, the directory.
struct Context {
  std::string file;
  std::set<std::string> overridden;
  std::filesystem::path dir;
};

//! Validating reader of one TOML table: typed getters with ranges, unknown keys rejected.
class Reader {
 public:
  Reader(const toml::table& t, std::string prefix, const Context& ctx) : t_(t), prefix_(std::move(prefix)), ctx_(ctx) {}

  std::string full(std::string_view key) const { return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key); }

  [[noreturn]] void fail(const toml::node* n, std::string_view key, const std::string& msg) const {
    fail_at(n != nullptr ? n->source() : t_.source(), key, msg);
  }
  [[noreturn]] void fail_at(const toml::source_region& src, std::string_view key, const std::string& msg) const {
    const std::string fk = full(key);
    if (ctx_.overridden.count(fk) > 0) throw InputError("--set", 0, 0, fk, msg);
    throw InputError(ctx_.file, static_cast<long>(src.begin.line), static_cast<long>(src.begin.column), fk, msg);
  }
  [[noreturn]] void fail(std::string_view key, const std::string& msg) { fail(t_.get(key), key, msg); }

  const toml::node* get(std::string_view key) {
    used_.insert(std::string(key));
    return t_.get(key);
  }
  bool has(std::string_view key) const { return t_.get(key) != nullptr; }

  double to_number(const toml::node* n, std::string_view key, const Range& r) const {
    if (!n->is_number()) fail(n, key, std::string("must be a number, got ") + type_name(*n));
    const double v = *n->value<double>();
    if (!std::isfinite(v)) fail(n, key, "must be finite, got " + show(v));
    if (!r.contains(v)) fail(n, key, "must be " + r.describe() + ", got " + show(v));
    return v;
  }
  std::optional<double> number(std::string_view key, const Range& r = {}) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    return to_number(n, key, r);
  }
  void number_into(std::string_view key, double& dst, const Range& r = {}) {
    if (auto v = number(key, r)) dst = *v;
  }
  std::optional<std::int64_t> integer(std::string_view key, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_integer()) fail(n, key, std::string("must be an integer, got ") + type_name(*n));
    const std::int64_t v = *n->value<std::int64_t>();
    if (v < lo || v > hi) fail(n, key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    return v;
  }
  std::optional<bool> boolean(std::string_view key) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_boolean()) fail(n, key, std::string("must be true or false, got ") + type_name(*n));
    return *n->value<bool>();
  }
  std::optional<std::string> string(std::string_view key, std::initializer_list<std::string_view> allowed = {}) {
    return string(key, std::span<const std::string_view>(allowed.begin(), allowed.size()));
  }
  std::optional<std::string> string(std::string_view key, std::span<const std::string_view> allowed) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_string()) fail(n, key, std::string("must be a string, got ") + type_name(*n));
    std::string v = *n->value<std::string>();
    if (allowed.size() > 0) {
      bool ok = false;
      std::string list;
      for (auto a : allowed) {
        ok = ok || a == v;
        list += (list.empty() ? "" : ", ") + std::string("\"") + std::string(a) + "\"";
      }
      if (!ok) fail(n, key, "unknown value \"" + v + "\"; expected one of " + list);
    }
    return v;
  }
  std::optional<std::vector<double>> numbers(std::string_view key, std::size_t min_size, std::size_t max_size,
                                             const Range& r = {}) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(n, key, std::string("must be an array of numbers, got ") + type_name(*n));
    if (a->size() < min_size || a->size() > max_size) {
      fail(n, key, min_size == max_size ? "must have " + std::to_string(min_size) + " elements, got " + std::to_string(a->size())
                                        : "must have " + std::to_string(min_size) + " to " + std::to_string(max_size) +
                                              " elements, got " + std::to_string(a->size()));
    }
    std::vector<double> out;
    for (const auto& el : *a) out.push_back(to_number(&el, key, r));
    return out;
  }
  std::optional<Reader> table(std::string_view key) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_table()) fail(n, key, std::string("must be a table, got ") + type_name(*n));
    return Reader(*n->as_table(), full(key), ctx_);
  }
  //! Every key not read is an error (CONTRACT.md: unknown tables or keys are errors).
  void finish() const {
    for (const auto& [k, v] : t_) {
      if (used_.count(std::string(k.str())) == 0) {
        fail_at(k.source().begin.line > 0 ? k.source() : v.source(), k.str(), prefix_.empty() ? "unknown table or key" : "unknown key");
      }
    }
  }
  const Context& context() const { return ctx_; }

  static const char* type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date or time";
    }
  }

 private:
  const toml::table& t_;
  std::string prefix_;
  const Context& ctx_;
  std::set<std::string> used_;
};

//! Applies "KEY=VALUE" to the document.
void apply_override(toml::table& root, const std::string& kv, Context& ctx) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set", 0, 0, kv, "expected KEY=VALUE");
  const std::string key = kv.substr(0, eq);
  const std::string value = kv.substr(eq + 1);
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const auto& p : parts) {
    if (p.empty()) throw InputError("--set", 0, 0, key, "empty component in the key");
  }
  toml::table parsed;
  try {
    const std::string doc = "v = " + value;
    parsed = toml::parse(std::string_view(doc), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert_or_assign("v", value);  // a bare word: a string (controller.kind=local)
  }
  if (parsed.size() != 1 || !parsed.contains("v")) throw InputError("--set", 0, 0, key, "value must be one TOML value");
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (n == nullptr) {
      t->insert_or_assign(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table()) throw InputError("--set", 0, 0, key, "'" + parts[i] + "' is not a table");
    t = n->as_table();
  }
  parsed.get("v")->visit([&](auto&& node) { t->insert_or_assign(parts.back(), std::move(node)); });
  ctx.overridden.insert(key);
}

//! The load basis of a name the reader has already checked against the list.
physics::LoadBasisKind basis_kind(const Reader& r, const std::string& key, const std::string& s) {
  if (s == "thesis-ch3") return physics::LoadBasisKind::ThesisCh3;
  if (s == "appendix-a") return physics::LoadBasisKind::AppendixA;
  if (s == "exponential") return physics::LoadBasisKind::Exponential;
  r.fail(nullptr, key, "unknown load basis \"" + s + "\"");
}

void read_plant(Reader r, Scenario& s) {
  auto& c = s.config;
  const auto preset = r.string("preset", {"thesis-ch4", "thesis-ch5", "thesis-ch6", "thesis-appendix-a"});
  if (!preset) r.fail("preset", "required: one of \"thesis-ch4\", \"thesis-ch5\", \"thesis-ch6\", \"thesis-appendix-a\"");
  s.plant_preset = *preset;
  plant::PlantParams p = *plant::plant_preset(*preset);

  r.number_into("mass_kg", p.mass, kPositive);
  r.number_into("area_a_m2", p.chamber.area_a, kPositive);
  r.number_into("area_b_m2", p.chamber.area_b, kPositive);
  r.number_into("area_rod_m2", p.chamber.area_rod, kPositive);
  r.number_into("volume_a0_m3", p.chamber.volume_a0, kPositive);
  r.number_into("volume_b0_m3", p.chamber.volume_b0, kPositive);
  r.number_into("ambient_pressure_pa", p.chamber.ambient_pressure, kPositive);
  r.number_into("supply_pressure_pa", p.flow.supply_pressure, kPositive);
  r.number_into("temperature_k", p.chamber.temperature, kPositive);
  r.number_into("gas_constant", p.chamber.gas_constant, kPositive);
  r.number_into("density_kg_m3", p.flow.density, kPositive);
  r.number_into("viscous_damping", p.friction.viscous, kNonNegative);
  r.number_into("coulomb_friction_n", p.friction.coulomb, kPositive);
  r.number_into("asperity_stiffness", p.friction.stiffness, kPositive);
  r.number_into("deflection_damping", p.friction.deflection_damping, kNonNegative);
  r.number_into("conductance_supply", p.flow.conductance_supply, kNonNegative);
  r.number_into("conductance_exhaust", p.flow.conductance_exhaust, kNonNegative);
  r.number_into("conductance_restriction", p.flow.conductance_restriction, kPositive);
  const Range b_range{-1.0, 1.0};
  r.number_into("flow_parameter_supply", p.flow.b_supply, b_range);
  r.number_into("flow_parameter_exhaust", p.flow.b_exhaust, b_range);
  r.number_into("flow_parameter_in", p.flow.b_in, b_range);
  r.number_into("flow_parameter_out", p.flow.b_out, b_range);
  r.number_into("critical_pressure_ratio", p.flow.critical_ratio, Range{0.0, 1.0, true, true});
  const Range duty{0.0, 1.0};
  r.number_into("duty_start_supply", p.flow.duty_start_supply, duty);
  r.number_into("duty_full_supply", p.flow.duty_full_supply, duty);
  r.number_into("duty_start_exhaust", p.flow.duty_start_exhaust, duty);
  r.number_into("duty_full_exhaust", p.flow.duty_full_exhaust, duty);
  r.number_into("stroke_m", p.stroke, Range{0.0, 1.0, true, false});
  r.number_into("initial_position_m", p.initial_position, kNonNegative);

  // load: basis, knots, exponential terms, weights
  if (auto b = r.string("load_basis", {"thesis-ch3", "appendix-a", "exponential"})) {
    const auto kind = basis_kind(r, "load_basis", *b);
    if (kind != p.load.basis.kind()) p.load = plant::default_load(kind);
  }
  if (auto k = r.numbers("load_knots_m", 0, 4, kNonNegative)) {
    const auto kind = p.load.basis.kind();
    if (const char* why = physics::LoadBasis::knots_problem(kind, *k)) r.fail("load_knots_m", why);
    if (kind == physics::LoadBasisKind::ThesisCh3) p.load.basis = *physics::LoadBasis::thesis_ch3(*k);
    if (kind == physics::LoadBasisKind::AppendixA) p.load.basis = *physics::LoadBasis::appendix_a(*k);
    for (double t : *k) {
      if (t > p.stroke) r.fail("load_knots_m", "knots must lie within the stroke [0, " + show(p.stroke) + "] m");
    }
  }
  {
    physics::ExponentialLoadParams e = p.load.basis.exponential_params();
    bool any = false;
    if (auto v = r.number("load_exp_k_n")) { e.k = *v; any = true; }
    if (auto v = r.number("load_exp_l_per_m", kPositive)) { e.l = *v; any = true; }
    if (auto v = r.number("load_exp_m_n_per_m")) { e.m = *v; any = true; }
    if (any) {
      if (p.load.basis.kind() != physics::LoadBasisKind::Exponential) {
        r.fail(r.has("load_exp_k_n") ? "load_exp_k_n" : (r.has("load_exp_l_per_m") ? "load_exp_l_per_m" : "load_exp_m_n_per_m"),
               "applies only to load_basis = \"exponential\"");
      }
      p.load.basis = physics::LoadBasis::exponential(e);
    }
  }
  const auto n = static_cast<std::size_t>(p.load.basis.size());
  if (auto th = r.numbers("theta", n, n)) {
    p.load.theta = {};
    std::copy(th->begin(), th->end(), p.load.theta.begin());
  }

  // integrator
  if (auto ig = r.string("integrator", {"euler", "rk4", "dopri5"})) {
    c.integrator.kind = *ig == "euler" ? plant::Integrator::Euler : (*ig == "rk4" ? plant::Integrator::Rk4 : plant::Integrator::Dopri5);
  }
  r.number_into("step_s", c.integrator.step, Range{0.0, 1e-3, true, false});
  r.number_into("dopri5_rel_tol", c.integrator.dopri5.rel_tol, Range{0.0, 1e-2, true, false});
  r.number_into("dopri5_abs_tol", c.integrator.dopri5.abs_tol, Range{0.0, 1e-2, true, false});
  r.finish();

  // cross-checks
  const auto& ch = p.chamber;
  if (!(ch.area_b < ch.area_a)) r.fail("area_b_m2", "must be smaller than area_a_m2 (" + show(ch.area_a) + ")");
  if (std::abs(ch.area_rod - (ch.area_a - ch.area_b)) > 1e-6 * ch.area_a) {
    r.fail("area_rod_m2", "inconsistent: area_rod_m2 = " + show(ch.area_rod) + " but area_a_m2 - area_b_m2 = " +
                              show(ch.area_a - ch.area_b) + " (A_0 = A_A - A_B, (3.2))");
  }
  if (!(ch.volume_b0 - ch.area_b * p.stroke > 0.0)) {
    r.fail("volume_b0_m3", "chamber B vanishes inside the stroke: V_B0 - A_B stroke = " +
                               show(ch.volume_b0 - ch.area_b * p.stroke) + " m^3 must be > 0");
  }
  if (!(p.flow.supply_pressure > ch.ambient_pressure)) {
    r.fail("supply_pressure_pa", "must exceed ambient_pressure_pa (" + show(ch.ambient_pressure) + ")");
  }
  if (!(p.flow.duty_full_supply > p.flow.duty_start_supply)) r.fail("duty_full_supply", "must exceed duty_start_supply");
  if (!(p.flow.duty_full_exhaust > p.flow.duty_start_exhaust)) r.fail("duty_full_exhaust", "must exceed duty_start_exhaust");
  if (p.initial_position > p.stroke) r.fail("initial_position_m", "must lie within the stroke [0, " + show(p.stroke) + "] m");
  c.plant = p;
}

void read_valves(Reader r, Scenario& s) {
  auto& v = s.config.valves;
  if (auto p = r.string("preset", {"pre-prototype", "prototype", "ideal"})) {
    s.valve_preset = *p;
    v = *plant::valve_preset(*p);
  }
  const Range delay{0.0, 0.1};
  r.number_into("supply_delay_s", v.supply_delay, delay);
  r.number_into("exhaust_delay_s", v.exhaust_delay, delay);
  r.number_into("min_open_interval_s", v.min_open_interval, Range{0.0, 1.0});
  r.finish();
}

void read_sensors(Reader r, Scenario& s) {
  auto& p = s.config.sensors;
  r.number_into("sample_period_s", p.sample_period, Range{0.0, 0.1, true, false});
  r.number_into("position_noise_mean_m", p.position_noise_mean, Range{-1e-3, 1e-3});
  r.number_into("position_noise_std_m", p.position_noise_std, Range{0.0, 1e-3});
  r.number_into("position_noise_correlation_s", p.position_noise_correlation, Range{0.0, 10.0});
  if (auto b = r.boolean("pressure")) p.pressure = *b;
  r.number_into("pressure_noise_std_pa", p.pressure_noise_std, Range{0.0, 1e5});
  r.number_into("velocity_filter_pole_rad_s", s.velocity_filter_pole, Range{0.0, 1e4, true, false});
  r.finish();
}

//! The switched design of a local, global or dual-mode controller (the keys of all three).
control::SwitchedControllerParams read_switched(Reader& r, Scenario& s, const std::string& kind) {
  const auto preset = r.string("preset", {"pre-prototype", "prototype"});
  s.controller_preset = preset.value_or("pre-prototype");
  control::SwitchedControllerParams c = *control::controller_preset(s.controller_preset);
  r.number_into("deadband_m", c.deadband, Range{0.0, 5e-3});
  r.number_into("k", c.local.k, kPositive);
  r.number_into("alpha1", c.local.alpha1, kPositive);
  r.number_into("beta1", c.local.beta1, kPositive);
  r.number_into("lambda1", c.local.lambda1, kPositive);
  r.number_into("b", c.local.b, kPositive);
  r.number_into("alpha2", c.global.alpha2, kPositive);
  r.number_into("lambda2", c.global.lambda2, kPositive);
  r.number_into("viscous_damping", c.model.viscous, kNonNegative);
  r.number_into("conductance", c.model.conductance, kPositive);
  // the controller's load model: the exponential (4.2) of its preset, or a spline basis (Chapter 6,
  // where an adaptive observer supplies theta_hat); its own theta defaults to the plant's
  if (auto b = r.string("load_basis", {"thesis-ch3", "appendix-a", "exponential"})) {
    const auto bk = basis_kind(r, "load_basis", *b);
    if (bk != physics::LoadBasisKind::Exponential) {
      c.model.load = s.config.plant.load.basis.kind() == bk ? s.config.plant.load : plant::default_load(bk);
    }
  }
  if (c.model.load.basis.kind() == physics::LoadBasisKind::Exponential) {
    physics::ExponentialLoadParams e = c.model.load.basis.exponential_params();
    r.number_into("load_exp_k_n", e.k);
    r.number_into("load_exp_l_per_m", e.l, kPositive);
    r.number_into("load_exp_m_n_per_m", e.m);
    c.model.load.basis = physics::LoadBasis::exponential(e);
  } else {
    for (const char* k : {"load_exp_k_n", "load_exp_l_per_m", "load_exp_m_n_per_m"}) {
      if (r.has(k)) r.fail(k, "applies only to load_basis = \"exponential\"");
    }
  }
  const auto nth = static_cast<std::size_t>(c.model.load.basis.size());
  if (auto th = r.numbers("theta", nth, nth)) {
    c.model.load.theta = {};
    std::copy(th->begin(), th->end(), c.model.load.theta.begin());
  }
  if (const toml::node* n = r.get("epsilon")) {
    if (kind != "dual-mode") r.fail(n, "epsilon", "applies only to kind = \"dual-mode\"");
    if (n->is_string()) {
      if (*n->value<std::string>() != "auto") r.fail(n, "epsilon", "must be \"auto\" or a number > 0");
      s.epsilon_auto = true;
    } else {
      c.epsilon = r.to_number(n, "epsilon", kPositive);
      s.epsilon_auto = false;
    }
  } else {
    s.epsilon_auto = kind == "dual-mode";
  }
  // epsilon = "auto" is computed in parse_document once everything else has been validated:
  // the analysis takes about a second, a typo elsewhere should not wait for it
  return c;
}

control::PdPwmParams read_pd_pwm(Reader& r, Scenario& s) {
  control::PdPwmParams p;
  p.duty_start = s.config.plant.flow.duty_start_supply;  // the production knows its valves
  p.duty_full = s.config.plant.flow.duty_full_supply;
  r.number_into("kp", p.kp, kNonNegative);
  r.number_into("kd", p.kd, kNonNegative);
  r.number_into("derivative_tau_s", p.derivative_tau, kNonNegative);
  r.number_into("deadband_m", p.deadband, Range{0.0, 5e-3});
  r.number_into("duty_start", p.duty_start, Range{0.0, 1.0, false, true});
  r.number_into("duty_full", p.duty_full, Range{0.0, 1.0, true, false});
  if (!(p.duty_full > p.duty_start)) r.fail("duty_full", "must exceed duty_start");
  return p;
}

void read_controller(Reader r, Scenario& s) {
  static constexpr auto names = kind_names<control::ControllerParams>();
  const auto kind = r.string("kind", {names.begin(), names.end()}).value_or("none");
  s.controller_kind = kind;
  auto params = kind_by_name<control::ControllerParams>(kind);
  if (!params) r.fail("kind", "unknown controller kind \"" + kind + "\"; expected one of " + kind_list<control::ControllerParams>());
  const auto file = r.string("commands");
  if (!std::holds_alternative<control::OpenLoopParams>(*params) && file) r.fail("commands", "applies only to kind = \"open-loop\"");
  std::visit(
      [&](auto& p) {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, control::OpenLoopParams>) {
          if (!file) r.fail("kind", "open-loop needs commands = \"COMMANDS.csv\"");
          s.commands_file = r.context().dir / *file;
          if (!std::filesystem::exists(s.commands_file)) r.fail("commands", "file not found: " + s.commands_file.string());
          p.commands = read_commands(s.commands_file);
        } else if constexpr (std::is_same_v<P, control::LocalControllerParams> || std::is_same_v<P, control::GlobalControllerParams> ||
                             std::is_same_v<P, control::DualModeControllerParams>) {
          p = P::of(read_switched(r, s, kind));
        } else if constexpr (std::is_same_v<P, control::PdPwmParams>) {
          p = read_pd_pwm(r, s);
        }
      },
      *params);
  s.config.controller = std::move(*params);
  r.finish();
}

//! The keys of an [observer] table other than kind; `model` is the default observer-design model.
ObserverSettings read_observer_keys(Reader& r, const std::string& kind, plant::PlantParams model,
                                   const plant::ValveSetParams& valves, double sample_period, std::string& model_name) {
  ObserverSettings p;
  p.kind = kind;
  if (auto name = r.string("model", {"thesis-ch4", "thesis-ch5", "thesis-ch6", "thesis-appendix-a"})) {
    model_name = *name;
    model = *plant::plant_preset(*name);
  }
  p.model = model;
  p.model.friction.deflection_damping = 0.0;  // the observer-design model (5.1) has no D_z
  p.valves = valves;
  p.sample_period = sample_period;
  const auto n = static_cast<std::size_t>(model.load.basis.size());
  p.theta0 = model.load.theta;
  p.d0 = model.friction.viscous;
  p.f0 = model.friction.coulomb;
  if (auto th = r.numbers("theta0", n, n)) {
    p.theta0 = {};
    std::copy(th->begin(), th->end(), p.theta0.begin());
  }
  r.number_into("d0", p.d0, kNonNegative);
  r.number_into("f0", p.f0, kPositive);
  auto& g = p.gains;
  r.number_into("l_y", g.l_y, kNonNegative);
  r.number_into("l_v", g.l_v, kNonNegative);
  r.number_into("l_m", g.l_m, kNonNegative);
  r.number_into("gamma", g.gamma, kNonNegative);
  r.number_into("gamma_boost", g.gamma_boost, kPositive);
  if (auto z = r.numbers("boost_zone_m", 2, 2, kNonNegative)) {
    if (!((*z)[1] >= (*z)[0])) r.fail("boost_zone_m", "must be [low, high] with low <= high");
    g.boost_low = (*z)[0];
    g.boost_high = (*z)[1];
  }
  r.number_into("gamma_d", g.gamma_d, kNonNegative);
  r.number_into("freeze_threshold_m", g.freeze_threshold, Range{0.0, 0.01});
  r.number_into("freeze_window_s", g.freeze_window, Range{0.0, 0.25, true, false});
  if (auto d = r.integer("freeze_debounce", 1, 1000)) g.freeze_debounce = static_cast<int>(*d);
  r.number_into("t_d_s", g.t_d, Range{0.0, 1.0, true, false});
  r.number_into("lambda_theta", g.lambda_theta, kNonNegative);
  r.number_into("lambda_d", g.lambda_d, kNonNegative);
  r.number_into("lambda_f", g.lambda_f, kNonNegative);
  r.number_into("step_s", p.step, Range{0.0, 1e-3, true, false});
  r.number_into("supply_delay_s", p.valves.supply_delay, Range{0.0, 0.1});
  r.number_into("exhaust_delay_s", p.valves.exhaust_delay, Range{0.0, 0.1});
  r.number_into("reject_margin_m", p.y_reject, kPositive);
  auto bounds = [&](const char* key, double& lo, double& hi) {
    if (auto b = r.numbers(key, 2, 2)) {
      if (!((*b)[1] > (*b)[0])) r.fail(key, "must be [low, high] with low < high");
      lo = (*b)[0];
      hi = (*b)[1];
    }
  };
  bounds("theta_bounds", p.bounds.theta_min, p.bounds.theta_max);
  bounds("d_bounds", p.bounds.d_min, p.bounds.d_max);
  bounds("f_bounds", p.bounds.f_min, p.bounds.f_max);
  const double ratio = sample_period / p.step;
  if (p.step > sample_period * (1 + 1e-12) || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
    r.fail("step_s", "must divide the sample period " + show(sample_period) + " s");
  }
  if (std::lround(p.gains.freeze_window / sample_period) > estimation::FreezeRule::kMaxWindow) {
    r.fail("freeze_window_s", "spans more than " + std::to_string(estimation::FreezeRule::kMaxWindow) + " samples");
  }
  return p;
}

void read_observer(Reader r, Scenario& s) {
  static constexpr auto names = kind_names<estimation::EstimatorParams>();
  const auto kind = r.string("kind", {names.begin(), names.end()}).value_or("none");
  s.observer_kind = kind;
  auto params = kind_by_name<estimation::EstimatorParams>(kind);
  if (!params) r.fail("kind", "unknown observer kind \"" + kind + "\"; expected one of " + kind_list<estimation::EstimatorParams>());
  if (kind == "true-state") {
    // the observer's settings are validated but unused: one table serves both runs of a comparison
    (void)read_observer_keys(r, "full-order", s.config.plant, s.config.valves, s.config.sensors.sample_period, s.observer_model);
    s.observer_model.clear();
  } else if (kind != "none") {
    s.observer = read_observer_keys(r, kind, s.config.plant, s.config.valves, s.config.sensors.sample_period, s.observer_model);
    params = estimation::as_estimator(observer_params(*s.observer));
  }
  s.config.estimator = std::move(*params);
  r.finish();
}

//! What the sensors and the true state need of the rest: the controller's x3 convention, and
//! whether the velocity filter runs (the controller decides on the state).
void complete_estimator(Scenario& s) {
  auto& c = s.config;
  estimation::ChamberVolume volume;
  if (const auto* m = control::control_model(c.controller)) volume = {m->volume0, m->area};
  if (auto* sf = std::get_if<estimation::SensorFeedbackParams>(&c.estimator)) {
    sf->initial_position = c.plant.initial_position;
    sf->velocity = control::uses_state(c.controller);
    sf->velocity_filter_pole = s.velocity_filter_pole;
    sf->sample_period = c.sensors.sample_period;
    sf->volume = volume;
  }
  if (auto* ts = std::get_if<estimation::TrueStateParams>(&c.estimator)) ts->volume = volume;
}

void read_reference(Reader r, Scenario& s) {
  const auto kind = r.string("kind", {"clutch-sequence", "steps", "csv"});
  if (!kind) r.fail("kind", "required: \"clutch-sequence\", \"steps\" or \"csv\"");
  const int repeat = static_cast<int>(r.integer("repeat", 1, 1000000).value_or(1));
  const auto length = r.number("length_s", kPositive);
  sim::ReferenceProfile ref;
  if (*kind == "clutch-sequence") {
    ref = sim::ReferenceProfile::clutch_sequence(repeat);
    if (length) r.fail("length_s", "the clutch sequence has its own length (2.5 s)");
  } else if (*kind == "steps") {
    const toml::node* n = r.get("steps");
    if (n == nullptr) r.fail("steps", "required for kind = \"steps\": [[t_s, ref_m], ...]");
    const toml::array* a = n->as_array();
    if (a == nullptr || a->empty()) r.fail(n, "steps", "must be a non-empty array of [t_s, ref_m] pairs");
    ref.kind = "steps";
    for (const auto& el : *a) {
      const toml::array* pair = el.as_array();
      if (pair == nullptr || pair->size() != 2) r.fail(&el, "steps", "each step must be [t_s, ref_m]");
      const double t = r.to_number(pair->get(0), "steps", kNonNegative);
      const double v = r.to_number(pair->get(1), "steps", kNonNegative);
      if (!ref.times.empty() && !(t > ref.times.back())) r.fail(&el, "steps", "step times must increase strictly");
      if (ref.times.empty() && t != 0.0) r.fail(&el, "steps", "the first step must start at t = 0");
      ref.times.push_back(t);
      ref.values.push_back(v);
    }
    if (!length) r.fail("length_s", "required for kind = \"steps\": the length of one cycle [s]");
    if (!(*length > ref.times.back())) r.fail("length_s", "must exceed the last step time " + show(ref.times.back()));
    ref.length = *length;
    ref.repeat = repeat;
  } else {
    const auto file = r.string("file");
    if (!file) r.fail("file", "required for kind = \"csv\"");
    s.reference_file = r.context().dir / *file;
    if (!std::filesystem::exists(s.reference_file)) r.fail("file", "file not found: " + s.reference_file.string());
    ref = read_reference_csv(s.reference_file, length.value_or(0.0), repeat);
  }
  if (*kind != "csv" && r.has("file")) r.fail("file", "applies only to kind = \"csv\"");
  if (*kind != "steps" && r.has("steps")) r.fail("steps", "applies only to kind = \"steps\"");
  r.finish();
  for (double v : ref.values) {
    if (v > s.config.plant.stroke) r.fail(*kind == "csv" ? "file" : "steps", "set point " + show(v) + " m beyond the stroke");
  }
  s.config.reference = ref;
}

void read_metrics(Reader r, Scenario& s) {
  auto& m = s.config.metrics;
  if (auto z = r.numbers("engage_zone_m", 2, 2, kNonNegative)) {
    if (!((*z)[1] > (*z)[0])) r.fail("engage_zone_m", "must be [low, high] with low < high");
    m.engage_zone_low = (*z)[0];
    m.engage_zone_high = (*z)[1];
  }
  r.number_into("tolerance_engage_m", m.tolerance_engage, kPositive);
  r.number_into("tolerance_other_m", m.tolerance_other, kPositive);
  r.finish();
}

void read_simulation(Reader r, Scenario& s, std::optional<std::uint64_t> seed) {
  auto& c = s.config;
  const auto duration = r.number("duration_s", Range{0.0, 1e6, true, false});
  if (auto sd = r.integer("seed", 0, std::numeric_limits<std::int64_t>::max())) c.seed = static_cast<std::uint64_t>(*sd);
  if (seed) c.seed = *seed;
  r.finish();
  if (duration) {
    c.duration = *duration;
  } else if (c.reference) {
    c.duration = c.reference->duration();
  } else if (const auto* ol = std::get_if<control::OpenLoopParams>(&c.controller)) {
    c.duration = ol->commands.end();
  } else {
    r.fail("duration_s", "required when the scenario has neither a reference nor open-loop commands");
  }
}

void check_timing(Reader& root, const Scenario& s) {
  const auto& c = s.config;
  const double ratio = c.sensors.sample_period / c.integrator.step;
  if (c.integrator.step > c.sensors.sample_period * (1.0 + 1e-12)) {
    root.fail("plant", "step_s = " + show(c.integrator.step) + " s is larger than the sample period " +
                           show(c.sensors.sample_period) + " s (sensors.sample_period_s)");
  }
  if (std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
    root.fail("plant", "step_s = " + show(c.integrator.step) + " s must divide sensors.sample_period_s = " +
                           show(c.sensors.sample_period) + " s");
  }
  // a step that makes the integration unstable for this plant is bad input, found before the
  // run: a 0.1 s probe (supply open, hold, exhaust open, hold; 26 us at 0.1 ms Euler) must stay
  // within the plant's state checks
  {
    plant::Plant probe(c.plant, c.integrator);
    const double h = c.integrator.step;
    const long n = std::max(1L, std::lround(0.1 / h));
    for (long k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) * h;
      const ValveCommand u = t < 0.03 ? ValveCommand{1.0, 0.0} : (t >= 0.05 && t < 0.08) ? ValveCommand{0.0, 1.0} : ValveCommand{0.0, 0.0};
      const Status st = probe.step(u);
      if (st != Status::Ok) {
        root.fail("plant", "step_s = " + show(h) + " s is too large for the " +
                               (c.integrator.kind == plant::Integrator::Euler ? std::string("explicit Euler") : std::string("chosen")) +
                               " integration of this plant: a 0.1 s probe (supply open, hold, exhaust open) became " +
                               status_name(st) + " at t = " + show(t + h) +
                               " s; use a smaller plant.step_s or integrator = \"rk4\", or check the parameters");
      }
    }
  }
  const double longest = std::max(c.valves.supply_delay, c.valves.exhaust_delay);
  if (longest / c.integrator.step >= 1000.0) {
    root.fail("valves", "a delay of " + show(longest) + " s spans more than 1000 plant steps");
  }
  const bool closed = !std::holds_alternative<control::NoControllerParams>(c.controller) &&
                      !std::holds_alternative<control::OpenLoopParams>(c.controller);
  if (closed && !c.reference) root.fail("controller", "a closed-loop controller needs a [reference]");
  const bool sensors_only = std::holds_alternative<estimation::SensorFeedbackParams>(c.estimator);
  if (control::uses_state(c.controller) && sensors_only && !c.sensors.pressure) {
    root.fail("controller", "a switched controller needs the state: an [observer] (Chapter 6) or full-state feedback with [sensors] pressure = true (Chapter 4)");
  }
  const auto* model = control::control_model(c.controller);
  if (model != nullptr && s.observer && s.observer->kind != "reduced-order" &&
      model->load.basis.kind() != s.observer->model.load.basis.kind()) {
    root.fail("controller", "the controller's load_basis must be the observer's (" + std::string(s.observer->model.load.basis.name()) +
                                ") to use its theta_hat (Remark 6.1.1)");
  }
  if (const auto* ol = std::get_if<control::OpenLoopParams>(&c.controller); ol && ol->commands.period < c.integrator.step * (1.0 - 1e-9)) {
    root.fail("controller", "the command period " + show(ol->commands.period) + " s is shorter than the plant step " +
                                show(c.integrator.step) + " s");
  }
}

void read_faults(Reader r, Scenario& s) {
  auto& f = s.config.faults;
  f.enabled = true;
  r.number_into("start_s", f.start, kNonNegative);
  if (auto v = r.string("sensor", {"none", "stuck", "dropout", "spike", "drift"})) {
    f.sensor = *v == "stuck" ? sim::SensorFault::Stuck : *v == "dropout" ? sim::SensorFault::Dropout
             : *v == "spike" ? sim::SensorFault::Spike : *v == "drift" ? sim::SensorFault::Drift : sim::SensorFault::None;
  }
  r.number_into("drift_m_per_s", f.drift_rate, Range{-1.0, 1.0});
  r.number_into("spike_m", f.spike, Range{-0.025, 0.025});
  r.number_into("spike_period_s", f.spike_period, Range{0.0, 100.0, true, false});
  if (auto v = r.string("valve", {"none", "supply-stuck-open", "supply-stuck-closed", "exhaust-stuck-open", "exhaust-stuck-closed"})) {
    f.valve = *v == "supply-stuck-open" ? sim::ValveFault::SupplyStuckOpen : *v == "supply-stuck-closed" ? sim::ValveFault::SupplyStuckClosed
            : *v == "exhaust-stuck-open" ? sim::ValveFault::ExhaustStuckOpen : *v == "exhaust-stuck-closed" ? sim::ValveFault::ExhaustStuckClosed
            : sim::ValveFault::None;
  }
  r.number_into("supply_pressure_pa", f.supply_pressure, Range{0.0, 2e6});
  if (f.supply_pressure > 0.0 && f.supply_pressure <= s.config.plant.chamber.ambient_pressure) {
    r.fail("supply_pressure_pa", "must be above the ambient pressure (or 0: unchanged)");
  }
  r.number_into("noise_factor", f.noise_factor, Range{1.0, 100.0});
  if (auto v = r.string("safe_action", {"hold", "vent"})) f.safe_action = *v == "vent" ? sim::SafeAction::Vent : sim::SafeAction::Hold;
  r.finish();
}

Scenario parse_document(toml::table doc, Context ctx, const std::vector<std::string>& overrides,
                        std::optional<std::uint64_t> seed) {
  for (const auto& o : overrides) apply_override(doc, o, ctx);
  Scenario s;
  s.file = ctx.file;
  Reader root(doc, "", ctx);
  // Order matters: the plant first (stroke for the reference check), controller before simulation.
  auto plant = root.table("plant");
  if (!plant) root.fail("plant", "required table [plant] is missing");
  read_plant(*plant, s);
  if (auto t = root.table("valves")) read_valves(*t, s);
  if (auto t = root.table("sensors")) read_sensors(*t, s);
  if (auto t = root.table("observer")) read_observer(*t, s);
  if (auto t = root.table("controller")) read_controller(*t, s);
  if (auto t = root.table("reference")) read_reference(*t, s);
  if (auto t = root.table("metrics")) read_metrics(*t, s);
  if (auto t = root.table("faults")) read_faults(*t, s);
  auto sim_table = root.table("simulation");
  root.finish();  // unknown tables are reported before what they might have supplied
  toml::table empty;
  read_simulation(sim_table ? *sim_table : Reader(empty, "simulation", ctx), s, seed);
  check_timing(root, s);
  complete_estimator(s);
  if (auto* dm = std::get_if<control::DualModeControllerParams>(&s.config.controller); dm && s.epsilon_auto) {
    dm->epsilon = control::attraction_level(*dm).epsilon;
  }
  return s;
}

}  // namespace

estimation::ObserverParams observer_params(const ObserverSettings& o) {
  auto p = kind_by_name<estimation::ObserverParams>(o.kind);
  if (!p) throw InputError("--observer", 0, 0, o.kind, "unknown observer (" + kind_list<estimation::ObserverParams>() + ")");
  std::visit(
      [&](auto& q) {
        using P = std::decay_t<decltype(q)>;
        const auto& g = o.gains;
        const auto& b = o.bounds;
        q.base = {o.model, o.valves, o.step, o.sample_period, g.l_v, g.l_m, o.y_reject};
        const estimation::FreezeRule freeze{g.freeze_threshold, g.freeze_window, g.freeze_debounce};
        const estimation::LoadAdaptation adaptation{g.gamma, g.gamma_boost, g.boost_low, g.boost_high, g.gamma_d,
                                                    b.theta_min, b.theta_max, b.d_min, b.d_max};
        if constexpr (std::is_same_v<P, estimation::ReducedOrderObserverParams>) {
          q.theta = o.theta0;
          q.d = o.d0;
        } else {
          q.theta0 = o.theta0;
          q.d0 = o.d0;
          q.freeze = freeze;
          if constexpr (std::is_same_v<P, estimation::GradientObserverParams>) {
            q.gradient = {g.t_d, g.lambda_theta, g.lambda_d, g.lambda_f, b.theta_min, b.theta_max, b.d_min, b.d_max, b.f_min, b.f_max};
            q.f0 = o.f0;
          } else {
            q.adaptation = adaptation;
            if constexpr (std::is_same_v<P, estimation::FullOrderObserverParams>) q.l_y = g.l_y;
          }
        }
      },
      *p);
  return *p;
}

estimation::ObserverParams observer_settings(const std::string& kind, const std::vector<std::string>& overrides,
                                             double sample_period, std::string* resolved) {
  if (!kind_by_name<estimation::ObserverParams>(kind)) {
    throw InputError("--observer", 0, 0, kind, "unknown observer (reduced-order, adaptive-reduced-order, full-order, gradient)");
  }
  Context ctx;
  ctx.file = "--set";
  toml::table doc;
  doc.insert_or_assign("observer", toml::table{});
  for (const auto& o : overrides) {
    if (o.rfind("observer.", 0) != 0) throw InputError("--set", 0, 0, o.substr(0, o.find('=')), "observe takes only observer.KEY=VALUE");
    apply_override(doc, o, ctx);
  }
  Reader root(doc, "", ctx);
  auto r = *root.table("observer");
  if (r.has("kind")) r.fail("kind", "give the kind with --observer");
  std::string model_name = "thesis-ch5";
  const auto p = read_observer_keys(r, kind, *plant::plant_preset("thesis-ch5"), plant::ValveSetParams{}, sample_period, model_name);
  r.finish();
  if (resolved) {
    std::ostringstream out;
    write_observer_table(out, p, model_name);
    *resolved = out.str();
  }
  return observer_params(p);
}

Scenario parse_scenario(const std::string& text, const std::string& file, const std::vector<std::string>& overrides,
                        std::optional<std::uint64_t> seed) {
  Context ctx;
  ctx.file = file;
  ctx.dir = std::filesystem::path(file).parent_path();
  toml::table doc;
  try {
    doc = toml::parse(std::string_view(text), std::string_view(file));
  } catch (const toml::parse_error& e) {
    throw InputError(file, static_cast<long>(e.source().begin.line), static_cast<long>(e.source().begin.column), "",
                     std::string(e.description()));
  }
  return parse_document(std::move(doc), std::move(ctx), overrides, seed);
}

Scenario load_scenario(const std::filesystem::path& path, const std::vector<std::string>& overrides,
                       std::optional<std::uint64_t> seed) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "", "cannot open scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path.string(), overrides, seed);
}

Scenario scenario_from_plant_preset(const std::string& preset, const std::vector<std::string>& overrides,
                                    std::optional<std::uint64_t> seed) {
  if (!plant::plant_preset(preset)) {
    throw InputError("--plant", 0, 0, preset, "unknown plant preset or scenario file (presets: thesis-ch4, thesis-ch5, thesis-ch6, thesis-appendix-a)");
  }
  return parse_scenario("[plant]\npreset = \"" + preset + "\"\n", "--plant", overrides, seed);
}

}  // namespace epclutch::io
