// SPDX-License-Identifier: Apache-2.0
#pragma once
//! What drives a campaign's metrics: for each metric and each sampled value, over one
//! configuration's runs, the rank correlation (Spearman's), the metric's mean in equal-count bins
//! of the value, and, where the runs allow, the first-order variance share (the correlation ratio
//! of those bins, Var(E[metric | bin]) / Var(metric)). A run that failed has the metrics
//! `failed` = 1 (0 for the others) and no other; `lost_track` is 1 for a finished run that lost
//! the clutch. And what the worst runs have in common: where their sampled values lie in the
//! fleet's distribution.

#include <string>
#include <vector>

#include "epclutch/io/campaign.hpp"
#include "epclutch/io/runs_csv.hpp"

namespace epclutch::app {

//! The metric's mean over the runs whose value falls in [low, high].
struct SensitivityBin {
  double low = 0.0, high = 0.0;
  double mean = 0.0;
  long n = 0;
};

struct KeySensitivity {
  std::string key;                  //!< the sampled column (runs.csv's name)
  double rank_correlation = 0.0;    //!< Spearman's rho over the runs with both, ties ranked by their mean
  double variance_share = -1.0;     //!< first-order share in [0, 1]; -1 where too few runs (under 10 per bin)
  std::vector<SensitivityBin> bins;
  long n = 0;                       //!< runs with both the value and the metric
};

//! Every sampled key's sensitivity for one metric, the strongest |rank correlation| first.
struct MetricSensitivity {
  std::string metric;
  std::vector<KeySensitivity> keys;
};

//! A sampled key where the worst runs lie: the mean percentile of their values in the fleet's
//! distribution of that key (0.5: like any run), their mean and the fleet's.
struct WorstInCommon {
  std::string key;
  double mean_percentile = 0.5;
  double worst_mean = 0.0, fleet_mean = 0.0;
};

//! Spearman's rank correlation of two samples of equal size (0 where either is constant).
double rank_correlation(const std::vector<double>& x, const std::vector<double>& y);

//! The sensitivities of configuration `config`'s runs: every metric with at least two distinct
//! values and three runs, every sampled column, `bins` equal-count bins (fewer with few runs).
std::vector<MetricSensitivity> sensitivities(const io::Campaign& c, const std::vector<io::CampaignRow>& rows, int config, int bins = 5);

//! Where the given (worst) runs lie in each sampled column, the most unusual first.
std::vector<WorstInCommon> worst_in_common(const io::Campaign& c, const std::vector<io::CampaignRow>& rows, int config,
                                           const std::vector<const io::CampaignRow*>& worst);

}  // namespace epclutch::app
