#include "epclutch/sim/simulation.hpp"

#include "epclutch/estimation/fault_monitor.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "epclutch/estimation/velocity_filter.hpp"

namespace epclutch::sim {

const std::vector<double>* Trace::column(const std::string& name) const noexcept {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return &columns[i];
  }
  return nullptr;
}

int steps_per_sample(const SimulationConfig& c) noexcept {
  return static_cast<int>(std::lround(c.sensors.sample_period / c.integrator.step));
}

namespace {

//! Cursor over a command schedule: the command held at time t.
class ScheduleCursor {
 public:
  explicit ScheduleCursor(const CommandSchedule& s) : s_(s) {}
  //! Index of the row in force at t (-1 before the first row).
  long index_at(double t) noexcept {
    const double eps = 1e-9 * (s_.period > 0.0 ? s_.period : 1.0);
    while (next_ < s_.times.size() && s_.times[next_] <= t + eps) ++next_;
    return static_cast<long>(next_) - 1;
  }
  ValveCommand at(double t) noexcept {
    const long i = index_at(t);
    return i < 0 ? ValveCommand{} : s_.duties[static_cast<std::size_t>(i)];
  }
  int switched_at(double t) noexcept {
    const long i = index_at(t);
    return i < 0 ? 0 : s_.switched[static_cast<std::size_t>(i)];
  }

 private:
  const CommandSchedule& s_;
  std::size_t next_ = 0;
};

}  // namespace

