// SPDX-License-Identifier: Apache-2.0
// The uncertainty of `epclutch identify --fit`: each key's intervals (the Jacobian's, the
// bootstrap's, the profile's) and whose fit.json trusts, and the files that show them:
// profile.csv and load.csv (the fitted load with its 95 % band).
#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "identify_parts.hpp"

namespace epclutch::app {

namespace {

const identification::CostProfile* profile_of(const ModelIdentifyOutput& r, const std::string& key) {
  for (const auto& p : r.profiles) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

std::string ends(double value, double low, double high) { return fmt::format("-{:.3g} / +{:.3g}", value - low, high - value); }

}  // namespace

identify_parts::Trust identify_parts::trust(const ModelIdentifyOutput& r) {
  Trust t;
  const auto& f = r.fit;
  t.source.assign(f.parameters.size(), "jacobian");
  if (r.bootstrap && r.bootstrap->trusted == "bootstrap") {
    t.source.assign(f.parameters.size(), "bootstrap");
    t.why = r.bootstrap->why;
    return t;
  }
  if (!f.residuals.explained) {
    t.why = "the residuals are not the sensor's white noise: the Jacobian's standard errors (and a profile, which weighs the cost by their "
            "variance) are too narrow; --bootstrap N gives intervals that hold";
    return t;
  }
  std::string confirmed, replaced;
  for (std::size_t i = 0; i < f.parameters.size(); ++i) {
    const auto* p = profile_of(r, f.parameters[i].key);
    if (p == nullptr) continue;
    if (p->agrees) {
      confirmed += (confirmed.empty() ? "" : ", ") + p->key;
    } else {
      t.source[i] = "profile";
      replaced += fmt::format("{}{} (profile {}{} against the Jacobian's +-{:.3g})", replaced.empty() ? "" : "; ", p->key, ends(p->value, p->low, p->high),
                              p->low_open || p->high_open ? ", open" : "", 1.96 * f.parameters[i].std_error);
    }
  }
  if (!replaced.empty()) {
    t.why = "the cost is not quadratic over the Jacobian's interval of " + replaced + ": the profile does not linearise the model";
  } else if (r.bootstrap) {
    t.why = r.bootstrap->why;
  } else {
    t.why = "the residuals are the sensor's white noise, where the Jacobian's intervals hold (--bootstrap N checks them)";
  }
  if (!confirmed.empty()) t.why += "; the profile of " + confirmed + " agrees with the Jacobian's";
  return t;
}

void identify_parts::add_parameters(Record& j, ModelIdentifyOutput& r) {
  const auto& f = r.fit;
  const Trust t = trust(r);
  std::vector<Record> params, correlated, poor;
  for (std::size_t i = 0; i < f.parameters.size(); ++i) {
    const auto& p = f.parameters[i];
    Record pr{{"key", {p.key}}, {"value", {p.value}}, {"std_error", {p.std_error}}};
    // the 95 % interval of the source trusted
    double low = p.value - 1.96 * p.std_error, high = p.value + 1.96 * p.std_error;
    const auto* prof = profile_of(r, p.key);
    if (t.source[i] == "bootstrap") {
      low = r.bootstrap->intervals[i].low;
      high = r.bootstrap->intervals[i].high;
    } else if (t.source[i] == "profile") {
      low = prof->low;
      high = prof->high;
    }
    r.intervals.push_back({low, high, t.source[i]});
    pr.emplace_back("interval_low", Value{low});
    pr.emplace_back("interval_high", Value{high});
    pr.emplace_back("interval_from", Value{t.source[i]});
    if (r.bootstrap) {
      pr.emplace_back("bootstrap_low", Value{r.bootstrap->intervals[i].low});
      pr.emplace_back("bootstrap_high", Value{r.bootstrap->intervals[i].high});
      pr.emplace_back("bootstrap_std", Value{r.bootstrap->intervals[i].std});
    }
    if (prof != nullptr) {
      pr.emplace_back("profile_low", Value{prof->low});
      pr.emplace_back("profile_high", Value{prof->high});
      pr.emplace_back("profile_open", Value{prof->low_open || prof->high_open});
      pr.emplace_back("profile_agrees", Value{prof->agrees});
    }
    for (auto& kv : Record{{"start", {p.start}}, {"lower", {p.lower}}, {"upper", {p.upper}}, {"at_bound", {p.at_bound}}}) pr.push_back(std::move(kv));
    params.push_back(std::move(pr));
    const double rel = p.value != 0.0 ? p.std_error / std::abs(p.value) : p.std_error;
    if (p.at_bound || !(rel < 0.5)) {
      poor.push_back({{"key", {p.key}},
                      {"why", {p.at_bound ? std::string("ends on its bound: widen --bounds, or the model lacks what it stands in for")
                                          : fmt::format("standard error {:.0f} % of the value: the logs barely excite it; fix it (--set) or excite more", 100.0 * rel)}}});
    }
    for (std::size_t k = i + 1; k < f.parameters.size(); ++k) {
      const double c = f.correlation[i][k];
      if (std::abs(c) > 0.95) {
        correlated.push_back({{"key_a", {p.key}},
                              {"key_b", {f.parameters[k].key}},
                              {"correlation", {c}},
                              {"advice", {"fix one of them (--set) or excite more (logs with other motions, supply pressures or temperatures)"}}});
      }
    }
  }
  j.emplace_back("parameters", Value{params});
  const bool same = std::all_of(t.source.begin(), t.source.end(), [&](const std::string& s) { return s == t.source.front(); });
  j.emplace_back("intervals", Value{same && !t.source.empty() ? t.source.front() : std::string("mixed")});
  j.emplace_back("intervals_why", Value{t.why});
  r.intervals_why = t.why;
  if (r.bootstrap) {
    j.emplace_back("bootstrap_resamples", Value{static_cast<long>(r.bootstrap->resamples)});
    j.emplace_back("bootstrap_failed", Value{static_cast<long>(r.bootstrap->failed)});
    j.emplace_back("bootstrap_blocks", Value{static_cast<long>(r.bootstrap->blocks)});
    j.emplace_back("bootstrap_wall_time_s", Value{r.bootstrap->wall_time});
  }
  if (!r.profiles.empty()) {
    j.emplace_back("profile_threshold", Value{r.profiles.front().threshold});
    j.emplace_back("profile_wall_time_s", Value{r.profiles.back().wall_time});
  }
  std::vector<Record> rows;
  for (const auto& row : f.correlation) {
    Record c;
    for (std::size_t k = 0; k < row.size(); ++k) c.emplace_back(f.parameters[k].key, std::isfinite(row[k]) ? Value{row[k]} : Value{});
    rows.push_back(std::move(c));
  }
  j.emplace_back("correlated", Value{correlated});
  j.emplace_back("correlation", Value{rows});
  j.emplace_back("poorly_determined", Value{poor});
}

std::string identify_parts::profile_csv(const std::vector<identification::CostProfile>& profiles) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "key,value,cost,cost_rise,threshold,ok\n");
  for (const auto& p : profiles) {
    const double base = std::find_if(p.points.begin(), p.points.end(), [&](const auto& q) { return q.value == p.value; })->cost;
    for (const auto& q : p.points) {
      fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{}\n", p.key, q.value, q.cost, q.cost - base, p.threshold, q.ok ? 1 : 0);
    }
  }
  return fmt::to_string(out);
}

