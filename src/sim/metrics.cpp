#include "epclutch/sim/metrics.hpp"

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

Metrics compute_metrics(const SimulationResult& r) {
  Metrics m;
  const std::size_t n = r.trace.rows();
  const double duration = n > 0 ? r.trace.columns.front().back() : 0.0;
  m.set("duration_s", duration);
  m.set("samples", static_cast<long>(n));
  const auto* ref = r.trace.column("ref_m");
  const auto* y = r.trace.column("y_m");
  if (ref != nullptr && y != nullptr && n > 0) {
    double sum = 0.0, mx = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = std::abs((*y)[i] - (*ref)[i]);
      sum += e;
      mx = std::max(mx, e);
    }
    m.set("mean_abs_position_error_m", sum / static_cast<double>(n));
    m.set("max_abs_position_error_m", mx);
  }
  m.set("input_switches", r.input_switches);
  m.set("valve_openings", r.valve_openings);
  m.set("wall_time_s", r.wall_time);
  m.set("realtime_factor", r.wall_time > 0.0 ? duration / r.wall_time : 0.0);
  return m;
}

}  // namespace epclutch::sim
