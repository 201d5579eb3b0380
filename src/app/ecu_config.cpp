// SPDX-License-Identifier: Apache-2.0
#include "epclutch/app/ecu_config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <type_traits>
#include <utility>
#include <variant>

#include "epclutch/io/errors.hpp"
#include "epclutch/sim/ecu.hpp"
#include "epclutch/sim/loop.hpp"

namespace epclutch::app {
namespace {

//! One value of the configuration: a number, a record of named fields (designated initialisers),
//! a record initialised by position (a struct with a base: C++ has no designators for a base),
//! or a std::array.
struct Node {
  enum class Kind { Leaf, Record, Positional, Array } kind = Kind::Leaf;
  std::string name;       //!< the field's name in its record
  std::string cpp;        //!< a leaf's C++ literal
  nlohmann::json json;    //!< a leaf's JSON value
  std::string before, after;  //!< C++ around a record's braces (a constructor call)
  bool base = false;      //!< a base of a positional record: its fields are the record's in JSON
  std::vector<Node> items;
};

Node named(const char* name, Node n) {
  n.name = name;
  return n;
}
Node record(std::vector<Node> items) {
  Node n;
  n.kind = Node::Kind::Record;
  n.items = std::move(items);
  return n;
}
//! A struct whose only member is its base (the kinds that share their parameters).
Node derived(Node base) {
  base.base = true;
  base.name = "base";
  Node n;
  n.kind = Node::Kind::Positional;
  n.items.push_back(std::move(base));
  return n;
}

Node node(double v) {
  Node n;
  if (std::isnan(v)) {
    n.cpp = "std::numeric_limits<double>::quiet_NaN()";
    n.json = "nan";
  } else if (std::isinf(v)) {
    n.cpp = v > 0 ? "std::numeric_limits<double>::infinity()" : "-std::numeric_limits<double>::infinity()";
    n.json = v > 0 ? "inf" : "-inf";
  } else {
    n.cpp = fmt::format("{}", v);  // the shortest decimal that reads back as v
    if (n.cpp.find_first_of(".en") == std::string::npos) n.cpp += ".0";
    n.json = v;
  }
  return n;
}
Node node(int v) {
  Node n;
  n.cpp = fmt::format("{}", v);
  n.json = v;
  return n;
}
Node node(bool v) {
  Node n;
  n.cpp = v ? "true" : "false";
  n.json = v;
  return n;
}
Node enum_node(std::string cpp, std::string json) {
  Node n;
  n.cpp = std::move(cpp);
  n.json = std::move(json);
  return n;
}

Node node(const physics::PiecewisePolynomial& p);
template <class T, std::size_t N>
Node node(const std::array<T, N>& a) {
  Node n;
  n.kind = Node::Kind::Array;
  for (const T& x : a) n.items.push_back(node(x));
  return n;
}

#define F(member) named(#member, node(p.member))

Node node(const physics::PiecewisePolynomial& p) { return record({F(pieces), F(breaks), F(origin), F(c)}); }
Node node(const physics::ExponentialLoadParams& p) { return record({F(k), F(l), F(m)}); }
Node node(const physics::LoadBasis::Parts& p) {
  const std::string kind = p.kind == physics::LoadBasisKind::ThesisCh3   ? "ThesisCh3"
                           : p.kind == physics::LoadBasisKind::AppendixA ? "AppendixA"
                                                                         : "Exponential";
  return record({named("kind", enum_node("epclutch::physics::LoadBasisKind::" + kind, std::string(physics::LoadBasis::name_of(p.kind)))),
                 F(n), F(n_knots), F(knots), F(fn), F(exp)});
}
Node node(const physics::LoadBasis& b) {
  Node n = node(b.parts());
  n.before = "epclutch::physics::LoadBasis(epclutch::physics::LoadBasis::Parts";
  n.after = ")";
  return n;
}
Node node(const physics::LoadModel& p) { return record({F(basis), F(theta)}); }
Node node(const physics::ChamberParams& p) {
  return record({F(area_a), F(area_b), F(area_rod), F(volume_a0), F(volume_b0), F(ambient_pressure), F(gas_constant), F(temperature)});
}
Node node(const physics::FlowParams& p) {
  return record({F(density), F(supply_pressure), F(conductance_supply), F(conductance_exhaust), F(conductance_restriction), F(b_supply),
                 F(b_exhaust), F(b_in), F(b_out), F(critical_ratio), F(duty_start_supply), F(duty_full_supply), F(duty_start_exhaust),
                 F(duty_full_exhaust)});
}
Node node(const physics::FrictionParams& p) { return record({F(viscous), F(coulomb), F(stiffness), F(deflection_damping)}); }
Node node(const plant::PlantParams& p) {
  return record({F(mass), F(chamber), F(flow), F(friction), F(load), F(stroke), F(initial_position)});
}
Node node(const plant::ValveSetParams& p) { return record({F(supply_delay), F(exhaust_delay), F(min_open_interval)}); }

// the estimators
Node node(const estimation::ObserverModel& p) { return record({F(model), F(valves), F(step), F(sample_period), F(l_v), F(l_m), F(y_reject)}); }
Node node(const estimation::FreezeRule& p) { return record({F(threshold), F(window), F(debounce)}); }
Node node(const estimation::LoadAdaptation& p) {
  return record({F(gamma), F(gamma_boost), F(boost_low), F(boost_high), F(gamma_d), F(theta_min), F(theta_max), F(d_min), F(d_max)});
}
Node node(const estimation::GradientGains& p) {
  return record({F(t_d), F(lambda_theta), F(lambda_d), F(lambda_f), F(theta_min), F(theta_max), F(d_min), F(d_max), F(f_min), F(f_max)});
}
Node node(const estimation::NoiseRobustAdaptation& p) { return record({F(dead_zone), F(stop_band), F(leakage)}); }
Node node(const estimation::KalmanNoise& p) {
  return record({F(measurement_std), F(measurement_bias), F(position_std), F(force_std), F(flow_std), F(flow_relative_std), F(deflection_std),
                 F(theta_rate_std), F(d_rate_std), F(theta0_std), F(d0_std), F(innovation_gate), F(adaptive_noise_max), F(nis_window),
                 F(flow_scale0_std), F(flow_scale_rate_std), F(flow_scale_min), F(flow_scale_max)});
}
Node node(const estimation::KalmanBounds& p) { return record({F(theta_min), F(theta_max), F(d_min), F(d_max)}); }
Node node(const estimation::KalmanParams& p) { return record({F(base), F(noise), F(bounds), F(freeze), F(theta0), F(d0)}); }
Node node(const estimation::ChamberVolume& p) { return record({F(volume0), F(area)}); }
Node node(const estimation::SensorFeedbackParams& p) {
  return record({F(initial_position), F(velocity), F(velocity_filter_pole), F(sample_period), F(volume)});
}
Node node(const estimation::ReducedOrderObserverParams& p) { return record({F(base), F(theta), F(d)}); }
Node node(const estimation::AdaptiveReducedOrderObserverParams& p) { return record({F(base), F(adaptation), F(freeze), F(theta0), F(d0)}); }
Node node(const estimation::FullOrderObserverParams& p) { return record({F(base), F(l_y), F(adaptation), F(freeze), F(theta0), F(d0)}); }
Node node(const estimation::FilteredFullOrderObserverParams& p) {
  return record({F(base), F(l_y), F(adaptation), F(robust), F(freeze), F(theta0), F(d0)});
}
Node node(const estimation::GradientObserverParams& p) { return record({F(base), F(gradient), F(freeze), F(theta0), F(d0), F(f0)}); }
Node node(const estimation::ExtendedKalmanFilterParams& p) { return derived(node(static_cast<const estimation::KalmanParams&>(p))); }
Node node(const estimation::UnscentedKalmanFilterParams& p) { return derived(node(static_cast<const estimation::KalmanParams&>(p))); }

// the controllers
Node node(const control::ControlModelParams& p) {
  return record({F(mass), F(area), F(ambient_pressure), F(supply_pressure), F(temperature), F(gas_constant), F(volume0), F(viscous), F(conductance),
                 F(density), F(load)});
}
Node node(const control::LocalGains& p) { return record({F(k), F(alpha1), F(beta1), F(lambda1), F(b)}); }
Node node(const control::GlobalGains& p) { return record({F(alpha2), F(lambda2)}); }
Node node(const control::SwitchedControllerParams& p) { return record({F(model), F(local), F(global), F(epsilon), F(deadband)}); }
Node node(const control::LocalControllerParams& p) { return record({F(model), F(local), F(deadband)}); }
Node node(const control::GlobalControllerParams& p) { return record({F(model), F(global), F(deadband)}); }
Node node(const control::DualModeControllerParams& p) { return derived(node(static_cast<const control::SwitchedControllerParams&>(p))); }
Node node(const control::PdPwmParams& p) {
  return record({F(kp), F(kd), F(derivative_tau), F(deadband), F(duty_start), F(duty_full), F(sample_period)});
}
Node node(const control::PredictiveSettings& p) {
  return record({F(horizon), F(max_hold), F(step), F(band), F(opening_price), F(terminal_weight), F(sample_period), F(budget), F(rest_window),
                 F(corrections_from_rest), F(measured_position), F(hold_filter), F(sub_sample_closing), F(landing_rate), F(landing_min_travel),
                 F(landing_lead), F(max_brake), F(brake_min_travel), F(brake_band), F(brake_after)});
}
Node node(const control::PredictiveControllerParams& p) { return record({F(prediction_model), F(prediction_valves), F(settings)}); }

// the fault monitor
Node node(const estimation::FaultMonitorParams& p) {
  return record({F(stroke), F(sample_period), F(range_margin), F(range_samples), F(rate_limit), F(rate_count), F(rate_window), F(stuck_samples),
                 F(noise_std), F(noise_block), F(noise_fraction), F(response_time), F(response_motion), F(stop_pressure_margin), F(stop_time),
                 F(stop_position), F(ambient_pressure), F(residual_limit), F(residual_time), F(reset_count), F(reset_window)});
}
Node node(const sim::Supervision& p) {
  return record({F(enabled), F(monitor),
                 named("safe_action", p.safe_action == sim::SafeAction::Vent ? enum_node("epclutch::sim::SafeAction::Vent", "vent")
                                                                             : enum_node("epclutch::sim::SafeAction::Hold", "hold"))});
}
#undef F

//! The C++ type of each kind the ECU runs (nullptr: none).
template <class P>
constexpr const char* cpp_type() {
  using namespace estimation;
  using namespace control;
  if constexpr (std::is_same_v<P, SensorFeedbackParams>) return "epclutch::estimation::SensorFeedbackParams";
  else if constexpr (std::is_same_v<P, ReducedOrderObserverParams>) return "epclutch::estimation::ReducedOrderObserverParams";
  else if constexpr (std::is_same_v<P, AdaptiveReducedOrderObserverParams>) return "epclutch::estimation::AdaptiveReducedOrderObserverParams";
  else if constexpr (std::is_same_v<P, FullOrderObserverParams>) return "epclutch::estimation::FullOrderObserverParams";
  else if constexpr (std::is_same_v<P, FilteredFullOrderObserverParams>) return "epclutch::estimation::FilteredFullOrderObserverParams";
  else if constexpr (std::is_same_v<P, GradientObserverParams>) return "epclutch::estimation::GradientObserverParams";
  else if constexpr (std::is_same_v<P, ExtendedKalmanFilterParams>) return "epclutch::estimation::ExtendedKalmanFilterParams";
  else if constexpr (std::is_same_v<P, UnscentedKalmanFilterParams>) return "epclutch::estimation::UnscentedKalmanFilterParams";
  else if constexpr (std::is_same_v<P, LocalControllerParams>) return "epclutch::control::LocalControllerParams";
  else if constexpr (std::is_same_v<P, GlobalControllerParams>) return "epclutch::control::GlobalControllerParams";
  else if constexpr (std::is_same_v<P, DualModeControllerParams>) return "epclutch::control::DualModeControllerParams";
  else if constexpr (std::is_same_v<P, PdPwmParams>) return "epclutch::control::PdPwmParams";
  else if constexpr (std::is_same_v<P, PredictiveControllerParams>) return "epclutch::control::PredictiveControllerParams";
  else return nullptr;
}

//! The kind's C++ type and its value (the type nullptr: not an ECU kind).
template <class Variant>
std::pair<const char*, Node> described(const Variant& v) {
  return std::visit(
      [](const auto& p) -> std::pair<const char*, Node> {
        using P = std::decay_t<decltype(p)>;
        if constexpr (cpp_type<P>() != nullptr) {
          return {cpp_type<P>(), node(p)};
        } else {
          return {nullptr, Node{}};
        }
      },
      v);
}

// C++
void write_cpp(const Node& n, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  const std::string close(static_cast<std::size_t>(indent), ' ');
  switch (n.kind) {
    case Node::Kind::Leaf: out += n.cpp; return;
    case Node::Kind::Array: {
      const bool flat = !n.items.empty() && n.items.front().kind == Node::Kind::Leaf;
      out += "{{";
      for (std::size_t i = 0; i < n.items.size(); ++i) {
        if (!flat) out += "\n" + pad;
        write_cpp(n.items[i], indent + 2, out);
        if (i + 1 < n.items.size()) out += flat ? ", " : ",";
      }
      out += flat ? "}}" : "\n" + close + "}}";
      return;
    }
    case Node::Kind::Record:
    case Node::Kind::Positional: {
      out += n.before + "{";
      for (std::size_t i = 0; i < n.items.size(); ++i) {
        out += "\n" + pad;
        out += n.kind == Node::Kind::Record ? "." + n.items[i].name + " = " : "/* " + n.items[i].name + " */ ";
        write_cpp(n.items[i], indent + 2, out);
        if (i + 1 < n.items.size()) out += ",";
      }
      out += "\n" + close + "}" + n.after;
      return;
    }
  }
}

// JSON: the fields by name, a base's merged into the record
nlohmann::json to_json(const Node& n) {
  switch (n.kind) {
    case Node::Kind::Leaf: return n.json;
    case Node::Kind::Array: {
      nlohmann::json a = nlohmann::json::array();
      for (const Node& i : n.items) a.push_back(to_json(i));
      return a;
    }
    case Node::Kind::Record:
    case Node::Kind::Positional: {
      nlohmann::json o = nlohmann::json::object();
      for (const Node& i : n.items) {
        if (i.base) {
          o.update(to_json(i));
        } else {
          o[i.name] = to_json(i);
        }
      }
      return o;
    }
  }
  return {};
}

std::string cpp_text(const Node& n) {
  std::string s;
  write_cpp(n, 0, s);
  return s;
}

// members of an aggregate: how many initialisers it takes (each converts to whatever a member is)
struct AnyMember {
  template <class T>
  operator T() const noexcept;  // NOLINT: only in unevaluated operands
};
template <class T, class... A>
constexpr std::size_t member_count() {
  if constexpr (requires { T{A{}..., AnyMember{}}; }) {
    return member_count<T, A..., AnyMember>();
  } else {
    return sizeof...(A);
  }
}

template <class T>
detail::EcuFieldCount field_count(const char* name) {
  return {name, node(T{}).items.size(), member_count<T>()};
}

}  // namespace

std::string ecu_config_problem(const io::Scenario& s) {
  if (described(s.config.estimator).first == nullptr) {
    return fmt::format("observer.kind = \"{}\" does not run on an ECU (it reads the simulated plant); choose an observer or a filter",
                       s.observer_kind());
  }
  if (described(s.config.controller).first == nullptr) {
    return fmt::format("controller.kind = \"{}\" is not a controller for the ECU; choose local, global, dual-mode, pd-pwm or predictive",
                       s.controller_kind());
  }
  return {};
}

std::string ecu_config(const io::Scenario& s, const EcuConfigOptions& o) {
  if (const std::string why = ecu_config_problem(s); !why.empty()) {
    const bool observer = described(s.config.estimator).first == nullptr;
    throw io::InputError(s.file, 0, 0, observer ? "observer.kind" : "controller.kind", why);
  }
  const auto [estimator_type, estimator] = described(s.config.estimator);
  const auto [controller_type, controller] = described(s.config.controller);
  const Node supervision = node(sim::supervision_of(s.config));
  const double period = s.config.sensors.sample_period;
  const double y0 = s.config.plant.initial_position;
  if (o.format == EcuConfigFormat::Json) {
    nlohmann::json j;
    j["format"] = "epclutch-ecu-config";
    j["version"] = 1;
    j["scenario"] = o.scenario;
    j["generator"] = o.generator;
    j["sample_period_s"] = period;
    j["initial_position_m"] = y0;
    j["estimator"] = {{"kind", s.observer_kind()}, {"type", estimator_type}, {"params", to_json(estimator)}};
    j["controller"] = {{"kind", s.controller_kind()}, {"type", controller_type}, {"params", to_json(controller)}};
    j["supervision"] = to_json(supervision);
    return j.dump(2) + "\n";
  }
  const std::string& ns = o.name_space;
  std::string h;
  h += fmt::format("// The ECU configuration of scenario {}: the {} estimator and the {} controller (their models, the valve\n", o.scenario,
                   s.observer_kind(), s.controller_kind());
  h += "// delays they assume, their limits) and the fault monitor, as constants for the ECU core\n";
  h += fmt::format("// (epclutch/sim/ecu.hpp). Written by {} ecu-config; write it again rather than edit it.\n", o.generator);
  h += "//\n";
  h += fmt::format("//   {}::Ecu<> ecu({}::kEstimator, {}::kController, {}::kSupervision, {}::kInitialPosition);\n", ns, ns, ns, ns, ns);
  h += fmt::format("//   every {}::kSamplePeriod: const epclutch::ControlDecision d = ecu.step(measurement, reference);\n", ns);
  h += "//\n";
  h += "// Every value in SI units (m, s, Pa, kg, N, ...), each field documented in its struct's header.\n";
  h += "// Ecu<float> runs the estimator and the controller in single precision (a Cortex-M4F's FPU);\n";
  h += "// Ecu<double, false> compiles the fault monitor out.\n";
  h += "#pragma once\n\n#include <limits>\n\n#include \"epclutch/kinds.hpp\"\n#include \"epclutch/sim/ecu.hpp\"\n\n";
  h += fmt::format("namespace {} {{\n\n", ns);
  h += fmt::format("inline constexpr const char* kScenario = \"{}\";\n", o.scenario);
  h += fmt::format("inline constexpr double kSamplePeriod = {};  // [s]: one step per sample\n", node(period).cpp);
  h += fmt::format("inline constexpr double kInitialPosition = {};  // [m]: held until the first finite reading\n\n", node(y0).cpp);
  h += fmt::format("using EstimatorParams = {};  // observer.kind = \"{}\"\n", estimator_type, s.observer_kind());
  h += fmt::format("using ControllerParams = {};  // controller.kind = \"{}\"\n", controller_type, s.controller_kind());
  h += "template <class Scalar = double, bool Supervised = true>\n";
  h += "using Ecu = epclutch::sim::Ecu<epclutch::KindOf<EstimatorParams, Scalar>, epclutch::KindOf<ControllerParams, Scalar>, Supervised>;\n\n";
  h += "inline constexpr EstimatorParams kEstimator = " + cpp_text(estimator) + ";\n\n";
  h += "inline constexpr ControllerParams kController = " + cpp_text(controller) + ";\n\n";
  h += "inline constexpr epclutch::sim::Supervision kSupervision = " + cpp_text(supervision) + ";\n\n";
  h += fmt::format("}}  // namespace {}\n", ns);
  return h;
}

namespace detail {
std::vector<EcuFieldCount> ecu_field_counts() {
  using namespace estimation;
  using namespace control;
  return {field_count<physics::PiecewisePolynomial>("PiecewisePolynomial"),
          field_count<physics::ExponentialLoadParams>("ExponentialLoadParams"),
          field_count<physics::LoadBasis::Parts>("LoadBasis::Parts"),
          field_count<physics::LoadModel>("LoadModel"),
          field_count<physics::ChamberParams>("ChamberParams"),
          field_count<physics::FlowParams>("FlowParams"),
          field_count<physics::FrictionParams>("FrictionParams"),
          field_count<plant::PlantParams>("PlantParams"),
          field_count<plant::ValveSetParams>("ValveSetParams"),
          field_count<ObserverModel>("ObserverModel"),
          field_count<FreezeRule>("FreezeRule"),
          field_count<LoadAdaptation>("LoadAdaptation"),
          field_count<GradientGains>("GradientGains"),
          field_count<NoiseRobustAdaptation>("NoiseRobustAdaptation"),
          field_count<KalmanNoise>("KalmanNoise"),
          field_count<KalmanBounds>("KalmanBounds"),
          field_count<KalmanParams>("KalmanParams"),
          field_count<ChamberVolume>("ChamberVolume"),
          field_count<SensorFeedbackParams>("SensorFeedbackParams"),
          field_count<ReducedOrderObserverParams>("ReducedOrderObserverParams"),
          field_count<AdaptiveReducedOrderObserverParams>("AdaptiveReducedOrderObserverParams"),
          field_count<FullOrderObserverParams>("FullOrderObserverParams"),
          field_count<FilteredFullOrderObserverParams>("FilteredFullOrderObserverParams"),
          field_count<GradientObserverParams>("GradientObserverParams"),
          field_count<ExtendedKalmanFilterParams>("ExtendedKalmanFilterParams"),
          field_count<UnscentedKalmanFilterParams>("UnscentedKalmanFilterParams"),
          field_count<ControlModelParams>("ControlModelParams"),
          field_count<LocalGains>("LocalGains"),
          field_count<GlobalGains>("GlobalGains"),
          field_count<SwitchedControllerParams>("SwitchedControllerParams"),
          field_count<LocalControllerParams>("LocalControllerParams"),
          field_count<GlobalControllerParams>("GlobalControllerParams"),
          field_count<DualModeControllerParams>("DualModeControllerParams"),
          field_count<PdPwmParams>("PdPwmParams"),
          field_count<PredictiveSettings>("PredictiveSettings"),
          field_count<PredictiveControllerParams>("PredictiveControllerParams"),
          field_count<FaultMonitorParams>("FaultMonitorParams"),
          field_count<sim::Supervision>("Supervision")};
}
}  // namespace detail

}  // namespace epclutch::app
