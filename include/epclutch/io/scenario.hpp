#pragma once
//! Scenario files (CONTRACT.md): TOML read with toml++, every key validated, presets applied,
//! `--set KEY=VALUE` overrides, and the fully resolved scenario written back so that it
//! reproduces the run bit for bit.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "epclutch/sim/simulation.hpp"

namespace epclutch::io {

struct Scenario {
  sim::SimulationConfig config;
  std::string file;                    //!< the scenario file as named ("" when built from a preset)
  std::string plant_preset;            //!< plant.preset
  std::string valve_preset;            //!< valves.preset ("" = the 6.1.1 default delays)
  std::filesystem::path commands_file; //!< controller.commands, resolved
  std::filesystem::path reference_file;//!< reference.file, resolved (kind = csv)
  std::string controller_kind = "none";//!< controller.kind as written
  std::string controller_preset;       //!< controller.preset (switched controllers)
  bool epsilon_auto = false;           //!< dual-mode epsilon computed by the analysis
  std::string observer_kind = "none";  //!< observer.kind as written
  std::string observer_model;          //!< observer.model: the plant preset of its model ("" = the plant's)
};

//! Loads and validates a scenario. `overrides` are "KEY=VALUE" strings applied before
//! validation (VALUE is a TOML value; a bare word is taken as a string). `seed` overrides
//! simulation.seed. Throws InputError.
Scenario load_scenario(const std::filesystem::path& path, const std::vector<std::string>& overrides = {},
                       std::optional<std::uint64_t> seed = std::nullopt);

//! Parses scenario text (for tests and bindings); `file` names it in messages and anchors
//! relative paths at its directory.
Scenario parse_scenario(const std::string& text, const std::string& file, const std::vector<std::string>& overrides = {},
                        std::optional<std::uint64_t> seed = std::nullopt);

//! A scenario with the plant preset and every other table at its default (replay --plant NAME),
//! then the overrides. InputError naming --plant for an unknown preset.
Scenario scenario_from_plant_preset(const std::string& preset, const std::vector<std::string>& overrides = {},
                                    std::optional<std::uint64_t> seed = std::nullopt);

//! The kind name of an observer as in files: reduced-order, adaptive-reduced-order, full-order, gradient.
const char* observer_kind_name(estimation::ObserverKind k);

//! Observer settings for `epclutch observe`: an [observer] table of the given kind with the
//! "observer.KEY=VALUE" overrides, over the model of `observer.model` (default thesis-ch5), for a
//! log of the given sample period. `resolved` receives the fully resolved [observer] table.
estimation::ObserverParams observer_settings(const std::string& kind, const std::vector<std::string>& overrides,
                                             double sample_period, std::string* resolved = nullptr);

//! Writes one fully resolved [observer] table.
void write_observer_table(std::ostream& out, const estimation::ObserverParams& p, const std::string& model_name);

//! Writes the fully resolved scenario: every table, every key, defaults included. Files it
//! refers to are named by `commands_name` / `reference_name` (copied beside it by the caller).
void write_scenario(std::ostream& out, const Scenario& s, const std::string& commands_name = "commands.csv",
                    const std::string& reference_name = "reference.csv");

}  // namespace epclutch::io
