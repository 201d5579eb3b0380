// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Campaign files (docs/campaigns.md): a base scenario, a number of runs, a seed, the scenario
//! keys each run varies ([vary]: distributions, lists, grids) and the configurations compared on
//! the very same sampled clutches and noise ([[compare]], common random numbers). Read and
//! validated here, every message naming the file, the line and the key; run by app::campaign.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/sampler.hpp"

namespace epclutch::io {

//! One [[compare]] entry (or the single configuration "base").
struct CampaignConfiguration {
  std::string name;
  std::filesystem::path base;     //!< its base scenario: the entry's own `base`, or the campaign's
  std::string base_text;          //!< its text
  std::vector<std::string> sets;  //!< KEY=VALUE overrides of the base scenario
  long line = 0;                  //!< where the entry is in the campaign file
  //! Overrides the application resolves once for the configuration, applied to every run after
  //! the sampled values: the ECU's nominal models (nominal_ecu_overrides) and
  //! controller.epsilon=... for a dual-mode epsilon = "auto" (the calibration the fleet ships
  //! with, made on the base scenario).
  std::vector<std::string> resolved;
};

struct Campaign {
  std::string file;                  //!< the campaign file as named ("<dict>" from Python)
  std::string text;                  //!< its text
  std::filesystem::path base;        //!< the base scenario (relative to the campaign file); "" when every configuration has its own
  std::vector<std::string> overrides;  //!< --set: scenario keys for every configuration
  long runs = 0;
  std::uint64_t seed = 1;
  std::vector<sim::VariedKey> vary;
  std::vector<long> vary_lines;      //!< the line of each [vary] key
  std::vector<CampaignConfiguration> configurations;
  std::vector<ScenarioTemplate> templates;  //!< one per configuration: base + its sets + --set
  //! A tune candidate's campaign (app::tuned_campaign): the one configuration kept and the
  //! candidate's sets after its own; empty for a campaign as its file says.
  std::string tuned_configuration;
  std::vector<std::string> tuned_sets;

  //! The noise seed of run `run` (simulation.seed), the same for every configuration.
  std::uint64_t run_seed(long run) const noexcept;
  //! The sampled values as KEY=VALUE overrides (shortest round-trip numbers).
  std::vector<std::string> value_overrides(const std::vector<std::vector<double>>& values) const;
  //! The scenario of configuration `config` in run `run` with its sampled `values`, read (the
  //! checks that need dynamics are app::complete_scenario's).
  Scenario scenario(int config, long run, const std::vector<std::vector<double>>& values) const;
  //! The command line that runs it alone: `epclutch simulate BASE --set ... --seed S --out OUT`.
  std::string reproduce_command(int config, long run, const std::vector<std::vector<double>>& values, const std::string& out) const;
  //! The names of the sampled columns of runs.csv: the key, or KEY_1..KEY_n for an array.
  std::vector<std::string> value_columns() const;
  //! A digest of what determines the results (texts and overrides): --resume checks it.
  std::string fingerprint() const;
};

//! The longest campaign.
inline constexpr long kMaxCampaignRuns = 10'000'000;

//! Reads and validates a campaign file. `overrides` are --set: `runs=N` and `seed=N` set the
//! campaign's own keys, every other KEY=VALUE a scenario key of every configuration. Throws
//! InputError naming the campaign file, line and key (or --set). The base and every
//! configuration are read once here; the sampled values are checked by app::CampaignRunner.
Campaign read_campaign(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});
//! The same from text. With `base_texts` (path -> text, as in the configurations), the base
//! scenarios come from there instead of their files (a campaign rebuilt on another machine).
Campaign read_campaign_text(const std::string& text, const std::string& file, const std::vector<std::string>& overrides = {},
                            const std::map<std::string, std::string>* base_texts = nullptr);

//! The ECU's models of a campaign configuration: its estimator's and its predictive controller's
//! design models (and the valve delays they assume) are the nominal clutch of `s`, the
//! configuration's scenario resolved before [vary] is applied, so that a sampled clutch changes
//! the plant and never what the ECU believes. Returns the overrides that pin them
//! (observer.model, observer.supply_delay_s, observer.exhaust_delay_s; for a predictive
//! controller without an observer model controller.model and its delays; a switched
//! controller's spline theta, controller.theta), leaving out each key
//! the configuration sets itself (`sets`: its `set` and --set): `observer.model = "plant"` or
//! `controller.model = "plant"` there is the oracle, a model that follows every clutch.
std::vector<std::string> nominal_ecu_overrides(const Scenario& s, const std::vector<std::string>& sets);

}  // namespace epclutch::io
