// SPDX-License-Identifier: Apache-2.0
#pragma once
// The blocks of [observer] keys, each described once and read into (and written from) the part
// of a kind's parameters it sets: the observer-design model and timing (ObserverModel, theta0,
// d0), the injection gains (5.6), the position filter (5.23a), the load adaptation (5.14),
// (5.17), the freeze rule (5.3.3), the projection, the gradient method (Figure 5.7), the
// noise-robust adaptation (7.2) and the Kalman noise. A kind lists the blocks it has
// (observers.hpp); reading goes through them in that order, the design model first.
#include <algorithm>
#include <cmath>

#include "epclutch/estimation/estimators.hpp"
#include "../kind_schema.hpp"
#include "../observer_table.hpp"

namespace epclutch::io::schema {

//! The initial (or, reduced-order, fixed) load weights and viscous friction of a kind (const
//! where P is).
template <class P>
auto& theta0_of(P& p) {
  if constexpr (requires { p.theta0; }) {
    return p.theta0;
  } else {
    return p.theta;
  }
}
template <class P>
auto& d0_of(P& p) {
  if constexpr (requires { p.d0; }) {
    return p.d0;
  } else {
    return p.d;
  }
}
//! Where a kind keeps its projection bounds (theta_min, theta_max, d_min, d_max).
template <class P>
auto& projection_of(P& p) {
  if constexpr (requires { p.adaptation; }) {
    return p.adaptation;
  } else if constexpr (requires { p.gradient; }) {
    return p.gradient;
  } else {
    return p.bounds;
  }
}

//! The projection bounds of a kind's projection part B (LoadAdaptation, GradientGains, the
//! Kalman filters' bounds: the same members, the same defaults).
template <class B>
std::span<const PairKey<B>> projection_keys() {
  static const std::array<PairKey<B>, 2> k = {{
      {"theta_bounds", [](B& b) -> double& { return b.theta_min; }, [](B& b) -> double& { return b.theta_max; }, false, {}, "-",
       "projection of each theta_hat_i"},
      {"d_bounds", [](B& b) -> double& { return b.d_min; }, [](B& b) -> double& { return b.d_max; }, false, {}, "N s/m", "projection of D_hat"},
  }};
  return k;
}

struct ModelBlock {
  static std::span<const NumberKey<double>> d0();
  static std::span<const NumberKey<estimation::ObserverModel>> timing();
  static const KeyBlock& block() {
    static const KeyBlock b = [] {
      KeyBlock k{"the observer-design model and timing",
                 {{"model", "name, file or table", "-",
                   "the observer-design model: a plant preset, \"plant\" (the default), a scenario file (its [plant]) or a table of [plant] keys"},
                  {"theta0", "array of numbers", "-", "initial theta_hat (reduced-order: the fixed theta)"}}};
      for (auto part : {rows(d0()), rows(timing())}) k.rows.insert(k.rows.end(), part.begin(), part.end());
      return k;
    }();
    return b;
  }
  //! The model (observer.model, else the scenario's plant), the valves' delays (else [valves]),
  //! the timing; the initial estimates default to the design model's (an ECU knows its model).
  template <class P>
  static void read(detail::Reader& r, Scenario& s, P& p) {
    auto& b = p.base;
    b.model = detail::read_design_model(r, "model", s.config.plant, s.observer_model, s.observer_model_preset);
    b.model.friction.deflection_damping = 0.0;  // the observer-design model (5.1) has no D_z
    b.valves = s.config.valves;
    b.sample_period = s.config.sensors.sample_period;
    const auto n = static_cast<std::size_t>(b.model.load.basis.size());
    auto& theta = theta0_of(p);
    theta = b.model.load.theta;
    d0_of(p) = b.model.friction.viscous;
    if constexpr (requires { p.f0; }) p.f0 = b.model.friction.coulomb;
    if (auto th = r.numbers("theta0", n, n)) {
      theta = {};
      std::copy(th->begin(), th->end(), theta.begin());
    }
    const bool step_given = r.has("step_s");
    for (const auto& k : d0()) r.number_into(k.key, d0_of(p), k.range);
    schema::read(r, timing(), b);
    const double period = b.sample_period;
    if (const double ratio = period / b.step; !step_given && std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
      // not set: the largest step up to the default that divides the sample period (0.15 ms: 75 us)
      b.step = period / std::max(1.0, std::ceil(ratio - 1e-9));
    }
    const double ratio = period / b.step;
    if (b.step > period * (1 + 1e-12) || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
      r.fail("step_s", "= " + detail::show(b.step) + " s must divide the sample period " + detail::show(period) + " s, e.g. " +
                           detail::show(period / std::max(1.0, std::ceil(ratio - 1e-9))) + " s");
    }
  }
  template <class P>
  static void write(const Lines& w, const WriteContext& c, const P& p) {
    write_model_name(w, c.scenario.observer_model);
    const auto& theta = theta0_of(p);
    w.kv("theta0", array(theta.data(), static_cast<std::size_t>(p.base.model.load.basis.size())));
    for (const auto& k : d0()) w.kd(k.key, d0_of(p));
    schema::write(w.o, timing(), p.base);
  }
};

struct InjectionBlock {
  static std::span<const NumberKey<estimation::ObserverModel>> numbers();
  static const KeyBlock& block() {
    static const KeyBlock b{"the injection gains (5.6)", rows(numbers())};
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) { schema::read(r, numbers(), p.base); }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) { schema::write(w.o, numbers(), p.base); }
};

