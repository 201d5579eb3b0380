// SPDX-License-Identifier: Apache-2.0
// The fully resolved scenario: every table, every key, defaults included, written from the
// schema (schema.hpp) so that reading it back gives the same configuration bit for bit.
#include <sstream>
#include <string>
#include <type_traits>
#include <variant>

#include "epclutch/io/scenario.hpp"
#include "controller_kinds.hpp"
#include "kinds/observers.hpp"
#include "kind_schema.hpp"
#include "requirements.hpp"

namespace epclutch::io {

std::string toml_quoted(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(ch)));
      out += b;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

namespace schema {

void Lines::ks(std::string_view k, std::string_view v) const { kv(k, toml_quoted(v)); }

std::string array(const double* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + toml_number(v[i]);
  return s + "]";
}
std::string pair(double a, double b) {
  const double v[2] = {a, b};
  return array(v, 2);
}

void write_load(const Lines& w, const physics::LoadModel& load, bool knots) {
  w.ks("load_basis", load.basis.name());
  if (load.basis.kind() == physics::LoadBasisKind::Exponential) {
    schema::write(w.o, exponential_load(), load.basis.exponential_params());
  } else if (knots) {
    w.kv("load_knots_m", array(load.basis.knots().data(), load.basis.knots().size()));
  }
  w.kv("theta", array(load.theta.data(), static_cast<std::size_t>(load.basis.size())));
}

//! The keys of a [plant] table (its integrator aside): the preset, every parameter, the load.
void write_plant_keys(const Lines& w, std::string_view preset, const plant::PlantParams& p) {
  w.ks("preset", preset);
  schema::write(w.o, schema::plant(), p);
  write_load(w, p.load, true);
}

//! A design model after its table's keys: `model = "PRESET"`, nothing for the plant, or a
//! [TABLE.model] table of every key (a model read from a file or given as a table).
void write_model_name(const Lines& w, const std::string& name) {
  if (!name.empty() && name != kModelTable) w.ks("model", name);
}
void write_model_table(const Lines& w, std::string_view table, const std::string& name, std::string_view preset,
                       const plant::PlantParams& model) {
  if (name != kModelTable) return;
  w.o << "\n[" << table << ".model]\n";
  write_plant_keys(w, preset, model);
}

}  // namespace schema

namespace {

using schema::array;
using schema::Lines;
using schema::pair;
using schema::toml_number;
using schema::write_model_name;
using schema::write_model_table;
using schema::write_plant_keys;

void write_controller(const Lines& w, const Scenario& s, std::string_view commands_name) {
  schema::write_kind(w, schema::WriteContext{s, commands_name}, s.config.controller);
}

}  // namespace

std::string model_inline_table(std::string_view preset, const plant::PlantParams& model) {
  std::ostringstream o;
  const Lines w{o};
  write_plant_keys(w, preset, model);
  std::string out = "{ ", line;
  std::istringstream in(o.str());
  bool first = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    out += (first ? "" : ", ") + line;
    first = false;
  }
  return out + " }";
}

void write_observer_table(std::ostream& o, const Scenario& s) {
  const Lines w{o};
  o << "[observer]\n";
  w.ks("kind", s.observer_kind());
  schema::write_kind(w, schema::WriteContext{s, ""}, s.config.estimator);  // the kind's own keys only
}

//! [plant] (with its integrator) and [valves].
void write_plant_tables(std::ostream& o, const Scenario& s) {
  const auto& c = s.config;
  const Lines w{o};
  o << "[plant]\n";
  write_plant_keys(w, s.plant_preset, c.plant);
  w.ks("integrator", schema::kIntegrators[static_cast<std::size_t>(c.integrator.kind)]);
  schema::write(o, schema::integrator(), c.integrator);

  o << "\n[valves]\n";
  if (!s.valve_preset.empty()) w.ks("preset", s.valve_preset);
  schema::write(o, schema::valves(), c.valves);
}

namespace {

void write_reference_table(std::ostream& o, const Scenario& s, const std::string& reference_name) {
  if (!s.config.reference) return;
  const Lines w{o};
  const auto& r = *s.config.reference;
  o << "\n[reference]\n";
  w.ks("kind", r.kind);
  o << "repeat = " << r.repeat << "\n";
  if (r.kind == "steps") {
    std::string steps = "[";
    for (std::size_t i = 0; i < r.times.size(); ++i) steps += (i ? ", " : "") + pair(r.times[i], r.values[i]);
    w.kv("steps", steps + "]");
  } else if (r.kind == "csv") {
    w.ks("file", reference_name);
  }
  if (r.kind != "clutch-sequence") w.kd("length_s", r.length);
}

void write_metrics_table(std::ostream& o, const Scenario& s) {
  const auto& c = s.config;
  o << "\n[metrics]\n";
  schema::write(o, schema::metrics_pairs(), c.metrics);
  schema::write(o, schema::metrics(), c.metrics);
}
}  // namespace

std::string controller_key(const Scenario& s) {
  std::ostringstream o;
  const Lines w{o};
  w.ks("kind", s.controller_kind());
  Scenario copy_free = s;  // the epsilon line is left out: it is what the key finds
  if (auto* dm = std::get_if<control::DualModeControllerParams>(&copy_free.config.controller)) dm->epsilon = 0.0;
  write_controller(w, copy_free, "");
  return o.str();
}

std::string floor_key(const Scenario& s) {
  // what physical_floor reads: the plant, its integrator, the valves, the reference, the metrics' zones, the duration
  std::ostringstream o;
  write_plant_tables(o, s);
  write_reference_table(o, s, s.reference_file.string());
  write_metrics_table(o, s);
  o << s.config.duration << "\n";
  return o.str();
}

void write_scenario(std::ostream& o, const Scenario& s, const std::string& commands_name, const std::string& reference_name) {
  const auto& c = s.config;
  const Lines w{o};
  o << "# Fully resolved scenario written by epclutch: every value in force, defaults included.\n"
       "# `epclutch simulate` of this file reproduces the run bit for bit.\n\n";
  write_plant_tables(o, s);

  o << "\n[sensors]\n";
  schema::write(o, schema::sensors(), c.sensors);
  w.kv("pressure", c.sensors.pressure ? "true" : "false");
  w.kd("velocity_filter_pole_rad_s", s.velocity_filter_pole);

  o << "\n";
  write_observer_table(o, s);

  o << "\n[controller]\n";
  w.ks("kind", s.controller_kind());
  write_controller(w, s, commands_name);

  write_reference_table(o, s, reference_name);
  write_metrics_table(o, s);
  schema::write_requirements_table(o, s);

  if (c.faults.enabled) {
    const auto& f = c.faults;
    o << "\n[faults]\n";
    schema::write(o, schema::faults(), f);
    w.ks("sensor", schema::kSensorFaults[static_cast<std::size_t>(f.sensor)]);
    w.ks("valve", schema::kValveFaults[static_cast<std::size_t>(f.valve)]);
    w.ks("safe_action", schema::kSafeActions[static_cast<std::size_t>(f.safe_action)]);
  }

  o << "\n[simulation]\n";
  w.kd("duration_s", c.duration);
  o << "seed = " << c.seed << "\n";
}

}  // namespace epclutch::io