SimulationResult simulate(const SimulationConfig& c, const ProgressFn& progress) {
  SimulationResult r;
  const double ts = c.sensors.sample_period;
  const double dt = c.integrator.step;
  const int n_steps = steps_per_sample(c);
  const long n_samples = std::lround(c.duration / ts);
  const bool open_loop = c.controller == ControllerKind::OpenLoop;
  const bool switched = c.controller == ControllerKind::Switched;
  const bool pd = c.controller == ControllerKind::PdPwm;
  const bool has_u = (open_loop && c.commands.is_switched()) || switched;
  const bool has_ref = c.reference.has_value();
  const bool has_p = c.sensors.pressure;
  const bool has_obs = c.observer.has_value();
  const int n_theta = has_obs ? c.observer->model.load.basis.size() : 0;
  const bool gradient = has_obs && c.observer->kind == estimation::ObserverKind::Gradient;

  // Columns in the order of CONTRACT.md, each present only when it applies.
  Trace& tr = r.trace;
  auto add = [&](const char* name) {
    tr.names.emplace_back(name);
    tr.columns.emplace_back();
    tr.columns.back().reserve(static_cast<std::size_t>(n_samples + 1));
    return tr.columns.size() - 1;
  };
  const std::size_t c_t = add("t_s");
  const std::size_t c_ref = has_ref ? add("ref_m") : 0;
  const std::size_t c_y = add("y_m"), c_v = add("v_m_s"), c_pa = add("p_a_pa"), c_pb = add("p_b_pa"), c_z = add("z");
  const std::size_t c_ym = add("y_meas_m");
  const std::size_t c_pm = has_p ? add("p_a_meas_pa") : 0;
  const std::size_t c_u = has_u ? add("u") : 0;
  const std::size_t c_us = add("u_supply"), c_ue = add("u_exhaust"), c_mode = add("mode");
  // estimates: the observer's, or the velocity filter's for full-state feedback
  const std::size_t c_yh = has_obs ? add("y_hat_m") : 0;
  const std::size_t c_vh = (switched || has_obs) ? add("v_hat_m_s") : 0;
  const std::size_t c_pah = has_obs ? add("p_a_hat_pa") : 0;
  const std::size_t c_pbh = has_obs ? add("p_b_hat_pa") : 0;
  const std::size_t c_zh = has_obs ? add("z_hat") : 0;
  std::size_t c_th = 0;
  for (int i = 0; i < n_theta; ++i) {
    const std::size_t ci = add(i == 0 ? "theta_hat_1" : i == 1 ? "theta_hat_2" : i == 2 ? "theta_hat_3" : "theta_hat_4");
    if (i == 0) c_th = ci;
  }
  const std::size_t c_dh = has_obs ? add("d_hat") : 0;
  const std::size_t c_fh = gradient ? add("f_hat") : 0;
  const FaultSettings& fs = c.faults;
  const std::size_t c_fault = fs.enabled ? add("fault") : 0;

  plant::Plant plant(c.plant, c.integrator);  // starts in the state of (A.24)
  plant::ValveDriver driver(c.valves);
  plant::Sensors sensors(c.sensors, c.seed);
  ScheduleCursor cursor(c.commands);
  estimation::VelocityFilter velocity(c.velocity_filter_pole, ts);
  const control::SwitchedController switched_ctrl(c.switched);
  control::PdPwmController pd_ctrl(c.pd_pwm);
  std::optional<estimation::Observer> observer;
  if (has_obs) observer.emplace(*c.observer);
  const double tol = 0.5 * dt;
  // faults: injection and the monitor
  estimation::FaultMonitorParams mp;
  mp.stroke = c.plant.stroke;
  mp.sample_period = ts;
  mp.noise_std = c.sensors.position_noise_std;
  mp.ambient_pressure = c.plant.chamber.ambient_pressure;
  estimation::FaultMonitor monitor(mp);
  plant::NoiseSource extra_noise(c.seed ^ 0xfa017ULL, c.sensors.position_noise_std * std::sqrt(std::max(0.0, fs.noise_factor * fs.noise_factor - 1.0)),
                                 c.sensors.position_noise_correlation, ts);
  double stuck_value = 0.0, last_finite = c.plant.initial_position;
  bool supply_changed = false;

  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k <= n_samples; ++k) {
    const double tk = static_cast<double>(k) * ts;
    const plant::PlantState& x = plant.state();
    const double ref = has_ref ? c.reference->value_at(tk) : 0.0;
    // sense (and the injected sensor faults)
    double y_meas = sensors.position(x.y);
    const double p_meas = has_p ? sensors.pressure(x.p_a) : 0.0;
    const bool faulty = fs.enabled && tk >= fs.start - 1e-12;
    if (faulty) {
      y_meas += extra_noise.next();
      switch (fs.sensor) {
        case SensorFault::None: break;
        case SensorFault::Stuck:
          if (tk < fs.start + 0.5 * ts) stuck_value = y_meas;
          y_meas = stuck_value;
          break;
        case SensorFault::Dropout: y_meas = std::numeric_limits<double>::quiet_NaN(); break;
        case SensorFault::Spike: {
          const long every = std::max(1L, std::lround(fs.spike_period / ts));
          if ((k - std::lround(fs.start / ts)) % every == 0) y_meas += fs.spike;
          break;
        }
        case SensorFault::Drift: y_meas += fs.drift_rate * (tk - fs.start); break;
      }
      if (fs.supply_pressure > 0.0 && !supply_changed) {
        plant.set_supply_pressure(fs.supply_pressure);
        supply_changed = true;
      }
    }
    // the controller without an observer holds the last finite reading (the observer rejects on its own)
    if (std::isfinite(y_meas)) last_finite = y_meas;
    const double y_ctrl = last_finite;
    // the observer's estimates at t_k (for the trace; the controller reads the same)
    estimation::ObserverState est{};
    double est_y = 0.0, est_pa = 0.0, est_pb = 0.0;
    if (has_obs) {
      est = observer->state();
      est_y = observer->estimate().y;
      est_pa = observer->p_a_hat();
      est_pb = observer->p_b_hat();
    }
    // estimate + decide
    ControlDecision d;
    double v_hat = 0.0;
    if (open_loop) {
      d.duties = cursor.at(tk);
      d.u = c.commands.is_switched() ? cursor.switched_at(tk) : 0;
      d.mode = ControlMode::OpenLoop;
    } else if (switched) {
      StateEstimate e;
      if (has_obs) {
        e = observer->estimate();  // the observer's estimate at t_k (Figure 6.1, Remark 6.1.1)
      } else if (c.true_state_feedback) {
        e.y = x.y;  // the plant's true state: the reference the estimators are measured against
        e.v = x.v;
        e.p_a = x.p_a;
        e.p_b = x.p_b;
        e.z = x.z;
        e.x3 = x.p_a * c.switched.model.volume(x.y);
      } else {
        e.y = y_ctrl;  // full-state feedback (4.1.1): measured position and pressure, filtered velocity
        e.v = velocity.update(y_ctrl);
        e.p_a = p_meas;
        e.x3 = p_meas * c.switched.model.volume(y_ctrl);  // x3 = p V(x1)
      }
      v_hat = e.v;
      d = switched_ctrl.decide(e, ref);
    } else if (pd) {
      d = pd_ctrl.decide(y_ctrl, ref);
    }
    // the monitor sees the raw reading and the command; once it has latched, the safe action
    int fault = 0;
    if (fs.enabled) {
      const double pa_hat = has_obs ? est_pa : (has_p ? p_meas : x.p_a);
      fault = static_cast<int>(monitor.update(y_meas, d.duties, pa_hat, has_obs ? est_y : std::numeric_limits<double>::quiet_NaN()));
      if (fault != 0) {
        if (r.fault == 0) {
          r.fault = fault;
          r.fault_time = tk;
        }
        d.u = 0;
        d.duties = fs.safe_action == SafeAction::Vent ? ValveCommand{0.0, 1.0} : ValveCommand{0.0, 0.0};
        d.mode = ControlMode::Off;
      }
    }
    // observe: the measurement of this sample and the command decided at it move the observer to t_{k+1}
    if (has_obs) {
      Measurement m;
      m.t = tk;
      m.y = y_meas;
      const Status so = observer->update(m, d.duties);
      if (so != Status::Ok) {
        r.status = so;
        r.fail_time = tk;
        r.fail_state = x;
        r.fail_in_observer = true;
        break;
      }
    }
    // actuate
    if (c.controller != ControllerKind::None) {
      const Status s = driver.command(tk, d.duties);
      if (s != Status::Ok) {
        r.status = s;
        r.fail_time = tk;
        r.fail_state = x;
        break;
      }
    }
    // record
    auto& col = tr.columns;
    col[c_t].push_back(tk);
    if (has_ref) col[c_ref].push_back(ref);
    col[c_y].push_back(x.y);
    col[c_v].push_back(x.v);
    col[c_pa].push_back(x.p_a);
    col[c_pb].push_back(x.p_b);
    col[c_z].push_back(x.z);
    col[c_ym].push_back(y_meas);
    if (has_p) col[c_pm].push_back(p_meas);
    if (has_u) col[c_u].push_back(static_cast<double>(d.u));
    col[c_us].push_back(driver.commanded().supply);
    col[c_ue].push_back(driver.commanded().exhaust);
    col[c_mode].push_back(static_cast<double>(static_cast<int>(d.mode)));
    if (has_obs) {
      // the estimates at t_k, recorded before the update: what the controller used
      col[c_yh].push_back(est_y);
      col[c_vh].push_back(est.v_hat);
      col[c_pah].push_back(est_pa);
      col[c_pbh].push_back(est_pb);
      col[c_zh].push_back(est.z_hat);
      for (int i = 0; i < n_theta; ++i) col[c_th + static_cast<std::size_t>(i)].push_back(est.theta[static_cast<std::size_t>(i)]);
      col[c_dh].push_back(est.d);
      if (gradient) col[c_fh].push_back(est.f);
    } else if (switched) {
      col[c_vh].push_back(v_hat);
    }
    if (fs.enabled) col[c_fault].push_back(static_cast<double>(fault));
    if (k == n_samples) break;
    // integrate at the plant step; recorded commands faster than the sample period take effect
    // at the plant step they fall on
    Status s = Status::Ok;
    for (int j = 0; j < n_steps; ++j) {
      const double t = tk + static_cast<double>(j) * dt;
      if (open_loop && j > 0) {
        s = driver.command(t, cursor.at(t));
        if (s != Status::Ok) break;
      }
      ValveCommand applied = driver.applied(t, tol);
      if (fs.enabled && t >= fs.start - 1e-12) {
        switch (fs.valve) {
          case ValveFault::None: break;
          case ValveFault::SupplyStuckOpen: applied.supply = 1.0; break;
          case ValveFault::SupplyStuckClosed: applied.supply = 0.0; break;
          case ValveFault::ExhaustStuckOpen: applied.exhaust = 1.0; break;
          case ValveFault::ExhaustStuckClosed: applied.exhaust = 0.0; break;
        }
      }
      s = plant.step(applied);
      if (s != Status::Ok) {
        r.fail_time = t + dt;
        break;
      }
    }
    if (s != Status::Ok) {
      r.status = s;
      r.fail_state = plant.state();
      break;
    }
    if (progress && (k % 5000) == 0) progress(static_cast<double>(k) / static_cast<double>(n_samples));
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.input_switches = driver.input_switches();
  r.valve_openings = driver.valve_openings();
  return r;
}

}  // namespace epclutch::sim
