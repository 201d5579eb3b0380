#include <charconv>
#include <string>
#include <type_traits>
#include <variant>

#include "epclutch/io/scenario.hpp"

namespace epclutch::io {
namespace {

//! Shortest round-trip text of a double, always recognisable as a TOML float.
std::string num(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(ch)));
      out += b;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string array(const double* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

const char* integrator_name(plant::Integrator k) {
  switch (k) {
    case plant::Integrator::Euler: return "euler";
    case plant::Integrator::Rk4: return "rk4";
    case plant::Integrator::Dopri5: return "dopri5";
  }
  return "euler";
}

}  // namespace

void write_observer_table(std::ostream& o, const ObserverSettings& p, const std::string& model_name) {
  auto kv = [&o](const char* k, const std::string& v) { o << k << " = " << v << "\n"; };
  auto kd = [&](const char* k, double v) { kv(k, num(v)); };
  const auto& g = p.gains;
  o << "[observer]\n";
  kv("kind", quoted(p.kind));
  if (!model_name.empty()) kv("model", quoted(model_name));
  kv("theta0", array(p.theta0.data(), static_cast<std::size_t>(p.model.load.basis.size())));
  kd("d0", p.d0);
  kd("f0", p.f0);
  kd("l_y", g.l_y);
  kd("l_v", g.l_v);
  kd("l_m", g.l_m);
  kd("gamma", g.gamma);
  kd("gamma_boost", g.gamma_boost);
  const double zone[2] = {g.boost_low, g.boost_high};
  kv("boost_zone_m", array(zone, 2));
  kd("gamma_d", g.gamma_d);
  kd("freeze_threshold_m", g.freeze_threshold);
  kd("freeze_window_s", g.freeze_window);
  o << "freeze_debounce = " << g.freeze_debounce << "\n";
  kd("t_d_s", g.t_d);
  kd("lambda_theta", g.lambda_theta);
  kd("lambda_d", g.lambda_d);
  kd("lambda_f", g.lambda_f);
  kd("step_s", p.step);
  kd("supply_delay_s", p.valves.supply_delay);
  kd("exhaust_delay_s", p.valves.exhaust_delay);
  kd("reject_margin_m", p.y_reject);
  const double tb[2] = {p.bounds.theta_min, p.bounds.theta_max}, db[2] = {p.bounds.d_min, p.bounds.d_max},
               fb[2] = {p.bounds.f_min, p.bounds.f_max};
  kv("theta_bounds", array(tb, 2));
  kv("d_bounds", array(db, 2));
  kv("f_bounds", array(fb, 2));
}

void write_scenario(std::ostream& o, const Scenario& s, const std::string& commands_name, const std::string& reference_name) {
  const auto& c = s.config;
  const auto& p = c.plant;
  auto kv = [&o](const char* k, const std::string& v) { o << k << " = " << v << "\n"; };
  auto kd = [&](const char* k, double v) { kv(k, num(v)); };

  o << "# Fully resolved scenario written by epclutch: every value in force, defaults included.\n"
       "# `epclutch simulate` of this file reproduces the run bit for bit.\n\n";
  o << "[plant]\n";
  kv("preset", quoted(s.plant_preset));
  kd("mass_kg", p.mass);
  kd("area_a_m2", p.chamber.area_a);
  kd("area_b_m2", p.chamber.area_b);
  kd("area_rod_m2", p.chamber.area_rod);
  kd("volume_a0_m3", p.chamber.volume_a0);
  kd("volume_b0_m3", p.chamber.volume_b0);
  kd("ambient_pressure_pa", p.chamber.ambient_pressure);
  kd("supply_pressure_pa", p.flow.supply_pressure);
  kd("temperature_k", p.chamber.temperature);
  kd("gas_constant", p.chamber.gas_constant);
  kd("density_kg_m3", p.flow.density);
  kd("viscous_damping", p.friction.viscous);
  kd("coulomb_friction_n", p.friction.coulomb);
  kd("asperity_stiffness", p.friction.stiffness);
  kd("deflection_damping", p.friction.deflection_damping);
  kd("conductance_supply", p.flow.conductance_supply);
  kd("conductance_exhaust", p.flow.conductance_exhaust);
  kd("conductance_restriction", p.flow.conductance_restriction);
  kd("flow_parameter_supply", p.flow.b_supply);
  kd("flow_parameter_exhaust", p.flow.b_exhaust);
  kd("flow_parameter_in", p.flow.b_in);
  kd("flow_parameter_out", p.flow.b_out);
  kd("critical_pressure_ratio", p.flow.critical_ratio);
  kd("duty_start_supply", p.flow.duty_start_supply);
  kd("duty_full_supply", p.flow.duty_full_supply);
  kd("duty_start_exhaust", p.flow.duty_start_exhaust);
  kd("duty_full_exhaust", p.flow.duty_full_exhaust);
  kd("stroke_m", p.stroke);
  kd("initial_position_m", p.initial_position);
  kv("load_basis", quoted(std::string(p.load.basis.name())));
  if (p.load.basis.kind() == physics::LoadBasisKind::Exponential) {
    kd("load_exp_k_n", p.load.basis.exponential_params().k);
    kd("load_exp_l_per_m", p.load.basis.exponential_params().l);
    kd("load_exp_m_n_per_m", p.load.basis.exponential_params().m);
  } else {
    kv("load_knots_m", array(p.load.basis.knots().data(), p.load.basis.knots().size()));
  }
  kv("theta", array(p.load.theta.data(), static_cast<std::size_t>(p.load.basis.size())));
  kv("integrator", quoted(integrator_name(c.integrator.kind)));
  kd("step_s", c.integrator.step);
  kd("dopri5_rel_tol", c.integrator.dopri5.rel_tol);
  kd("dopri5_abs_tol", c.integrator.dopri5.abs_tol);

  o << "\n[valves]\n";
  if (!s.valve_preset.empty()) kv("preset", quoted(s.valve_preset));
  kd("supply_delay_s", c.valves.supply_delay);
  kd("exhaust_delay_s", c.valves.exhaust_delay);
  kd("min_open_interval_s", c.valves.min_open_interval);

  o << "\n[sensors]\n";
  kd("sample_period_s", c.sensors.sample_period);
  kd("position_noise_mean_m", c.sensors.position_noise_mean);
  kd("position_noise_std_m", c.sensors.position_noise_std);
  kd("position_noise_correlation_s", c.sensors.position_noise_correlation);
  kv("pressure", c.sensors.pressure ? "true" : "false");
  kd("pressure_noise_std_pa", c.sensors.pressure_noise_std);
  kd("velocity_filter_pole_rad_s", s.velocity_filter_pole);

  o << "\n";
  if (s.observer) {
    write_observer_table(o, *s.observer, s.observer_model);
  } else {
    o << "[observer]\nkind = " << quoted(s.observer_kind) << "\n";
  }

  o << "\n[controller]\n";
  kv("kind", quoted(s.controller_kind));
  auto model = [&](const control::ControlModelParams& m) {
    kd("viscous_damping", m.viscous);
    kd("conductance", m.conductance);
    kv("load_basis", quoted(std::string(m.load.basis.name())));
    if (m.load.basis.kind() == physics::LoadBasisKind::Exponential) {
      kd("load_exp_k_n", m.load.basis.exponential_params().k);
      kd("load_exp_l_per_m", m.load.basis.exponential_params().l);
      kd("load_exp_m_n_per_m", m.load.basis.exponential_params().m);
    }
    kv("theta", array(m.load.theta.data(), static_cast<std::size_t>(m.load.basis.size())));
  };
  auto local = [&](const control::LocalGains& g) {
    kd("k", g.k);
    kd("alpha1", g.alpha1);
    kd("beta1", g.beta1);
    kd("lambda1", g.lambda1);
    kd("b", g.b);
  };
  auto global = [&](const control::GlobalGains& g) {
    kd("alpha2", g.alpha2);
    kd("lambda2", g.lambda2);
  };
  std::visit(
      [&](const auto& w) {
        using P = std::decay_t<decltype(w)>;
        if constexpr (std::is_same_v<P, control::OpenLoopParams>) {
          kv("commands", quoted(commands_name));
        } else if constexpr (std::is_same_v<P, control::PdPwmParams>) {
          kd("kp", w.kp);
          kd("kd", w.kd);
          kd("derivative_tau_s", w.derivative_tau);
          kd("deadband_m", w.deadband);
          kd("duty_start", w.duty_start);
          kd("duty_full", w.duty_full);
        } else if constexpr (requires { w.model; }) {
          kv("preset", quoted(s.controller_preset));
          kd("deadband_m", w.deadband);
          if constexpr (std::is_same_v<P, control::DualModeControllerParams>) {
            if (s.epsilon_auto) o << "# epsilon computed by the attraction analysis (epsilon = \"auto\")\n";
            kd("epsilon", w.epsilon);
          }
          if constexpr (requires { w.local; }) local(w.local);
          if constexpr (requires { w.global; }) global(w.global);
          model(w.model);
        }
      },
      c.controller);

  if (c.reference) {
    const auto& r = *c.reference;
    o << "\n[reference]\n";
    kv("kind", quoted(r.kind));
    o << "repeat = " << r.repeat << "\n";
    if (r.kind == "steps") {
      std::string steps = "[";
      for (std::size_t i = 0; i < r.times.size(); ++i) steps += (i ? ", [" : "[") + num(r.times[i]) + ", " + num(r.values[i]) + "]";
      kv("steps", steps + "]");
    } else if (r.kind == "csv") {
      kv("file", quoted(reference_name));
    }
    if (r.kind != "clutch-sequence") kd("length_s", r.length);
  }

  o << "\n[metrics]\n";
  const double zone[2] = {c.metrics.engage_zone_low, c.metrics.engage_zone_high};
  kv("engage_zone_m", array(zone, 2));
  kd("tolerance_engage_m", c.metrics.tolerance_engage);
  kd("tolerance_other_m", c.metrics.tolerance_other);

  if (c.faults.enabled) {
    const auto& f = c.faults;
    static const char* sensors[] = {"none", "stuck", "dropout", "spike", "drift"};
    static const char* valves[] = {"none", "supply-stuck-open", "supply-stuck-closed", "exhaust-stuck-open", "exhaust-stuck-closed"};
    o << "\n[faults]\n";
    kd("start_s", f.start);
    kv("sensor", quoted(sensors[static_cast<int>(f.sensor)]));
    kd("drift_m_per_s", f.drift_rate);
    kd("spike_m", f.spike);
    kd("spike_period_s", f.spike_period);
    kv("valve", quoted(valves[static_cast<int>(f.valve)]));
    kd("supply_pressure_pa", f.supply_pressure);
    kd("noise_factor", f.noise_factor);
    kv("safe_action", quoted(f.safe_action == sim::SafeAction::Vent ? "vent" : "hold"));
  }

  o << "\n[simulation]\n";
  kd("duration_s", c.duration);
  o << "seed = " << c.seed << "\n";
}

}  // namespace epclutch::io