std::string identify_parts::load_band_csv(const plant::PlantParams& start, const plant::PlantParams& fitted, const ModelIdentifyOutput& r) {
  const auto& b = fitted.load.basis;
  const auto& f = r.fit;
  if (b.kind() == physics::LoadBasisKind::Exponential) return {};
  // the weights' covariance: the Jacobian's correlations with each key's spread of the intervals
  // trusted (the bootstrap's standard deviation where it is trusted)
  const Trust t = trust(r);
  std::vector<int> at(static_cast<std::size_t>(b.size()), -1);
  std::vector<double> spread(f.parameters.size(), 0.0);
  for (std::size_t i = 0; i < f.parameters.size(); ++i) {
    const auto& key = f.parameters[i].key;
    if (key.rfind("plant.theta_", 0) == 0) at[static_cast<std::size_t>(key.back() - '1')] = static_cast<int>(i);
    spread[i] = t.source[i] == "bootstrap" ? r.bootstrap->intervals[i].std : f.parameters[i].std_error;
  }
  if (std::none_of(at.begin(), at.end(), [](int i) { return i >= 0; })) return {};
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "y_m,f_fit_n,f_low_n,f_high_n,f_start_n\n");
  constexpr int kPoints = 101;
  for (int k = 0; k < kPoints; ++k) {
    const double y = fitted.stroke * k / (kPoints - 1);
    std::array<double, physics::kMaxBasisFunctions> phi{};
    b.evaluate(y, phi.data());
    double var = 0.0;
    for (int a = 0; a < b.size(); ++a) {
      for (int c = 0; c < b.size(); ++c) {
        const int i = at[static_cast<std::size_t>(a)], j = at[static_cast<std::size_t>(c)];
        if (i < 0 || j < 0) continue;
        const double corr = i == j ? 1.0 : f.correlation[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
        if (std::isfinite(corr)) var += phi[static_cast<std::size_t>(a)] * phi[static_cast<std::size_t>(c)] * corr * spread[static_cast<std::size_t>(i)] * spread[static_cast<std::size_t>(j)];
      }
    }
    const double force = physics::load_force(b, y, fitted.load.theta.data()), half = 1.96 * std::sqrt(std::max(0.0, var));
    fmt::format_to(std::back_inserter(out), "{},{},{},{},{}\n", y, force, force - half, force + half, physics::load_force(start.load.basis, y, start.load.theta.data()));
  }
  return fmt::to_string(out);
}

}  // namespace epclutch::app