struct PositionFilterBlock {
  static std::span<const NumberKey<double>> numbers();
  static const KeyBlock& block() {
    static const KeyBlock b{"the position filter (5.23a)", rows(numbers())};
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) { schema::read(r, numbers(), p.l_y); }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) { schema::write(w.o, numbers(), p.l_y); }
};

struct AdaptationBlock {
  using A = estimation::LoadAdaptation;
  static std::span<const NumberKey<A>> numbers();
  static std::span<const PairKey<A>> pairs() {
    static const std::array<PairKey<A>, 1> k = {{{"boost_zone_m", [](A& a) -> double& { return a.boost_low; },
                                                      [](A& a) -> double& { return a.boost_high; }, true, detail::kNonNegative, "m",
                                                      "where Gamma is boosted (6.1.1)"}}};
    return k;
  }
  static const KeyBlock& block() {
    static const KeyBlock b = [] {
      KeyBlock k{"the load adaptation (5.14), (5.17)", rows(pairs())};
      append_rows(k.rows, rows(numbers()));
      return k;
    }();
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) {
    schema::read(r, pairs(), p.adaptation);
    schema::read(r, numbers(), p.adaptation);
  }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) {
    schema::write(w.o, pairs(), p.adaptation);
    schema::write(w.o, numbers(), p.adaptation);
  }
};

struct FreezeBlock {
  using F = estimation::FreezeRule;
  static std::span<const NumberKey<F>> numbers();
  static std::span<const IntegerKey<F>> integers() {
    static const std::array<IntegerKey<F>, 1> k = {
        {{"freeze_debounce", [](F& f) -> int& { return f.debounce; }, 1, 1000, "consecutive samples over the threshold before adaptation"}}};
    return k;
  }
  static const KeyBlock& block() {
    static const KeyBlock b = [] {
      KeyBlock k{"the freeze rule (5.3.3)", rows(integers())};
      append_rows(k.rows, rows(numbers()));
      return k;
    }();
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) {
    schema::read(r, integers(), p.freeze);
    schema::read(r, numbers(), p.freeze);
    if (std::lround(p.freeze.window / p.base.sample_period) > estimation::FreezeRule::kMaxWindow) {
      r.fail("freeze_window_s", "spans more than " + std::to_string(estimation::FreezeRule::kMaxWindow) + " samples");
    }
  }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) {
    schema::write(w.o, integers(), p.freeze);
    schema::write(w.o, numbers(), p.freeze);
  }
};

struct ProjectionBlock {
  static const KeyBlock& block() {
    static const KeyBlock b{"the projection", rows(projection_keys<estimation::LoadAdaptation>())};
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) {
    auto& b = projection_of(p);
    schema::read(r, projection_keys<std::decay_t<decltype(b)>>(), b);
  }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) {
    const auto& b = projection_of(p);
    schema::write(w.o, projection_keys<std::decay_t<decltype(b)>>(), b);
  }
};

struct GradientBlock {
  using G = estimation::GradientGains;
  static std::span<const NumberKey<double>> f0();
  static std::span<const NumberKey<G>> numbers();
  static std::span<const PairKey<G>> pairs() {
    static const std::array<PairKey<G>, 1> k = {
        {{"f_bounds", [](G& g) -> double& { return g.f_min; }, [](G& g) -> double& { return g.f_max; }, false, {}, "N", "projection of F_hat"}}};
    return k;
  }
  static const KeyBlock& block() {
    static const KeyBlock b = [] {
      KeyBlock k{"the gradient method (Figure 5.7)", rows(pairs())};
      append_rows(k.rows, rows(f0()));
      append_rows(k.rows, rows(numbers()));
      return k;
    }();
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) {
    schema::read(r, pairs(), p.gradient);
    schema::read(r, f0(), p.f0);
    schema::read(r, numbers(), p.gradient);
  }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) {
    schema::write(w.o, pairs(), p.gradient);
    schema::write(w.o, f0(), p.f0);
    schema::write(w.o, numbers(), p.gradient);
  }
};

struct RobustBlock {
  static std::span<const NumberKey<estimation::NoiseRobustAdaptation>> numbers();
  static const KeyBlock& block() {
    static const KeyBlock b{"the noise-robust adaptation (7.2)", rows(numbers())};
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) { schema::read(r, numbers(), p.robust); }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) { schema::write(w.o, numbers(), p.robust); }
};

struct KalmanBlock {
  static std::span<const NumberKey<estimation::KalmanNoise>> numbers();
  static const KeyBlock& block() {
    static const KeyBlock b{"the Kalman noise", rows(numbers())};
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) { schema::read(r, numbers(), p.noise); }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) { schema::write(w.o, numbers(), p.noise); }
};

//! The schema of an observer kind made of blocks: read in their order (the design model first),
//! written in their order, then the design model's [observer.model] table where it is one.
template <class P, class... Blocks>
struct ObserverKindSchema {
  static std::vector<const KeyBlock*> blocks() { return {&Blocks::block()...}; }
  static void read(detail::Reader& r, Scenario& s, P& p) { (Blocks::read(r, s, p), ...); }
  static void write(const Lines& w, const WriteContext& c, const P& p) {
    (Blocks::write(w, c, p), ...);
    write_model_table(w, "observer", c.scenario.observer_model, c.scenario.observer_model_preset, p.base.model);
  }
};

//! The schema of an estimator kind without keys (the sensors, the true state).
template <class P>
struct NoKeysSchema {
  static std::vector<const KeyBlock*> blocks() { return {}; }
  static void read(detail::Reader&, Scenario&, P&) {}
  static void write(const Lines&, const WriteContext&, const P&) {}
};

}  // namespace epclutch::io::schema
