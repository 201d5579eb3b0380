// SPDX-License-Identifier: Apache-2.0
#include "epclutch/sim/metrics.hpp"

#include "epclutch/sim/bound.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace epclutch::sim {

void Metrics::set(const std::string& key, MetricValue v) {
  for (auto& [k, val] : items) {
    if (k == key) {
      val = std::move(v);
      return;
    }
  }
  items.emplace_back(key, std::move(v));
}

const MetricValue* Metrics::find(const std::string& key) const noexcept {
  for (const auto& [k, v] : items) {
    if (k == key) return &v;
  }
  return nullptr;
}

double Metrics::number(const std::string& key) const {
  const MetricValue* v = find(key);
  if (v == nullptr) throw std::out_of_range("no metric " + key);
  if (const auto* d = std::get_if<double>(v)) return *d;
  if (const auto* l = std::get_if<long>(v)) return static_cast<double>(*l);
  throw std::invalid_argument("metric " + key + " is not a number");
}

namespace {
//! Mean and maximum of |a_i - b_i|.
std::pair<double, double> mean_max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0, mx = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double e = std::abs(a[i] - b[i]);
    sum += e;
    mx = std::max(mx, e);
  }
  return {a.empty() ? 0.0 : sum / static_cast<double>(a.size()), mx};
}
}  // namespace

namespace {
//! Whether duty column `u` opens a valve at sample j (closed at the sample before, or at the start).
bool opens(const std::vector<double>& u, std::size_t j) noexcept { return u[j] > 0.0 && (j == 0 || u[j - 1] == 0.0); }

//! The requirement's verdict on a step: the first criterion it fails, nullptr where it meets all.
const char* verdict(const MetricsSettings& s, const StepResponse& st) noexcept {
  if (!(st.reached && st.reach_time <= st.required_reach_time)) return "reach";
  if (!(st.steady_error < st.tolerance)) return "steady-state";
  if (std::isfinite(s.overshoot) && !(st.overshoot <= s.overshoot)) return "overshoot";
  if (std::isfinite(s.openings_per_step) && st.openings >= 0 && !(static_cast<double>(st.openings) <= s.openings_per_step)) return "openings";
  if (std::isfinite(s.pressure_error) && st.pressure_error >= 0.0 && !(st.pressure_error <= s.pressure_error)) return "pressure";
  return nullptr;
}
}  // namespace

std::vector<StepResponse> step_responses(const MetricsSettings& s, const Trace& t) {
  std::vector<StepResponse> out;
  const auto* time = t.column("t_s");
  const auto* ref = t.column("ref_m");
  const auto* y = t.column("y_m");
  if (time == nullptr || ref == nullptr || y == nullptr || time->empty()) return out;
  const auto* us = t.column("u_supply");
  const auto* ue = t.column("u_exhaust");
  const auto* pa = t.column("p_a_pa");
  const auto* ph = t.column("p_a_hat_pa");
  const std::size_t n = time->size();
  const double dt = n > 1 ? (*time)[1] - (*time)[0] : 0.0;
  std::size_t start = 0;
  for (std::size_t i = 1; i <= n; ++i) {
    if (i < n && (*ref)[i] == (*ref)[i - 1]) continue;
    // hold [start, i); the first one is a step too when the piston starts away from it (as the
    // floor counts it, sim/bound.cpp)
    if (start > 0 || (*ref)[0] != (*y)[0]) {
      StepResponse st;
      st.t_start = (*time)[start];
      st.t_end = i < n ? (*time)[i] : (*time)[n - 1] + dt;
      st.from = start > 0 ? (*ref)[start - 1] : (*y)[0];
      st.ref = (*ref)[start];
      st.in_zone = s.in_zone(st.ref);
      st.tolerance = s.tolerance(st.ref);
      const double direction = st.ref >= st.from ? 1.0 : -1.0;
      std::size_t last_out = start;  // last sample outside the band
      bool any_out = false;
      double sum = 0.0;
      long cnt = 0;
      if (us != nullptr && ue != nullptr) st.openings = 0;
      if (pa != nullptr && ph != nullptr) st.pressure_error = 0.0;
      for (std::size_t j = start; j < i; ++j) {
        const double e = std::abs((*y)[j] - st.ref);
        if (e <= st.tolerance && !st.reached) {
          st.reached = true;
          st.reach_time = (*time)[j] - st.t_start;
        }
        if (e > st.tolerance) {
          last_out = j;
          any_out = true;
        }
        if ((*time)[j] >= st.t_end - 0.1 - 1e-9) {
          sum += e;
          ++cnt;
        }
        st.overshoot = std::max(st.overshoot, direction * ((*y)[j] - st.ref));
        if (st.openings >= 0) st.openings += (opens(*us, j) ? 1 : 0) + (opens(*ue, j) ? 1 : 0);
        if (st.pressure_error >= 0.0) st.pressure_error = std::max(st.pressure_error, std::abs((*ph)[j] - (*pa)[j]));
      }
      st.settled = !any_out || last_out + 1 < i;
      st.settle_time = any_out ? (*time)[std::min(last_out + 1, i - 1)] - st.t_start : 0.0;
      st.steady_error = cnt > 0 ? sum / static_cast<double>(cnt) : 0.0;
      st.judged = s.judged(st.ref);
      st.required_reach_time = s.required_reach_time(std::abs(st.ref - st.from));
      st.failed = verdict(s, st);
      out.push_back(st);
    }
    start = i;
  }
  return out;
}

