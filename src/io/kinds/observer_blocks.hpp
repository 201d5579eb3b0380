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

//! A [low, high] pair of bounds (low < high, or low <= high where `equal`).
inline void read_bounds(detail::Reader& r, std::string_view key, double& lo, double& hi, bool equal = false,
                        const detail::Range& range = {}) {
  if (auto b = r.numbers(key, 2, 2, range)) {
    if (equal ? !((*b)[1] >= (*b)[0]) : !((*b)[1] > (*b)[0])) {
      r.fail(key, equal ? "must be [low, high] with low <= high" : "must be [low, high] with low < high");
    }
    lo = (*b)[0];
    hi = (*b)[1];
  }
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
  static std::span<const NumberKey<estimation::LoadAdaptation>> numbers();
  static const KeyBlock& block() {
    static const KeyBlock b = [] {
      KeyBlock k{"the load adaptation (5.14), (5.17)", {{"boost_zone_m", "[low, high]", "-", "where Gamma is boosted (6.1.1)"}}};
      for (auto& row : rows(numbers())) k.rows.push_back(std::move(row));
      return k;
    }();
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) {
    read_bounds(r, "boost_zone_m", p.adaptation.boost_low, p.adaptation.boost_high, true, detail::kNonNegative);
    schema::read(r, numbers(), p.adaptation);
  }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) {
    w.kv("boost_zone_m", pair(p.adaptation.boost_low, p.adaptation.boost_high));
    schema::write(w.o, numbers(), p.adaptation);
  }
};

struct FreezeBlock {
  static std::span<const NumberKey<estimation::FreezeRule>> numbers();
  static const KeyBlock& block() {
    static const KeyBlock b = [] {
      KeyBlock k{"the freeze rule (5.3.3)",
                 {{"freeze_debounce", "integer in [1, 1000]", "-", "consecutive samples over the threshold before adaptation"}}};
      for (auto& row : rows(numbers())) k.rows.push_back(std::move(row));
      return k;
    }();
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) {
    if (auto d = r.integer("freeze_debounce", 1, 1000)) p.freeze.debounce = static_cast<int>(*d);
    schema::read(r, numbers(), p.freeze);
    if (std::lround(p.freeze.window / p.base.sample_period) > estimation::FreezeRule::kMaxWindow) {
      r.fail("freeze_window_s", "spans more than " + std::to_string(estimation::FreezeRule::kMaxWindow) + " samples");
    }
  }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) {
    w.o << "freeze_debounce = " << p.freeze.debounce << "\n";
    schema::write(w.o, numbers(), p.freeze);
  }
};

struct ProjectionBlock {
  static const KeyBlock& block() {
    static const KeyBlock b{"the projection",
                            {{"theta_bounds", "[low, high]", "-", "projection of each theta_hat_i"},
                             {"d_bounds", "[low, high]", "-", "projection of D_hat"}}};
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) {
    auto& b = projection_of(p);
    read_bounds(r, "theta_bounds", b.theta_min, b.theta_max);
    read_bounds(r, "d_bounds", b.d_min, b.d_max);
  }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) {
    const auto& b = projection_of(p);
    w.kv("theta_bounds", pair(b.theta_min, b.theta_max));
    w.kv("d_bounds", pair(b.d_min, b.d_max));
  }
};

struct GradientBlock {
  static std::span<const NumberKey<double>> f0();
  static std::span<const NumberKey<estimation::GradientGains>> numbers();
  static const KeyBlock& block() {
    static const KeyBlock b = [] {
      KeyBlock k{"the gradient method (Figure 5.7)", {{"f_bounds", "[low, high]", "-", "projection of F_hat"}}};
      for (auto part : {rows(f0()), rows(numbers())}) k.rows.insert(k.rows.end(), part.begin(), part.end());
      return k;
    }();
    return b;
  }
  template <class P>
  static void read(detail::Reader& r, Scenario&, P& p) {
    read_bounds(r, "f_bounds", p.gradient.f_min, p.gradient.f_max);
    schema::read(r, f0(), p.f0);
    schema::read(r, numbers(), p.gradient);
  }
  template <class P>
  static void write(const Lines& w, const WriteContext&, const P& p) {
    w.kv("f_bounds", pair(p.gradient.f_min, p.gradient.f_max));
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
