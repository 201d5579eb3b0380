// SPDX-License-Identifier: Apache-2.0
#pragma once
// The schema of [controller] kind = "predictive": its prediction model (the observer's, else the
// plant, or a preset, a file, a table), the delays it assumes and its tuning.
#include <algorithm>
#include <cmath>

#include "epclutch/control/predictive.hpp"
#include "epclutch/estimation/estimators.hpp"
#include "../observer_table.hpp"
#include "../kind_schema.hpp"

namespace epclutch::io::schema {

template <>
struct KindSchema<control::PredictiveControllerParams> {
  using P = control::PredictiveControllerParams;
  using S = control::PredictiveSettings;

  static std::span<const FlagKey<S>> flags() {
    static const std::array<FlagKey<S>, 3> k = {{
        {"position", [](S& s) -> bool& { return s.measured_position; }, kPredictivePositions, "measured",
         "the position the prediction starts from"},
        {"corrections", [](S& s) -> bool& { return s.corrections_from_rest; }, kPredictiveCorrections, "from-rest",
         "after a step's move, open again only from rest"},
        {"closing", [](S& s) -> bool& { return s.sub_sample_closing; }, kPredictiveClosings, "sub-sample",
         "the last sample of an opening may be a PWM duty, the valve closing within it where the predicted end position meets the aim"},
    }};
    return k;
  }

  static const KeyBlock& keys() {
    static const KeyBlock b = [] {
      KeyBlock k{"the predictive controller",
                 {{"model", "name, file or table", "-", "the prediction model, as observer.model (default: the observer's model, else the plant)"},
                  {"theta", "array of numbers", "-", "the prediction model's load weights"}}};
      append_rows(k.rows, rows(flags()));
      append_rows(k.rows, rows(predictive_valves()));
      append_rows(k.rows, rows(predictive()));
      return k;
    }();
    return b;
  }
  static std::vector<const KeyBlock*> blocks() { return {&keys()}; }

  static void read(detail::Reader& r, Scenario& s, P& p) {
    const estimation::ObserverModel* observer = estimation::observer_model(s.config.estimator);
    p.prediction_model = observer ? observer->model : s.config.plant;
    p.prediction_valves = observer ? observer->valves : s.config.valves;
    p.prediction_model = detail::read_design_model(r, "model", p.prediction_model, s.controller_model, s.controller_model_preset);
    const auto n = static_cast<std::size_t>(p.prediction_model.load.basis.size());
    if (auto th = r.numbers("theta", n, n)) {
      p.prediction_model.load.theta = {};
      std::copy(th->begin(), th->end(), p.prediction_model.load.theta.begin());
    }
    schema::read(r, predictive_valves(), p.prediction_valves);
    auto& st = p.settings;
    st.sample_period = s.config.sensors.sample_period;
    schema::read(r, flags(), st);
    schema::read(r, predictive(), st);
    using detail::show;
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
  }

  static void write(const Lines& w, const WriteContext& c, const P& p) {
    write_model_name(w, c.scenario.controller_model);
    schema::write(w.o, flags(), p.settings);
    w.kv("theta", array(p.prediction_model.load.theta.data(), static_cast<std::size_t>(p.prediction_model.load.basis.size())));
    schema::write(w.o, predictive_valves(), p.prediction_valves);
    schema::write(w.o, predictive(), p.settings);
    write_model_table(w, "controller", c.scenario.controller_model, c.scenario.controller_model_preset, p.prediction_model);
  }
};

}  // namespace epclutch::io::schema
