// SPDX-License-Identifier: Apache-2.0
#include "epclutch/sim/observe.hpp"

#include "epclutch/sim/log_world.hpp"
#include "epclutch/sim/loop.hpp"

#include <chrono>
#include <cmath>
#include <string>
#include <type_traits>

namespace epclutch::sim {

namespace {

template <class Observer>
ObserveResult run_observer(const typename Observer::Params& p, const Log& log) {
  ObserveResult r;
  TraceRecorder rec(r.trace);
  const SimulationConfig none{};  // no supervision: the log's commands are what the valves had
  Loop<Observer, LoggedCommands, TraceRecorder, LogWorld> loop(LogWorld(log), none, p, LoggedCommandsParams{&log}, rec);
  const auto t0 = std::chrono::steady_clock::now();
  if (!log.t.empty()) {
    while (loop.step()) {
    }
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.status = loop.failure().status;
  r.fail_time = loop.failure().time;
  r.rejected = loop.estimator().rejected();
  return r;
}

}  // namespace

ObserveResult observe(const estimation::ObserverParams& p, const Log& log) {
  return std::visit([&](const auto& q) { return run_observer<KindOf<std::decay_t<decltype(q)>>>(q, log); }, p);
}

ObserveMetrics observe_metrics(const ObserveResult& r, double t0, double t1) {
  ObserveMetrics m;
  const auto& tr = r.trace;
  const std::size_t n = tr.rows();
  const auto& t = *tr.column("t_s");
  const double duration = n > 0 ? t.back() - t.front() : 0.0;
  m.duration_s = duration;
  m.samples = static_cast<long>(n);
  auto window_errors = [&](const char* truth, const char* est, std::optional<double>& mean_out, std::optional<double>& max_out) {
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
    mean_out = sum / static_cast<double>(cnt);
    max_out = mx;
  };
  window_errors("p_a_pa", "p_a_hat_pa", m.mean_abs_pressure_error_pa, m.max_abs_pressure_error_pa);
  window_errors("v_m_s", "v_hat_m_s", m.mean_abs_velocity_error_m_s, m.max_abs_velocity_error_m_s);
  if (tr.column("p_a_pa") != nullptr) m.error_window_s = std::vector<double>{std::max(t0, t.front()), std::min(t1, t.back())};
  std::vector<double> theta;
  for (int i = 1;; ++i) {
    const auto* c = tr.column("theta_hat_" + std::to_string(i));
    if (c == nullptr) break;
    theta.push_back(c->empty() ? 0.0 : c->back());
  }
  m.theta_hat_final = theta;
  if (const auto* d = tr.column("d_hat"); d != nullptr && !d->empty()) m.d_hat_final = d->back();
  if (const auto* f = tr.column("f_hat"); f != nullptr && !f->empty()) m.f_hat_final = f->back();
  m.rejected_measurements = r.rejected;
  m.wall_time_s = r.wall_time;
  m.realtime_factor = r.wall_time > 0.0 ? duration / r.wall_time : 0.0;
  return m;
}

}  // namespace epclutch::sim