RunMetrics compute_metrics(const MetricsSettings& s, const SimulationResult& r) {
  RunMetrics m;
  const std::size_t n = r.trace.rows();
  const double duration = n > 0 ? r.trace.columns.front().back() : 0.0;
  m.duration_s = duration;
  m.samples = static_cast<long>(n);
  const auto* ref = r.trace.column("ref_m");
  const auto* y = r.trace.column("y_m");
  if (ref != nullptr && y != nullptr && n > 0) {
    const auto [mean, mx] = mean_max_abs_difference(*y, *ref);
    m.mean_abs_position_error_m = mean;
    m.max_abs_position_error_m = mx;
    const auto steps = step_responses(s, r.trace);
    double reach_sum = 0.0, reach_max = 0.0, settle_sum = 0.0, ss_sum = 0.0;
    long reached = 0, settled = 0, zone = 0, meeting = 0, judged = 0, judged_meeting = 0;
    for (const auto& st : steps) {
      if (st.reached) {
        ++reached;
        reach_sum += st.reach_time;
        reach_max = std::max(reach_max, st.reach_time);
      }
      if (st.settled) {
        ++settled;
        settle_sum += st.settle_time;
      }
      if (st.in_zone) {
        ++zone;
        ss_sum += st.steady_error;
        if (st.meets()) ++meeting;
      }
      if (st.judged) {
        ++judged;
        if (st.meets()) ++judged_meeting;
      }
    }
    m.steps = static_cast<long>(steps.size());
    if (reached > 0) {
      m.reach_time_mean_s = reach_sum / static_cast<double>(reached);
      m.reach_time_max_s = reach_max;
    }
    m.unreached_steps = static_cast<long>(steps.size()) - reached;
    if (settled > 0) m.settle_time_mean_s = settle_sum / static_cast<double>(settled);
    m.unsettled_steps = static_cast<long>(steps.size()) - settled;
    if (zone > 0) {
      m.steady_state_error_mean_m = ss_sum / static_cast<double>(zone);
      m.engagement_steps_meeting_requirement = static_cast<double>(meeting) / static_cast<double>(zone);
    }
    if (judged > 0) m.steps_meeting_requirement = static_cast<double>(judged_meeting) / static_cast<double>(judged);
    m.steps_failing_requirement = judged - judged_meeting;
    const double per_s = duration > 0.0 ? static_cast<double>(r.valve_openings) / duration : 0.0;
    m.requirement_met = (judged == judged_meeting && per_s <= s.openings_per_s) ? 1L : 0L;
  }
  m.input_switches = r.input_switches;
  m.valve_openings = r.valve_openings;
  if (duration > 0.0) m.valve_openings_per_s = static_cast<double>(r.valve_openings) / duration;
  if (const auto* mode = r.trace.column("mode")) {
    long switches = 0;
    int last = 0;
    for (double v : *mode) {
      const int md = static_cast<int>(v);
      if (md != 1 && md != 2) continue;  // only local (1) and global (2) count
      if (last != 0 && md != last) ++switches;
      last = md;
    }
    if (std::any_of(mode->begin(), mode->end(), [](double v) { return v == 1.0 || v == 2.0; })) {
      m.controller_switches = switches;
    }
  }
  // an observer in the loop: its pressure estimate against the plant, final parameters (Table 6.2)
  const auto* pa = r.trace.column("p_a_pa");
  const auto* ph = r.trace.column("p_a_hat_pa");
  if (pa != nullptr && ph != nullptr && n > 0) {
    const auto [mean, mx] = mean_max_abs_difference(*ph, *pa);
    m.mean_abs_pressure_error_pa = mean;
    m.max_abs_pressure_error_pa = mx;
    std::vector<double> theta;
    for (const char* k : {"theta_hat_1", "theta_hat_2", "theta_hat_3", "theta_hat_4"}) {
      if (const auto* col = r.trace.column(k)) theta.push_back(col->back());
    }
    m.theta_hat_final = theta;
    if (const auto* d = r.trace.column("d_hat")) m.d_hat_final = d->back();
  }
  // an estimator that lost the piston: the longest stretch its position estimate stayed more
  // than kLostEstimateDistance from the position (present only when one lasted kLostEstimateReport)
  const auto* yh = r.trace.column("y_hat_m");
  const auto* yt = r.trace.column("y_m");
  const auto* tt = r.trace.column("t_s");
  if (yh != nullptr && yt != nullptr && tt != nullptr && !yh->empty()) {
    double longest = 0.0, from = -1.0;
    bool ever = false;
    for (std::size_t k = 0; k < yh->size(); ++k) {
      const bool off = !(std::abs((*yh)[k] - (*yt)[k]) <= kLostEstimateDistance);
      ever = ever || off;
      if (off && from < 0.0) from = (*tt)[k];
      if (from >= 0.0) longest = std::max(longest, (*tt)[k] - from);
      if (!off) from = -1.0;
    }
    if (ever && longest >= kLostEstimateReport) m.longest_estimate_loss_s = longest;
  }
  m.wall_time_s = r.wall_time;
  m.realtime_factor = r.wall_time > 0.0 ? duration / r.wall_time : 0.0;
  return m;
}

RunMetrics run_metrics(const SimulationConfig& c, const SimulationResult& r) {
  return run_metrics(c, r, c.reference ? physical_floor(c).floor_mean_abs_error : 0.0);
}

RunMetrics run_metrics(const SimulationConfig& c, const SimulationResult& r, double floor) {
  RunMetrics m = compute_metrics(c.metrics, r);
  if (c.reference && m.mean_abs_position_error_m) {
    m.floor_mean_abs_position_error_m = floor;
    if (floor > 0.0) m.floor_ratio = *m.mean_abs_position_error_m / floor;
  }
  if (c.faults.enabled) {
    m.fault = static_cast<long>(r.fault);
    m.fault_time_s = r.fault_time;
    m.fault_detection_delay_s = r.fault != 0 ? r.fault_time - c.faults.start : -1.0;
  }
  return m;
}

}  // namespace epclutch::sim
