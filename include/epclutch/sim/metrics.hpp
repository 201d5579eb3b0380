#pragma once
//! Metrics of a run (CONTRACT.md metrics.json), computed once, here.

#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "epclutch/sim/simulation.hpp"

namespace epclutch::sim {

using MetricValue = std::variant<double, long, std::vector<double>>;

//! An ordered, flat set of named values.
struct Metrics {
  std::vector<std::pair<std::string, MetricValue>> items;
  void set(const std::string& key, MetricValue v);
  const MetricValue* find(const std::string& key) const noexcept;
  double number(const std::string& key) const;  //!< a double or long metric as double; throws if absent
};

//! Metrics of a simulate/replay run: duration, samples, position errors against the reference,
//! input switches, valve openings, wall time and real-time factor.
Metrics compute_metrics(const SimulationResult& r);

}  // namespace epclutch::sim
