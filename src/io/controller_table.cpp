// The [controller] table: the kind it names and that kind's own keys (kind_keys.cpp), into the
// scenario's controller parameters.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <type_traits>
#include <variant>

#include "epclutch/control/presets.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/plant/presets.hpp"
#include "observer_table.hpp"
#include "schema.hpp"

namespace epclutch::io {

using namespace detail;

namespace {

//! The switched design of a local, global or dual-mode controller (the keys of all three).
control::SwitchedControllerParams read_switched(Reader& r, Scenario& s, const std::string& kind) {
  const auto preset = r.string("preset", schema::kControllerPresets);
  if (!preset) {
    r.fail("preset", "required for kind = \"" + kind + "\": the Table 4.3 tuning, \"pre-prototype\" or \"prototype\" (its keys may then be changed one by one)");
  }
  s.controller_preset = *preset;
  control::SwitchedControllerParams c = *control::controller_preset(s.controller_preset);
  schema::read(r, schema::deadband(), c.deadband);
  schema::read(r, schema::local_gains(), c.local);
  schema::read(r, schema::global_gains(), c.global);
  schema::read(r, schema::control_model(), c.model);
  // the controller's load model: the exponential (4.2) of its preset, or a spline basis (Chapter 6,
  // where an adaptive observer supplies theta_hat); its own theta defaults to the plant's
  if (auto b = r.string("load_basis", schema::kLoadBases)) {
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
  schema::read(r, schema::pd_pwm(), p);
  schema::read(r, schema::deadband(), p.deadband);
  if (!(p.duty_full > p.duty_start)) r.fail("duty_full", "must exceed duty_start");
  return p;
}

//! The predictive controller: its prediction model (the observer's, else the plant, or a preset),
//! the delays it assumes and its tuning.
control::PredictiveControllerParams read_predictive(Reader& r, Scenario& s) {
  control::PredictiveControllerParams p;
  p.prediction_model = s.observer ? s.observer->model : s.config.plant;
  p.prediction_valves = s.observer ? s.observer->valves : s.config.valves;
  p.prediction_model = read_design_model(r, "model", p.prediction_model, s.controller_model, s.controller_model_preset);
  const auto n = static_cast<std::size_t>(p.prediction_model.load.basis.size());
  if (auto th = r.numbers("theta", n, n)) {
    p.prediction_model.load.theta = {};
    std::copy(th->begin(), th->end(), p.prediction_model.load.theta.begin());
  }
  schema::read(r, schema::predictive_valves(), p.prediction_valves);
  auto& st = p.settings;
  st.sample_period = s.config.sensors.sample_period;
  if (auto pos = r.string("position", schema::kPredictivePositions)) st.measured_position = *pos == "measured";
  if (auto c = r.string("corrections", schema::kPredictiveCorrections)) st.corrections_from_rest = *c == "from-rest";
  if (auto c = r.string("closing", schema::kPredictiveClosings)) st.sub_sample_closing = *c == "sub-sample";
  schema::read(r, schema::predictive(), st);
  if (!(st.max_hold < st.horizon)) r.fail("max_hold_s", "must be shorter than horizon_s = " + show(st.horizon) + " s");
  const double steps = st.horizon / st.step;
  if (steps > control::PredictiveController::kMaxSteps + 1e-9) {
    r.fail("horizon_s", "spans " + show(std::round(steps)) + " prediction steps; at most " +
                            std::to_string(control::PredictiveController::kMaxSteps) + " (prediction_step_s = " + show(st.step) + " s)");
  }
  if (st.max_hold < st.sample_period) r.fail("max_hold_s", "must be at least one sample period (" + show(st.sample_period) + " s)");
  if (st.budget < std::round(steps)) {
    r.fail("budget_steps", "must allow one prediction over the horizon: at least " + show(std::round(steps)));
  }
  st.budget = std::floor(st.budget);
  return p;
}

}  // namespace

void detail::read_controller(Reader r, Scenario& s) {
  static constexpr auto names = kind_names<control::ControllerParams>();
  const auto given = r.string("kind", {names.begin(), names.end()});
  if (!given) r.fail("kind", "required: one of " + kind_list<control::ControllerParams>());
  const std::string& kind = *given;
  auto params = kind_by_name<control::ControllerParams>(kind);
  schema::refuse_other_kinds(r, "controller", kind);
  const auto file = r.string("commands");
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
        } else if constexpr (std::is_same_v<P, control::PredictiveControllerParams>) {
          p = read_predictive(r, s);
        }
      },
      *params);
  s.config.controller = std::move(*params);
  r.finish();
}

}  // namespace epclutch::io
