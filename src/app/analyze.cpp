// SPDX-License-Identifier: Apache-2.0
// `epclutch analyze` and `epclutch bound`: the stability analysis of Chapter 4 for a controller
// preset or a scenario's switched controller, and the physical floor of a scenario.
#include "epclutch/app/commands.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "epclutch/control/analysis.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/sim/bound.hpp"

namespace epclutch::app {

using namespace io;

namespace {
//! The analysis of a switched controller's gains and model; the thesis's figures where `preset`
//! names the controller preset it is (unchanged).
Analysis analyze_params(const control::SwitchedControllerParams& p, const std::string& name, const std::string& preset, double stroke) {
  Analysis a;
  a.preset = name;
  a.stroke = stroke;
  a.attraction_thesis = a.attraction_with_printed_beta1 = a.beta1_printed = std::numeric_limits<double>::quiet_NaN();
  for (const auto& info : control::controller_presets()) {
    if (info.name == preset) a.beta1_printed = info.beta1_printed;
  }
  const auto t0 = std::chrono::steady_clock::now();
  a.attraction = control::attraction_level(p, 0.0, stroke);
  a.evaluations = a.attraction.evaluations;
  if (!preset.empty()) {
    auto printed = p;
    printed.local.beta1 = a.beta1_printed;
    const auto eps_printed = control::attraction_level(printed, 0.0, stroke);
    a.attraction_with_printed_beta1 = eps_printed.epsilon;
    a.evaluations += eps_printed.evaluations;
    a.attraction_thesis = preset == "pre-prototype" ? 9.7e-7 : 4.5e-7;
  }
  a.alpha_bound = control::alpha_ratio_bound(p.model, stroke);
  a.ml_bound = control::ml_bound(p.model, stroke);
  a.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  a.alpha_ratio = p.global.alpha2 / p.global.lambda2;
  // M_l of (4.27) is the exponential load's (4.2); a spline load has none (its steepest slope is reported)
  a.ml = p.model.load.basis.kind() == physics::LoadBasisKind::Exponential ? p.model.load.basis.exponential_params().m
                                                                           : std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i <= 250; ++i) a.load_slope_max = std::max(a.load_slope_max, p.model.load.force_slope(stroke * i / 250.0));
  a.beta1_used = p.local.beta1;
  // the design needs alpha_1 = beta_1 k^2: the printed beta_1 of a preset, else the one in force
  const double beta1 = preset.empty() ? p.local.beta1 : a.beta1_printed;
  a.alpha1_equals_beta1_k2 = std::abs(p.local.alpha1 - beta1 * p.local.k * p.local.k) <= 1e-9 * p.local.alpha1;
  a.method =
      "epsilon: min of V1 on the boundary |a(xi)| = R T0 Umax over rays from xi = 0 (first crossing by march + "
      "bisection), multistart (400 directions x 26 references) + Nelder-Mead over (direction, x1*); alpha bound: min of " +
      fmt::format("the right-hand side of (4.32) on a 201 x 201 grid of (x1, x1*) in [0, {:g} mm]^2 (the stroke) refined by "
                  "Nelder-Mead, L'Hospital limit on the diagonal", 1e3 * stroke);
  return a;
}
}  // namespace

Analysis analyze(const std::string& preset) {
  const auto p = control::controller_preset(preset);
  if (!p) throw InputError("--preset", 0, 0, preset, "unknown controller preset (pre-prototype, prototype)");
  return analyze_params(*p, preset, preset, 0.025);  // the thesis's actuator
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
  return analyze_params(*p, where, as_preset ? s.controller_preset : "", s.config.plant.stroke);
}

Record Analysis::record() const {
  const auto& xi = attraction.xi_worst;
  return {{"preset", {preset}},
          {"attraction_level", {attraction.epsilon}},
          {"stroke_m", {stroke}},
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
  b.requirement = s.config.metrics;
  return b;
}

bool BoundReport::impossible(const sim::StepBound& st) const noexcept {
  const double required = requirement.required_reach_time(std::abs(st.to - st.from));
  return requirement.judged(st.to) && !(st.reached && st.reach_time <= required);
}

long BoundReport::impossible_steps() const noexcept {
  long n = 0;
  for (const auto& st : bound.steps) n += (st.t_start < cycle_length && impossible(st)) ? 1 : 0;
  return n;
}

Record BoundReport::record() const {
  std::vector<Record> steps;
  for (const auto& st : bound.steps) {
    if (st.t_start >= cycle_length) continue;  // one cycle's steps (the cycles repeat)
    steps.push_back({{"t_start_s", {st.t_start}}, {"from_m", {st.from}}, {"to_m", {st.to}}, {"tolerance_m", {st.tolerance}},
                     {"reached", {st.reached}}, {"min_reach_time_s", {st.reach_time}}, {"error_integral_m_s", {st.error_integral}},
                     {"judged", {requirement.judged(st.to)}},
                     {"required_reach_time_s", {requirement.required_reach_time(std::abs(st.to - st.from))}},
                     {"impossible", {impossible(st)}}});
  }
  return {{"scenario", {scenario}},
          {"plant", {plant}},
          {"supply_delay_s", {supply_delay}},
          {"exhaust_delay_s", {exhaust_delay}},
          {"duration_s", {bound.duration}},
          {"floor_mean_abs_position_error_m", {bound.floor_mean_abs_error}},
          {"impossible_steps", {impossible_steps()}},
          {"steps", {steps}}};
}

}  // namespace epclutch::app
