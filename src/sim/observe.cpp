#include "epclutch/sim/observe.hpp"

#include <chrono>
#include <cmath>
#include <string>
#include <type_traits>

namespace epclutch::sim {

namespace {

template <class Observer>
ObserveResult run_observer(const typename Observer::Params& p, const Log& log) {
  ObserveResult r;
  Observer obs(p);
  const std::size_t n = log.t.size();
  Trace& tr = r.trace;
  auto add = [&](const std::string& name) {
    tr.names.push_back(name);
    tr.columns.emplace_back();
    tr.columns.back().reserve(n);
    return tr.columns.size() - 1;
  };
  const std::size_t c_t = add("t_s");
  const std::size_t c_ref = log.ref.empty() ? 0 : add("ref_m");
  const std::size_t c_y = add("y_meas_m");
  const std::size_t c_pa = log.p_a.empty() ? 0 : add("p_a_pa");
  const std::size_t c_v = log.v.empty() ? 0 : add("v_m_s");
  const std::size_t c_us = add("u_supply"), c_ue = add("u_exhaust");
  // the observer's own columns (y_hat_m, v_hat_m_s, p_a_hat_pa, p_b_hat_pa, z_hat, theta_hat_i, d_hat[, f_hat])
  const char* names[estimation::kMaxEstimatorColumns];
  const int n_obs = obs.columns(names);
  const std::size_t c_obs = tr.columns.size();
  for (int i = 0; i < n_obs; ++i) add(names[i]);
  const std::size_t c_ad = add("adapting");

  double row[estimation::kMaxEstimatorColumns];
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < n; ++k) {
    Measurement m;
    m.t = log.t[k];
    m.y = log.y[k];
    // the estimates at t_k, before this sample's update (which carries them to t_k+1): what the
    // loop of simulate records, so that an estimate column means the same instant in both
    obs.record(row);
    const bool adapting = obs.adapting();
    const Status s = obs.update(m, log.u[k]);
    if (s != Status::Ok) {
      r.status = s;
      r.fail_time = log.t[k];
      break;
    }
    auto& col = tr.columns;
    col[c_t].push_back(log.t[k]);
    if (!log.ref.empty()) col[c_ref].push_back(log.ref[k]);
    col[c_y].push_back(log.y[k]);
    if (!log.p_a.empty()) col[c_pa].push_back(log.p_a[k]);
    if (!log.v.empty()) col[c_v].push_back(log.v[k]);
    col[c_us].push_back(log.u[k].supply);
    col[c_ue].push_back(log.u[k].exhaust);
    for (int i = 0; i < n_obs; ++i) col[c_obs + static_cast<std::size_t>(i)].push_back(row[i]);
    col[c_ad].push_back(adapting ? 1.0 : 0.0);
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.rejected = obs.rejected();
  return r;
}

}  // namespace

ObserveResult observe(const estimation::ObserverParams& p, const Log& log) {
  return std::visit([&](const auto& q) { return run_observer<KindOf<std::decay_t<decltype(q)>>>(q, log); }, p);
}

Metrics observe_metrics(const ObserveResult& r, double t0, double t1) {
  Metrics m;
  const auto& tr = r.trace;
  const std::size_t n = tr.rows();
  const auto& t = *tr.column("t_s");
  const double duration = n > 0 ? t.back() - t.front() : 0.0;
  m.set("duration_s", duration);
  m.set("samples", static_cast<long>(n));
  auto window_errors = [&](const char* truth, const char* est, const char* mean_key, const char* max_key) {
    const auto* a = tr.column(truth);
    const auto* b = tr.column(est);
    if (a == nullptr || b == nullptr) return;
    double sum = 0.0, mx = 0.0;
    long cnt = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (t[i] < t0 - 1e-12 || t[i] > t1 + 1e-12) continue;
      const double e = std::abs((*b)[i] - (*a)[i]);
      sum += e;
      mx = std::max(mx, e);
      ++cnt;
    }
    if (cnt == 0) return;
    m.set(mean_key, sum / static_cast<double>(cnt));
    m.set(max_key, mx);
  };
  window_errors("p_a_pa", "p_a_hat_pa", "mean_abs_pressure_error_pa", "max_abs_pressure_error_pa");
  window_errors("v_m_s", "v_hat_m_s", "mean_abs_velocity_error_m_s", "max_abs_velocity_error_m_s");
  if (tr.column("p_a_pa") != nullptr) m.set("error_window_s", std::vector<double>{std::max(t0, t.front()), std::min(t1, t.back())});
  std::vector<double> theta;
  for (int i = 1;; ++i) {
    const auto* c = tr.column("theta_hat_" + std::to_string(i));
    if (c == nullptr) break;
    theta.push_back(c->empty() ? 0.0 : c->back());
  }
  m.set("theta_hat_final", theta);
  if (const auto* d = tr.column("d_hat"); d != nullptr && !d->empty()) m.set("d_hat_final", d->back());
  if (const auto* f = tr.column("f_hat"); f != nullptr && !f->empty()) m.set("f_hat_final", f->back());
  m.set("rejected_measurements", r.rejected);
  m.set("wall_time_s", r.wall_time);
  m.set("realtime_factor", r.wall_time > 0.0 ? duration / r.wall_time : 0.0);
  return m;
}

}  // namespace epclutch::sim
