// SPDX-License-Identifier: Apache-2.0
// The [observer] table: the kind it names and that kind's own keys, read by the kind's schema
// (kinds/observers.hpp), and the settings of `epclutch observe`; the design models of observers
// and controllers.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <sstream>
#include <type_traits>
#include <variant>

#include "epclutch/io/scenario.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/plant/presets.hpp"
#include "observer_table.hpp"
#include "kinds/observers.hpp"
#include "schema.hpp"

namespace epclutch::io {
namespace detail {

void check_scenario_tables(const toml::table& doc, const std::string& file) {
  static constexpr std::string_view kTables[] = {"plant",   "valves",       "sensors", "observer",  "controller",
                                                 "reference", "metrics", "requirements", "faults", "simulation"};
  for (const auto& [k, v] : doc) {
    if (std::find(std::begin(kTables), std::end(kTables), k.str()) != std::end(kTables)) continue;
    std::string expected;
    for (auto t : kTables) expected += (expected.empty() ? "" : ", ") + std::string(t);
    const auto& at = k.source().begin.line > 0 ? k.source() : v.source();
    throw InputError(file, static_cast<long>(at.begin.line), static_cast<long>(at.begin.column), std::string(k.str()),
                     "unknown table of a scenario file; expected one of " + expected);
  }
}

plant::PlantParams read_design_model(Reader& r, std::string_view key, const plant::PlantParams& fallback, std::string& name,
                                     std::string& preset) {
  const toml::node* n = r.get(key);
  if (n == nullptr) return fallback;
  auto from_table = [&](Reader t) {
    Scenario tmp;
    read_plant(std::move(t), tmp);
    name = kModelTable;
    preset = tmp.plant_preset;
    return tmp.config.plant;
  };
  if (n->is_table()) return from_table(*r.table(key));
  std::string presets;
  for (auto p : schema::kPlantPresets) presets += "\"" + std::string(p) + "\", ";
  const std::string expected = "a plant preset (" + presets + "), \"plant\", a scenario file (.toml) whose [plant] is the model, or a table of [plant] keys";
  if (!n->is_string()) r.fail(key, "must be " + expected + ", got " + Reader::type_name(*n));
  const std::string v = *n->value<std::string>();
  if (auto p = plant::plant_preset(v)) {
    name = v;
    preset = v;
    return *p;
  }
  if (v == "plant") {
    name.clear();
    return fallback;
  }
  std::filesystem::path path(v);
  if (path.is_relative() && !r.context().dir.empty()) path = r.context().dir / path;
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (!exists && !v.ends_with(".toml")) r.fail(key, "unknown value \"" + echo(v) + "\"; expected " + expected);
  if (!exists) r.fail(key, "no such scenario file " + path.string());
  const toml::table doc = parse_toml(scenario_file_text(path), path.string());
  check_scenario_tables(doc, path.string());
  const toml::node* plant_table = doc.get("plant");
  if (plant_table == nullptr || !plant_table->is_table()) r.fail(key, path.string() + " has no [plant] table to take the model from");
  Context ctx;
  ctx.file = path.string();
  ctx.dir = path.parent_path();
  return from_table(Reader(*plant_table->as_table(), "plant", ctx));
}

}  // namespace detail

using namespace detail;

void detail::read_observer(Reader r, Scenario& s) {
  s.config.estimator = schema::read_kind<estimation::EstimatorParams>(std::move(r), s, schema::blocks("observer"));
}

estimation::ObserverParams observer_settings(const std::string& kind, const std::vector<std::string>& overrides,
                                             double sample_period, std::string* resolved, const Scenario* actuator) {
  auto params = kind_by_name<estimation::ObserverParams>(kind);
  if (!params) throw InputError("--observer", 0, 0, kind, "unknown observer (" + kind_list<estimation::ObserverParams>() + ")");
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
  schema::refuse_other_kinds(r, "observer", kind);
  // the default model: the actuator's plant, else the observer chapter's (Table 5.1)
  Scenario world;
  world.plant_preset = actuator ? actuator->plant_preset : "thesis-ch5";
  world.config.plant = actuator ? actuator->config.plant : *plant::plant_preset("thesis-ch5");
  world.config.valves = actuator ? actuator->config.valves : plant::ValveSetParams{};
  world.config.sensors.sample_period = sample_period;
  world.observer_model = world.plant_preset;
  std::visit([&](auto& p) { schema::KindSchema<std::decay_t<decltype(p)>>::read(r, world, p); }, *params);
  r.finish();
  if (world.observer_model_preset.empty()) world.observer_model_preset = world.plant_preset;  // the fallback ("plant" or unset)
  if (resolved) {
    // every parameter of the model written out, whatever named it
    world.config.estimator = estimation::as_estimator(*params);
    world.observer_model = std::string(kModelTable);
    std::ostringstream out;
    write_observer_table(out, world);
    *resolved = out.str();
  }
  return *params;
}

}  // namespace epclutch::io
