// SPDX-License-Identifier: Apache-2.0
#pragma once
//! runs.csv, a campaign's table of runs (docs/campaigns.md): one row per run of a configuration,
//! written and read back (`campaign --resume`) beside the CSV reader, with its tokenizer.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "epclutch/io/campaign.hpp"

namespace epclutch::io {

//! One run of one configuration: a row of runs.csv.
struct CampaignRow {
  int config = 0;
  long run = 0;
  std::uint64_t seed = 0;
  std::vector<std::vector<double>> values;              //!< the sampled values, one vector per [vary] key
  std::vector<std::pair<std::string, double>> metrics;  //!< metrics.json's numbers (arrays as NAME_1..), wall-clock ones left out
  std::string status = "ok";                            //!< ok | failed
  std::string reason;                                   //!< why a failed run stopped
  //! The metric called `name`, or nullptr.
  const double* metric(const std::string& name) const noexcept {
    for (const auto& [k, v] : metrics) {
      if (k == name) return &v;
    }
    return nullptr;
  }
};

//! Every metric name any row has, first seen in run order (the metric columns of runs.csv).
std::vector<std::string> metric_columns(const std::vector<CampaignRow>& rows);

//! The order of runs.csv: by run, then by configuration.
bool row_before(const CampaignRow& a, const CampaignRow& b) noexcept;

//! runs.csv: run, configuration, seed, the sampled columns, status, reason, then every metric
//! any row has (first seen in run order). Shortest round-trip numbers; rows sorted.
std::string runs_csv(const Campaign& c, std::vector<CampaignRow> rows);
//! The rows of a runs.csv written for this campaign (--resume); InputError naming the file and
//! line where it does not fit.
std::vector<CampaignRow> parse_runs_csv(const Campaign& c, const std::string& text, const std::string& file);

}  // namespace epclutch::io
