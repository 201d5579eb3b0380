// SPDX-License-Identifier: Apache-2.0
#pragma once
//! `epclutch campaign`: a population of clutches (io/campaign.hpp) run configuration by
//! configuration on the same sampled values and noise, metrics only, on threads here or task by
//! task on any executor (Python: concurrent.futures, Dask). A task is one (run, configuration);
//! its row depends only on the campaign and the task, so every executor gives the same runs.csv.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "epclutch/io/campaign.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/runs_csv.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::app {

//! One run of one configuration: a row of runs.csv (io/runs_csv.hpp, with its reader and writer).
using io::CampaignRow;
using io::parse_runs_csv;
using io::row_before;
using io::runs_csv;

//! The metrics of metrics.json that a campaign leaves out of runs.csv: they measure the machine.
bool wall_clock_metric(const std::string& name) noexcept;

//! A finished run whose floor ratio is above this, or whose position estimate stayed more than
//! sim::kLostEstimateDistance from the position for kLostEstimateTime, lost track of the clutch:
//! summary.json counts and lists it beside the failures, and it meets no engagement step in the
//! headline share.
inline constexpr double kLostFloorRatio = 2.0;
inline constexpr double kLostEstimateTime = 0.5;  //!< [s]
//! Whether a finished run lost track.
bool lost_track(const CampaignRow& r);

//! The linear-interpolation percentile p in [0, 1] of sorted values (numpy's default); NaN of none.
double percentile(const std::vector<double>& sorted, double p);

class CampaignRunner {
 public:
  //! With `check`, reads and probes every run's scenario first (each configuration, the sampled
  //! values applied): an invalid sampled value is an InputError naming the campaign file, the
  //! [vary] keys and the run, before any run, on `jobs` threads (0: the machine's cores).
  //! `progress(done, total)` reports the check.
  explicit CampaignRunner(io::Campaign c, bool check = true, const std::function<void(long, long)>& progress = {}, int jobs = 0);
  const io::Campaign& campaign() const noexcept { return c_; }
  //! Runs x configurations; task t is run t / configurations of configuration t % configurations.
  long tasks() const noexcept { return c_.runs * static_cast<long>(c_.configurations.size()); }
  //! One task, metrics only: a run stopped by numerical trouble is a row with status "failed".
  //! Thread-safe; the attraction level (epsilon = "auto") and the physical floor are computed
  //! once per distinct controller and per distinct plant and reference.
  CampaignRow run(long task) const;
  //! The rows of several tasks, their runs in one batch (sim::simulate_batch: at most
  //! sim::BatchPlant::kMaxLanes, best of one configuration): the rows run() gives, bit for bit.
  std::vector<CampaignRow> run_batch(std::span<const long> tasks) const;
  //! The scenario of a task, completed (what `reproduce_command` runs).
  io::Scenario scenario(long task) const;
  //! What reading each configuration's scenario did beyond its files (the keys a configuration's
  //! `set` of a kind dropped), one line each, naming the configuration.
  const std::vector<std::string>& notes() const noexcept { return notes_; }
  //! Floors computed, attraction levels computed (for the benchmarks and tests).
  std::pair<long, long> cache_misses() const;

 private:
  //! The row's identity and the task's completed scenario, epsilon filled.
  io::Scenario prepare(long task, CampaignRow& row) const;
  //! The row's status and metrics from the run's result.
  void finish(const io::Scenario& s, const sim::SimulationResult& r, CampaignRow& row) const;
  io::Campaign c_;
  std::vector<std::string> notes_;
  mutable std::mutex m_;
  mutable std::map<std::string, double> epsilon_, floor_;
  mutable long floor_misses_ = 0, epsilon_misses_ = 0;
};

//! How run_campaign runs.
struct CampaignRunOptions {
  int jobs = 1;                                         //!< threads
  //! Runs of one configuration stepped together (sim::simulate_batch), at most
  //! sim::BatchPlant::kMaxLanes; 1: one at a time. The rows are the same for every batch.
  int batch = 1;
  std::function<void(long done, long total, long failed)> progress;  //!< from the calling thread, about 10 times a second
  const std::atomic<int>* stop = nullptr;               //!< non-zero: take no new task (what is done is returned)
  //! Each row as it is made (one call at a time, from the thread that made it): the journal of
  //! `epclutch campaign`, which survives kill -9 (io::CampaignJournal).
  std::function<void(const CampaignRow&)> on_row;
};

//! Runs every task not already in `done` (a resumed campaign's rows); returns all rows, sorted
//! by run then configuration. Interrupted by `stop`, the rows of the tasks that finished.
std::vector<CampaignRow> run_campaign(const CampaignRunner& r, std::vector<CampaignRow> done, const CampaignRunOptions& o);

//! summary.json: per configuration, the count of runs and failures by reason, the share of runs
//! meeting 2.2.1 on every engagement step, mean, min, P5, P50, P95 and max of every metric over
//! the runs that finished, and the `worst` runs by floor ratio with the command reproducing each.
std::string summary_json(const io::Campaign& c, const std::vector<CampaignRow>& rows, bool complete, int worst, double wall_time);

//! What the command prints per configuration: runs, failures, the 2.2.1 share, floor ratio and
//! openings per step (P50, P95).
std::string summary_text(const io::Campaign& c, const std::vector<CampaignRow>& rows);
//! sensitivity.json: per configuration, per metric, every sampled key's rank correlation,
//! variance share and binned means (app/sensitivity.hpp).
std::string sensitivity_json(const io::Campaign& c, const std::vector<CampaignRow>& rows);

//! Writes runs.csv, summary.json and campaign.toml (the campaign's text) into `out`; with
//! `keep_traces` > 0 (and a complete campaign) the worst runs of each configuration again with
//! their trace, in worst/CONFIGURATION-run-N/ as `simulate` writes them. Commits `out`.
void write_campaign(const CampaignRunner& r, const std::vector<CampaignRow>& rows, bool complete, int keep_traces, double wall_time,
                    io::OutputDir& out);

//! The worst rows of a configuration: finished runs by floor ratio (or mean position error), largest first.
std::vector<const CampaignRow*> worst_rows(const std::vector<CampaignRow>& rows, int config, int n);

}  // namespace epclutch::app
