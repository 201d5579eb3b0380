// SPDX-License-Identifier: Apache-2.0
#include "requirements.hpp"

#include <array>
#include <cmath>

namespace epclutch::io::schema {

using detail::kNonNegative;
using detail::kPositive;
using detail::Range;
using S = sim::MetricsSettings;

namespace {
inline constexpr std::array<std::string_view, 2> kJudgedSteps = {"engagement", "all"};
}

std::span<const NumberKey<S>> requirement_numbers() {
  static const NumberKey<S> keys[] = {
      {"reach_time_s", [](S& m) -> double& { return m.reach_time; }, Range{0.0, 10.0, true, false}, "s",
       "a judged step comes within its band (the [metrics] tolerance) this soon (2.2.1: 0.1 s)"},
      {"overshoot_m", [](S& m) -> double& { return m.overshoot; }, kNonNegative, "m",
       "largest excursion past the set point, away from where the step came from", "none"},
      {"openings_per_step", [](S& m) -> double& { return m.openings_per_step; }, kNonNegative, "-",
       "valve openings (either valve, closed to open) during a step's hold", "none"},
      {"openings_per_s", [](S& m) -> double& { return m.openings_per_s; }, kNonNegative, "1/s",
       "valve openings per second over the run", "none"},
      {"pressure_error_pa", [](S& m) -> double& { return m.pressure_error; }, kNonNegative, "Pa",
       "largest error of the pressure estimate p_a_hat during a step, where an estimator runs", "none"},
  };
  return keys;
}

std::span<const FlagKey<S>> requirement_flags() {
  static const FlagKey<S> keys[] = {
      {"steps", [](S& m) -> bool& { return m.judge_all_steps; }, kJudgedSteps, "all",
       "the steps judged: those whose set point is in the engagement zone (2.2.1), or all"},
  };
  return keys;
}

std::vector<Row> requirement_rows() {
  std::vector<Row> out = {{"reach_time_by_step", "[[size_m, time_s], ...]", "- (reach_time_s for every step)",
                           "reach times by step size (the distance from the old set point to the new): a step at least size_m large has time_s; sizes increasing, at most 8"}};
  for (auto part : {rows(requirement_flags()), rows(requirement_numbers())}) out.insert(out.end(), part.begin(), part.end());
  return out;
}

void read_requirements(detail::Reader r, Scenario& s) {
  auto& m = s.config.metrics;
  schema::read(r, requirement_flags(), m);
  schema::read(r, requirement_numbers(), m);
  if (const toml::node* n = r.get("reach_time_by_step")) {
    const toml::array* list = n->as_array();
    if (list == nullptr || list->empty()) r.fail(n, "reach_time_by_step", "must be a non-empty array of [size_m, time_s] pairs");
    if (list->size() > static_cast<std::size_t>(S::kMaxReachSizes)) {
      r.fail(n, "reach_time_by_step", "at most " + std::to_string(S::kMaxReachSizes) + " step sizes");
    }
    m.reach_sizes = 0;
    for (const auto& el : *list) {
      const toml::array* entry = el.as_array();
      const toml::node* a = entry != nullptr && entry->size() == 2 ? entry->get(0) : nullptr;
      const toml::node* b = entry != nullptr && entry->size() == 2 ? entry->get(1) : nullptr;
      if (a == nullptr || b == nullptr) r.fail(&el, "reach_time_by_step", "each entry must be [size_m, time_s]");
      const double size = r.to_number(a, "reach_time_by_step", kNonNegative);
      const double time = r.to_number(b, "reach_time_by_step", Range{0.0, 10.0, true, false});
      if (m.reach_sizes > 0 && !(size > m.reach_by_size[static_cast<std::size_t>(m.reach_sizes - 1)][0])) {
        r.fail(&el, "reach_time_by_step", "step sizes must increase strictly");
      }
      m.reach_by_size[static_cast<std::size_t>(m.reach_sizes++)] = {size, time};
    }
  }
  r.finish();
}

void write_requirements_table(std::ostream& o, const Scenario& s) {
  const auto& m = s.config.metrics;
  o << "\n[requirements]\n";
  schema::write(o, requirement_flags(), m);
  // a bound that is none is left out (reading it back gives none)
  for (const auto& k : requirement_numbers()) {
    if (const double v = k.at(const_cast<S&>(m)); std::isfinite(v)) o << k.key << " = " << toml_number(v) << "\n";
  }
  if (m.reach_sizes > 0) {
    o << "reach_time_by_step = [";
    for (int i = 0; i < m.reach_sizes; ++i) {
      const auto& e = m.reach_by_size[static_cast<std::size_t>(i)];
      o << (i > 0 ? ", " : "") << pair(e[0], e[1]);
    }
    o << "]\n";
  }
}

}  // namespace epclutch::io::schema
