// SPDX-License-Identifier: Apache-2.0
#include "epclutch/io/scenario.hpp"

#include <fmt/core.h>

#include <cmath>
#include <algorithm>
#include <array>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <set>
#include <span>
#include <type_traits>
#include <variant>
#include <sstream>
#include <toml++/toml.h>

#include "epclutch/control/presets.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/plant/presets.hpp"
#include "observer_table.hpp"
#include "requirements.hpp"
#include "schema.hpp"
#include "toml_reader.hpp"

namespace epclutch::io {

using namespace detail;

physics::LoadBasisKind detail::basis_kind(const Reader& r, const std::string& key, const std::string& s) {
  if (const auto k = physics::LoadBasis::kind_of(s)) return *k;
  r.fail(nullptr, key, "unknown load basis \"" + s + "\"");
}

void detail::read_plant(Reader r, Scenario& s) {
  auto& c = s.config;
  const auto preset = r.string("preset", schema::kPlantPresets);
  if (!preset) r.fail("preset", "required: one of \"thesis-ch4\", \"thesis-ch5\", \"thesis-ch6\", \"thesis-appendix-a\"");
  s.plant_preset = *preset;
  plant::PlantParams p = *plant::plant_preset(*preset);

  schema::read(r, schema::plant(), p);

  // load: basis, knots, exponential terms, weights
  if (auto b = r.string("load_basis", schema::kLoadBases)) {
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
    for (const auto& k : schema::exponential_load()) {
      if (r.has(k.key) && p.load.basis.kind() != physics::LoadBasisKind::Exponential) {
        r.fail(k.key, "applies only to load_basis = \"exponential\"");
      }
    }
    if (p.load.basis.kind() == physics::LoadBasisKind::Exponential) {
      schema::read(r, schema::exponential_load(), e);
      p.load.basis = physics::LoadBasis::exponential(e);
    }
  }
  const auto n = static_cast<std::size_t>(p.load.basis.size());
  if (auto th = r.numbers("theta", n, n)) {
    p.load.theta = {};
    std::copy(th->begin(), th->end(), p.load.theta.begin());
  }
  detail::read_load_table(r, s, p);

  // integrator
  if (auto ig = schema::read_choice(r, "integrator", schema::kIntegrators)) c.integrator.kind = static_cast<plant::Integrator>(*ig);
  schema::read(r, schema::integrator(), c.integrator);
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

namespace {

void read_valves(Reader r, Scenario& s) {
  auto& v = s.config.valves;
  if (auto p = r.string("preset", schema::kValvePresets)) {
    s.valve_preset = *p;
    v = *plant::valve_preset(*p);
  }
  schema::read(r, schema::valves(), v);
  r.finish();
}

void read_sensors(Reader r, Scenario& s) {
  auto& p = s.config.sensors;
  schema::read(r, schema::sensors(), p);
  if (auto b = r.boolean("pressure")) p.pressure = *b;
  r.number_into("velocity_filter_pole_rad_s", s.velocity_filter_pole, Range{0.0, 1e4, true, false});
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
  const auto kind = r.string("kind", schema::kReferenceKinds);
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
  // the reference sets the duration where simulation.duration_s does not: the same cap applies
  if (ref.duration() > kMaxDuration) {
    r.fail(r.has("repeat") ? "repeat" : "length_s", "the reference lasts " + engineering(ref.duration()) + " s (" + std::to_string(repeat) +
                                                       " cycles of " + engineering(ref.length) + " s), more than the " +
                                                       engineering(kMaxDuration) + " s a run may last");
  }
  s.config.reference = ref;
}

void read_metrics(Reader r, Scenario& s) {
  auto& m = s.config.metrics;
  schema::read(r, schema::metrics_pairs(), m);
  schema::read(r, schema::metrics(), m);
  r.finish();
}

void read_simulation(Reader r, Scenario& s, std::optional<std::uint64_t> seed) {
  auto& c = s.config;
  const auto duration = r.number("duration_s", Range{0.0, kMaxDuration, true, false});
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
  // a controller that reads theta_hat needs the load basis of the observer that adapts it
  const estimation::ObserverModel* observer = estimation::adapts_load(c.estimator) ? estimation::observer_model(c.estimator) : nullptr;
  const auto* model = control::control_model(c.controller);
  if (model != nullptr && observer != nullptr && model->load.basis.kind() != observer->model.load.basis.kind()) {
    root.fail("controller", "the controller's load_basis must be the observer's (" + std::string(observer->model.load.basis.name()) +
                                ") to use its theta_hat (Remark 6.1.1)");
  }
  if (const auto* pr = std::get_if<control::PredictiveControllerParams>(&c.controller);
      pr && observer != nullptr && pr->prediction_model.load.basis.kind() != observer->model.load.basis.kind()) {
    root.fail("controller", "the prediction model's load basis must be the observer's (" + std::string(observer->model.load.basis.name()) +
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
  schema::read(r, schema::faults(), f);
  if (auto v = schema::read_choice(r, "sensor", schema::kSensorFaults)) f.sensor = static_cast<sim::SensorFault>(*v);
  if (auto v = schema::read_choice(r, "valve", schema::kValveFaults)) f.valve = static_cast<sim::ValveFault>(*v);
  if (f.supply_pressure > 0.0 && f.supply_pressure <= s.config.plant.chamber.ambient_pressure) {
    r.fail("supply_pressure_pa", "must be above the ambient pressure (or 0: unchanged)");
  }
  if (auto v = schema::read_choice(r, "safe_action", schema::kSafeActions)) f.safe_action = static_cast<sim::SafeAction>(*v);
  r.finish();
}

//! A kind changed by `--set TABLE.kind=...` (or a campaign's configuration): the file's keys the
//! new kind does not have are dropped, so one scenario file serves every design; one note names them.
//! A key given by --set itself is kept, and refused by the reader if the kind has no such key.
std::vector<std::string> drop_keys_of_other_kinds(toml::table& doc, const Context& ctx) {
  std::vector<std::string> notes;
  for (std::string_view table : {"observer", "controller"}) {
    if (ctx.overridden.count(std::string(table) + ".kind") == 0) continue;
    toml::table* t = doc[table].as_table();
    const auto kind = t ? (*t)["kind"].value<std::string>() : std::nullopt;
    if (!kind) continue;  // not a name: the reader says so
    const auto dropped = schema::drop_other_kinds(*t, table, *kind, ctx.overridden);
    if (dropped.empty()) continue;
    std::string names;
    for (const auto& k : dropped) names += (names.empty() ? "" : ", ") + k;
    notes.push_back(std::string(table) + ".kind = \"" + *kind + "\" (set): dropped the keys of " + ctx.file +
                    " it does not have: " + names);
  }
  return notes;
}

Scenario parse_document(toml::table doc, Context ctx, const std::vector<std::string>& overrides,
                        std::optional<std::uint64_t> seed) {
  for (const auto& o : overrides) apply_override(doc, o, ctx);
  Scenario s;
  s.notes = drop_keys_of_other_kinds(doc, ctx);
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
  if (auto t = root.table("requirements")) schema::read_requirements(*t, s);
  if (auto t = root.table("faults")) read_faults(*t, s);
  auto sim_table = root.table("simulation");
  root.finish();  // unknown tables are reported before what they might have supplied
  toml::table empty;
  read_simulation(sim_table ? *sim_table : Reader(empty, "simulation", ctx), s, seed);
  check_timing(root, s);
  complete_estimator(s);
  // the checks that need dynamics (the plant-step probe, epsilon = "auto") are the application
  // floor's (app::load_scenario): until then an automatic epsilon is NaN, never a number
  if (auto* dm = std::get_if<control::DualModeControllerParams>(&s.config.controller); dm && s.epsilon_auto) {
    dm->epsilon = std::numeric_limits<double>::quiet_NaN();
  }
  const auto at = plant->location();
  s.plant_location = {ctx.file, at.first, at.second};
  return s;
}

}  // namespace

Scenario read_scenario_text(const std::string& text, const std::string& file, const std::vector<std::string>& overrides,
                        std::optional<std::uint64_t> seed) {
  Context ctx;
  ctx.file = file;
  ctx.dir = std::filesystem::path(file).parent_path();
  toml::table doc = parse_toml(text, file);
  return parse_document(std::move(doc), std::move(ctx), overrides, seed);
}

struct ScenarioTemplate::Document {
  toml::table doc;
};

ScenarioTemplate::ScenarioTemplate(const std::string& text, const std::string& file, std::vector<std::string> base)
    : file_(file), base_(std::move(base)) {
  auto d = std::make_shared<Document>();
  d->doc = parse_toml(text, file);
  doc_ = std::move(d);
}

Scenario ScenarioTemplate::read(const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed) const {
  Context ctx;
  ctx.file = file_;
  ctx.dir = std::filesystem::path(file_).parent_path();
  std::vector<std::string> all = base_;
  all.insert(all.end(), overrides.begin(), overrides.end());
  return parse_document(doc_->doc, std::move(ctx), all, seed);
}

std::string detail::scenario_file_text(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string(), 0, 0, "", "is a folder, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "", "cannot open scenario file");
  // bounded: a scenario is a few KiB; an endless input (/dev/zero) is refused after the bound
  std::string text;
  if (!read_bounded_file(in, kMaxScenarioBytes, text)) {
    throw InputError(path.string(), 0, 0, "", "larger than " + std::to_string(kMaxScenarioBytes >> 20) + " MiB: not a scenario file");
  }
  return text;
}

std::vector<std::filesystem::path> scenario_folders() {
  std::vector<std::filesystem::path> out;
  if (const char* env = std::getenv("EPCLUTCH_SCENARIOS_PATH"); env != nullptr) {
    std::string_view rest(env);
    while (!rest.empty()) {
      const auto colon = rest.find(':');
      const std::string_view dir = rest.substr(0, colon);
      if (!dir.empty()) out.emplace_back(std::string(dir));
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
#ifdef EPCLUTCH_SCENARIOS_DIR
  std::error_code ec;
  if (std::filesystem::is_directory(EPCLUTCH_SCENARIOS_DIR, ec)) out.emplace_back(EPCLUTCH_SCENARIOS_DIR);
#endif
  return out;
}

std::filesystem::path find_input_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (path.empty() || path.is_absolute() || std::filesystem::exists(path, ec)) return path;
  for (const auto& dir : scenario_folders()) {
    for (const auto& candidate : {dir / path, dir / std::filesystem::path(path.string() + ".toml")}) {
      if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
    }
  }
  return path;
}

Scenario read_scenario(const std::filesystem::path& given, const std::vector<std::string>& overrides,
                       std::optional<std::uint64_t> seed) {
  const std::filesystem::path path = find_input_file(given);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) && !given.is_absolute()) {
    std::string dirs;
    for (const auto& d : scenario_folders()) dirs += (dirs.empty() ? "" : ", ") + d.string();
    throw InputError(given.string(), 0, 0, "", "cannot open scenario file" + (dirs.empty() ? std::string() : ", nor find a scenario of that name in " + dirs));
  }
  return read_scenario_text(scenario_file_text(path), path.string(), overrides, seed);
}

Scenario read_actuator(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  Context ctx;
  ctx.file = path.string();
  ctx.dir = path.parent_path();
  const toml::table file = parse_toml(scenario_file_text(path), path.string());
  check_scenario_tables(file, path.string());
  toml::table doc;
  for (const char* t : {"plant", "valves"}) {
    if (const toml::node* n = file.get(t)) doc.insert_or_assign(t, *n);
  }
  // the run's length only satisfies the scenario's own checks
  doc.insert_or_assign("simulation", toml::table{{"duration_s", 1.0}});
  return parse_document(std::move(doc), std::move(ctx), overrides, std::nullopt);
}

std::vector<std::string> read_requirements_file(const std::filesystem::path& path) {
  Context ctx;
  ctx.file = path.string();
  ctx.dir = path.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string(), 0, 0, "", "cannot open requirements file");
  toml::table doc = parse_toml(scenario_file_text(path), path.string());
  std::vector<std::string> sets;
  {
    Reader root(doc, "", ctx);
    for (const char* t : {"requirements", "metrics"}) {
      if (!root.table(t)) continue;  // a value that is not a table is refused here
      for (const auto& [k, v] : *doc.get_as<toml::table>(t)) {
        std::ostringstream value;
        v.visit([&](const auto& x) { value << x; });
        sets.push_back(std::string(t) + "." + std::string(k.str()) + "=" + value.str());
      }
    }
    for (const auto& [k, v] : doc) {
      if (k.str() == "requirements" || k.str() == "metrics") continue;
      const auto& at = k.source().begin.line > 0 ? k.source() : v.source();
      throw InputError(path.string(), static_cast<long>(at.begin.line), static_cast<long>(at.begin.column), std::string(k.str()),
                       "not a requirement: a requirements file holds [requirements] and [metrics] only");
    }
  }
  if (sets.empty()) throw InputError(path.string(), 0, 0, "", "holds no [requirements] or [metrics] keys: not a requirements file");
  // checked as a scenario's tables are (the file's own nodes: messages keep their lines), on a default actuator
  doc.insert_or_assign("plant", toml::table{{"preset", "thesis-ch6"}});
  doc.insert_or_assign("simulation", toml::table{{"duration_s", 1.0}});
  (void)parse_document(std::move(doc), std::move(ctx), {}, std::nullopt);
  return sets;
}

Scenario read_scenario_with_actuator(const std::filesystem::path& path, const Scenario& actuator,
                                     const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed) {
  Context ctx;
  ctx.file = path.string();
  ctx.dir = path.parent_path();
  toml::table doc = parse_toml(scenario_file_text(path), path.string());
  std::ostringstream tables;
  write_plant_tables(tables, actuator);
  toml::table replacement = parse_toml(tables.str(), "--plant");
  for (const char* t : {"plant", "valves"}) doc.insert_or_assign(t, *replacement.get_as<toml::table>(t));
  return parse_document(std::move(doc), std::move(ctx), overrides, seed);
}

Scenario read_plant_preset_scenario(const std::string& preset, const std::vector<std::string>& overrides,
                                    std::optional<std::uint64_t> seed) {
  if (!plant::plant_preset(preset)) {
    throw InputError("--plant", 0, 0, preset, "unknown plant preset or scenario file (presets: thesis-ch4, thesis-ch5, thesis-ch6, thesis-appendix-a)");
  }
  return read_scenario_text("[plant]\npreset = \"" + preset + "\"\n", "--plant", overrides, seed);
}

}  // namespace epclutch::io
