// The [observer] table: its keys (each kind's own, kind_keys.cpp), the parameters of the kind
// it names, and the settings of `epclutch observe`.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <type_traits>
#include <variant>

#include "epclutch/io/scenario.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/plant/presets.hpp"
#include "observer_table.hpp"
#include "schema.hpp"

namespace epclutch::io {
namespace detail {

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
  const toml::node* plant_table = doc.get("plant");
  if (plant_table == nullptr || !plant_table->is_table()) r.fail(key, path.string() + " has no [plant] table to take the model from");
  Context ctx;
  ctx.file = path.string();
  ctx.dir = path.parent_path();
  return from_table(Reader(*plant_table->as_table(), "plant", ctx));
}

//! The keys of an [observer] table other than kind; `model` is the default observer-design model.
ObserverSettings read_observer_keys(Reader& r, const std::string& kind, plant::PlantParams model,
                                   const plant::ValveSetParams& valves, double sample_period, std::string& model_name) {
  ObserverSettings p;
  p.kind = kind;
  p.model = read_design_model(r, "model", model, model_name, p.model_preset);
  p.model.friction.deflection_damping = 0.0;  // the observer-design model (5.1) has no D_z
  p.valves = valves;
  p.sample_period = sample_period;
  // the initial estimates default to the design model's (not the plant's: an ECU knows its model)
  const auto n = static_cast<std::size_t>(p.model.load.basis.size());
  p.theta0 = p.model.load.theta;
  p.d0 = p.model.friction.viscous;
  p.f0 = p.model.friction.coulomb;
  const bool step_given = r.has("step_s");
  if (auto th = r.numbers("theta0", n, n)) {
    p.theta0 = {};
    std::copy(th->begin(), th->end(), p.theta0.begin());
  }
  for (auto keys : {schema::observer_model(), schema::injection(), schema::position_filter(), schema::adaptation(),
                    schema::freeze_rule(), schema::gradient(), schema::robust(), schema::kalman()}) {
    schema::read(r, keys, p);  // the kind's own: refuse_other_kinds has refused the others'
  }
  auto& g = p.gains;
  if (auto z = r.numbers("boost_zone_m", 2, 2, kNonNegative)) {
    if (!((*z)[1] >= (*z)[0])) r.fail("boost_zone_m", "must be [low, high] with low <= high");
    g.boost_low = (*z)[0];
    g.boost_high = (*z)[1];
  }
  if (auto d = r.integer("freeze_debounce", 1, 1000)) g.freeze_debounce = static_cast<int>(*d);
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
  if (const double ratio = sample_period / p.step; !step_given && std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
    // not set: the largest step up to the default that divides the sample period (0.15 ms: 75 us)
    p.step = sample_period / std::max(1.0, std::ceil(ratio - 1e-9));
  }
  const double ratio = sample_period / p.step;
  if (p.step > sample_period * (1 + 1e-12) || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
    r.fail("step_s", "= " + show(p.step) + " s must divide the sample period " + show(sample_period) + " s, e.g. " +
                         show(sample_period / std::max(1.0, std::ceil(ratio - 1e-9))) + " s");
  }
  if (std::lround(p.gains.freeze_window / sample_period) > estimation::FreezeRule::kMaxWindow) {
    r.fail("freeze_window_s", "spans more than " + std::to_string(estimation::FreezeRule::kMaxWindow) + " samples");
  }
  return p;
}

}  // namespace detail

using namespace detail;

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
          if constexpr (std::is_base_of_v<estimation::KalmanParams, P>) {
            q.noise = o.kalman;
            q.bounds = {b.theta_min, b.theta_max, b.d_min, b.d_max};
          } else if constexpr (std::is_same_v<P, estimation::GradientObserverParams>) {
            q.gradient = {g.t_d, g.lambda_theta, g.lambda_d, g.lambda_f, b.theta_min, b.theta_max, b.d_min, b.d_max, b.f_min, b.f_max};
            q.f0 = o.f0;
          } else {
            q.adaptation = adaptation;
            if constexpr (requires { q.l_y; }) q.l_y = g.l_y;
            if constexpr (requires { q.robust; }) q.robust = o.robust;
          }
        }
      },
      *p);
  return *p;
}

estimation::ObserverParams observer_settings(const std::string& kind, const std::vector<std::string>& overrides,
                                             double sample_period, std::string* resolved, const Scenario* actuator) {
  if (!kind_by_name<estimation::ObserverParams>(kind)) {
    throw InputError("--observer", 0, 0, kind, "unknown observer (" + kind_list<estimation::ObserverParams>() + ")");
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
  schema::refuse_other_kinds(r, "observer", kind);
  // the default model: the actuator's plant, else the observer chapter's (Table 5.1)
  const std::string fallback = actuator ? actuator->plant_preset : "thesis-ch5";
  std::string model_name = fallback;
  auto p = read_observer_keys(r, kind, actuator ? actuator->config.plant : *plant::plant_preset("thesis-ch5"),
                              actuator ? actuator->config.valves : plant::ValveSetParams{}, sample_period, model_name);
  r.finish();
  if (p.model_preset.empty()) p.model_preset = fallback;  // the fallback ("plant" or unset)
  if (resolved) {
    // every parameter of the model written out, whatever named it
    std::ostringstream out;
    write_observer_table(out, p, std::string(kModelTable));
    *resolved = out.str();
  }
  return observer_params(p);
}

}  // namespace epclutch::io
