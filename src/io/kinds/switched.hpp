// SPDX-License-Identifier: Apache-2.0
#pragma once
// The schema of the switched controllers of Chapter 4, [controller] kind = "local", "global" and
// "dual-mode": the Table 4.3 preset, the control-design model (4.1)-(4.2), the deadband and each
// law's gains; dual-mode's epsilon (4.41), given or "auto" (the attraction analysis).
#include <algorithm>

#include "epclutch/control/presets.hpp"
#include "epclutch/control/switched.hpp"
#include "epclutch/plant/presets.hpp"
#include "../observer_table.hpp"
#include "shared.hpp"

namespace epclutch::io::schema {

inline const KeyBlock& switched_design_block() {
  static const KeyBlock b = [] {
    KeyBlock k{"the switched design (Table 4.3)",
               {{"preset", "name", "-", "required: the Table 4.3 tuning, one of the controller presets"},
                {"load_basis", "name", "the preset's (`exponential`)", "the control model's load (the observer's basis to use its theta_hat)"}}};
    append_rows(k.rows, rows(exponential_load(), "the controller preset"));
    k.rows.push_back({"theta", "array of numbers", "the basis's (the plant's where it has that basis)", "the control model's load weights (spline bases)"});
    append_rows(k.rows, rows(control_model(), "the controller preset"));
    return k;
  }();
  return b;
}
inline const KeyBlock& local_gains_block() {
  static const KeyBlock b{"the local controller (4.8)-(4.18)", rows(local_gains(), "the controller preset")};
  return b;
}
inline const KeyBlock& global_gains_block() {
  static const KeyBlock b{"the global controller (4.28)", rows(global_gains(), "the controller preset")};
  return b;
}
inline const KeyBlock& epsilon_block() {
  static const KeyBlock b{"the dual-mode switch (4.41)",
                          {{"epsilon", "number > 0 or \"auto\"", "-", "the attraction level of (4.41); auto (the default): from the analysis"}}};
  return b;
}

//! The keys of one switched kind P (its gains: `local`, `global`, `epsilon` where P has them).
template <class P>
struct SwitchedSchema {
  static constexpr bool kLocal = requires(P p) { p.local; };
  static constexpr bool kGlobal = requires(P p) { p.global; };
  static constexpr bool kEpsilon = requires(P p) { p.epsilon; };

  static std::vector<const KeyBlock*> blocks() {
    std::vector<const KeyBlock*> b = {&switched_design_block(), &deadband_block()};
    if (kLocal) b.push_back(&local_gains_block());
    if (kGlobal) b.push_back(&global_gains_block());
    if (kEpsilon) b.push_back(&epsilon_block());
    return b;
  }

  static void read(detail::Reader& r, Scenario& s, P& p) {
    const auto preset = r.string("preset", kControllerPresets);
    if (!preset) {
      r.fail("preset", "required for kind = \"" + std::string(P::kName) +
                           "\": the Table 4.3 tuning, \"pre-prototype\" or \"prototype\" (its keys may then be changed one by one)");
    }
    s.controller_preset = *preset;
    control::SwitchedControllerParams c = *control::controller_preset(s.controller_preset);
    schema::read(r, deadband(), c.deadband);
    if (kLocal) schema::read(r, local_gains(), c.local);
    if (kGlobal) schema::read(r, global_gains(), c.global);
    schema::read(r, control_model(), c.model);
    read_load(r, s, c.model.load);
    s.epsilon_auto = false;
    if constexpr (kEpsilon) {
      // epsilon = "auto" (the default) is computed in parse_document once everything else has
      // been validated: the analysis takes about a second, a typo elsewhere should not wait for it
      s.epsilon_auto = true;
      if (const toml::node* n = r.get("epsilon")) {
        if (n->is_string()) {
          if (*n->value<std::string>() != "auto") r.fail(n, "epsilon", "must be \"auto\" or a number > 0");
        } else {
          c.epsilon = r.to_number(n, "epsilon", detail::kPositive);
          s.epsilon_auto = false;
        }
      }
    }
    p = P::of(c);
  }

  //! The control model's load: the exponential (4.2) of its preset, or a spline basis (Chapter
  //! 6, where an adaptive observer supplies theta_hat); its own theta defaults to the plant's.
  static void read_load(detail::Reader& r, const Scenario& s, physics::LoadModel& load) {
    if (auto b = r.string("load_basis", kLoadBases)) {
      const auto bk = detail::basis_kind(r, "load_basis", *b);
      if (bk != physics::LoadBasisKind::Exponential) {
        load = s.config.plant.load.basis.kind() == bk ? s.config.plant.load : plant::default_load(bk);
      }
    }
    if (load.basis.kind() == physics::LoadBasisKind::Exponential) {
      physics::ExponentialLoadParams e = load.basis.exponential_params();
      schema::read(r, exponential_load(), e);
      load.basis = physics::LoadBasis::exponential(e);
    } else {
      for (const auto& k : exponential_load()) {
        if (r.has(k.key)) r.fail(k.key, "applies only to load_basis = \"exponential\"");
      }
    }
    const auto nth = static_cast<std::size_t>(load.basis.size());
    if (auto th = r.numbers("theta", nth, nth)) {
      load.theta = {};
      std::copy(th->begin(), th->end(), load.theta.begin());
    }
  }

  static void write(const Lines& w, const WriteContext& c, const P& p) {
    w.ks("preset", c.scenario.controller_preset);
    schema::write(w.o, deadband(), p.deadband);
    if constexpr (kEpsilon) {
      if (c.scenario.epsilon_auto) w.o << "# epsilon computed by the attraction analysis (epsilon = \"auto\")\n";
      w.kd("epsilon", p.epsilon);
    }
    if constexpr (kLocal) schema::write(w.o, local_gains(), p.local);
    if constexpr (kGlobal) schema::write(w.o, global_gains(), p.global);
    schema::write(w.o, control_model(), p.model);
    write_load(w, p.model.load, false);
  }
};

template <>
struct KindSchema<control::LocalControllerParams> : SwitchedSchema<control::LocalControllerParams> {};
template <>
struct KindSchema<control::GlobalControllerParams> : SwitchedSchema<control::GlobalControllerParams> {};
template <>
struct KindSchema<control::DualModeControllerParams> : SwitchedSchema<control::DualModeControllerParams> {};

}  // namespace epclutch::io::schema
