// SPDX-License-Identifier: Apache-2.0
// Sensitivity of a campaign's metrics to its sampled values (app/sensitivity.hpp).
#include "epclutch/app/sensitivity.hpp"

#include "epclutch/app/campaign.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace epclutch::app {

namespace {

//! Ranks 1..n, ties sharing their mean rank.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = mean;
    i = j + 1;
  }
  return r;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  if (x.size() < 2) return 0.0;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n, my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0.0 && syy > 0.0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

//! The metrics of a row for the sensitivity: its own, and failed / lost_track.
std::vector<std::pair<std::string, double>> metrics_of(const io::CampaignRow& r) {
  std::vector<std::pair<std::string, double>> m;
  m.emplace_back("failed", r.status == "ok" ? 0.0 : 1.0);
  if (r.status != "ok") return m;
  m.emplace_back("lost_track", lost_track(r) ? 1.0 : 0.0);
  for (const auto& kv : r.metrics) m.push_back(kv);
  return m;
}

//! The flattened sampled values of a row (runs.csv's sampled columns).
std::vector<double> values_of(const io::CampaignRow& r) {
  std::vector<double> v;
  for (const auto& key : r.values) v.insert(v.end(), key.begin(), key.end());
  return v;
}

//! One configuration's rows in runs.csv's order (the results do not depend on the executor's).
std::vector<const io::CampaignRow*> rows_of(const std::vector<io::CampaignRow>& rows, int config) {
  std::vector<const io::CampaignRow*> out;
  for (const auto& r : rows) {
    if (r.config == config) out.push_back(&r);
  }
  std::sort(out.begin(), out.end(), [](const io::CampaignRow* a, const io::CampaignRow* b) { return io::row_before(*a, *b); });
  return out;
}

}  // namespace

double rank_correlation(const std::vector<double>& x, const std::vector<double>& y) { return pearson(ranks(x), ranks(y)); }

std::vector<MetricSensitivity> sensitivities(const io::Campaign& c, const std::vector<io::CampaignRow>& rows, int config, int bins) {
  const auto columns = c.value_columns();
  // per metric, per run: (values, metric)
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::pair<std::vector<double>, double>>> samples;
  for (const io::CampaignRow* r : rows_of(rows, config)) {
    const auto v = values_of(*r);
    if (v.size() != columns.size()) continue;
    for (const auto& [name, x] : metrics_of(*r)) {
      if (!std::isfinite(x)) continue;
      auto [it, fresh] = samples.try_emplace(name);
      if (fresh) order.push_back(name);
      it->second.emplace_back(v, x);
    }
  }
  std::vector<MetricSensitivity> out;
  for (const auto& name : order) {
    const auto& s = samples[name];
    if (s.size() < 3) continue;
    std::vector<double> y;
    for (const auto& p : s) y.push_back(p.second);
    if (std::all_of(y.begin(), y.end(), [&](double v) { return v == y.front(); })) continue;
    MetricSensitivity ms{name, {}};
    double mean_y = std::accumulate(y.begin(), y.end(), 0.0) / static_cast<double>(y.size()), var_y = 0.0;
    for (double v : y) var_y += (v - mean_y) * (v - mean_y);
    var_y /= static_cast<double>(y.size());
    for (std::size_t k = 0; k < columns.size(); ++k) {
      std::vector<double> x;
      for (const auto& p : s) x.push_back(p.first[k]);
      KeySensitivity ks;
      ks.key = columns[k];
      ks.n = static_cast<long>(x.size());
      ks.rank_correlation = rank_correlation(x, y);
      // equal-count bins of the value
      std::vector<std::size_t> idx(x.size());
      std::iota(idx.begin(), idx.end(), std::size_t{0});
      std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
      const std::size_t nb = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(bins, 1)), x.size() / 2));
      double between = 0.0;
      for (std::size_t b = 0; b < nb; ++b) {
        const std::size_t lo = x.size() * b / nb, hi = x.size() * (b + 1) / nb;
        SensitivityBin bin;
        bin.low = x[idx[lo]];
        bin.high = x[idx[hi - 1]];
        double sum = 0.0;
        for (std::size_t i = lo; i < hi; ++i) sum += y[idx[i]];
        bin.n = static_cast<long>(hi - lo);
        bin.mean = sum / static_cast<double>(bin.n);
        between += static_cast<double>(bin.n) * (bin.mean - mean_y) * (bin.mean - mean_y);
        ks.bins.push_back(bin);
      }
      if (x.size() >= 10 * nb && var_y > 0.0) ks.variance_share = std::min(1.0, between / static_cast<double>(x.size()) / var_y);
      ms.keys.push_back(std::move(ks));
    }
    std::stable_sort(ms.keys.begin(), ms.keys.end(),
                     [](const KeySensitivity& a, const KeySensitivity& b) { return std::abs(a.rank_correlation) > std::abs(b.rank_correlation); });
    out.push_back(std::move(ms));
  }
  return out;
}

std::vector<WorstInCommon> worst_in_common(const io::Campaign& c, const std::vector<io::CampaignRow>& rows, int config,
                                           const std::vector<const io::CampaignRow*>& worst) {
  const auto columns = c.value_columns();
  std::vector<std::vector<double>> fleet(columns.size());
  for (const io::CampaignRow* r : rows_of(rows, config)) {
    const auto v = values_of(*r);
    if (v.size() != columns.size()) continue;
    for (std::size_t k = 0; k < v.size(); ++k) fleet[k].push_back(v[k]);
  }
  std::vector<WorstInCommon> out;
  if (worst.empty()) return out;
  for (std::size_t k = 0; k < columns.size(); ++k) {
    auto sorted = fleet[k];
    if (sorted.empty()) continue;
    std::sort(sorted.begin(), sorted.end());
    WorstInCommon w;
    w.key = columns[k];
    w.fleet_mean = std::accumulate(sorted.begin(), sorted.end(), 0.0) / static_cast<double>(sorted.size());
    double pct = 0.0, sum = 0.0;
    for (const io::CampaignRow* r : worst) {
      const double v = values_of(*r)[k];
      sum += v;
      // the mid-rank percentile of v among the fleet's values
      const auto below = std::lower_bound(sorted.begin(), sorted.end(), v) - sorted.begin();
      const auto upto = std::upper_bound(sorted.begin(), sorted.end(), v) - sorted.begin();
      pct += (0.5 * static_cast<double>(below + upto)) / static_cast<double>(sorted.size());
    }
    w.mean_percentile = pct / static_cast<double>(worst.size());
    w.worst_mean = sum / static_cast<double>(worst.size());
    out.push_back(w);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const WorstInCommon& a, const WorstInCommon& b) { return std::abs(a.mean_percentile - 0.5) > std::abs(b.mean_percentile - 0.5); });
  return out;
}

}  // namespace epclutch::app
