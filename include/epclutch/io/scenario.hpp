// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Scenario files (CONTRACT.md): TOML read with toml++, every key validated, presets applied,
//! `--set KEY=VALUE` overrides, and the fully resolved scenario written back so that it
//! reproduces the run bit for bit.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <array>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "epclutch/kinds.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::io {

//! The name a design model (observer.model, controller.model) read from a scenario file or given
//! as a table of [plant] keys goes by: it is written back as that table, every key resolved.
inline constexpr std::string_view kModelTable = "(table)";

struct Scenario {
  sim::SimulationConfig config;
  std::string file;                    //!< the scenario file as named ("" when built from a preset)
  std::string plant_preset;            //!< plant.preset
  std::string valve_preset;            //!< valves.preset ("" = the 6.1.1 default delays)
  std::filesystem::path commands_file; //!< controller.commands, resolved
  std::filesystem::path reference_file;//!< reference.file, resolved (kind = csv)
  std::string controller_preset;       //!< controller.preset (switched controllers)
  bool epsilon_auto = false;           //!< dual-mode epsilon computed by the analysis
  std::string controller_model;        //!< predictive: controller.model, the plant preset of its model ("" = the observer's, else the plant; kModelTable: a file's or a table)
  std::string controller_model_preset; //!< the preset a controller.model table starts from
  std::string observer_model;          //!< observer.model: the plant preset of its model ("" = the plant's; kModelTable: a file's or a table)
  std::string observer_model_preset;   //!< the preset an observer.model table starts from
  double velocity_filter_pole = 40.0;  //!< sensors.velocity_filter_pole_rad_s [rad/s] (4.1.1)
  //! What reading did beyond the file, for the user (one line each: the keys a `--set` of a
  //! table's kind dropped).
  std::vector<std::string> notes;
  //! The kinds, as named in scenario files (the variant's).
  std::string controller_kind() const { return std::string(kind_name(config.controller)); }
  std::string observer_kind() const { return std::string(kind_name(config.estimator)); }
  //! Where [plant] is written, for the messages of the checks that need dynamics.
  struct Location {
    std::string file;
    long line = 0, column = 0;
  } plant_location;
  //! The files this scenario was read from (the scenario, its commands and reference).
  std::vector<std::filesystem::path> inputs() const {
    std::vector<std::filesystem::path> v;
    for (const auto& p : {std::filesystem::path(file), commands_file, reference_file}) {
      if (!p.empty()) v.push_back(p);
    }
    return v;
  }
};

//! The longest run [s] (simulation.duration_s, or the reference's cycles times their length).
inline constexpr double kMaxDuration = 1e6;

//! The largest scenario file read (a scenario is a few KiB).
inline constexpr std::size_t kMaxScenarioBytes = std::size_t{16} << 20;

//! A measured release-force table fitted to a load basis: the non-negative least-squares weights
//! (monotone where every basis function is, (3.22)/(3.23)), the rms and the largest error [N] and
//! where that is [m]. plant.load_table / load_table_file of a scenario.
struct LoadTableFit {
  std::array<double, physics::kMaxBasisFunctions> theta{};
  double rms = 0.0, max_error = 0.0, at = 0.0;
};
LoadTableFit fit_load_table(const physics::LoadBasis& basis, const std::vector<double>& y, const std::vector<double>& f);
//! The note a scenario carries of the fit (its weights and errors).
std::string load_table_note(const physics::LoadBasis& basis, const LoadTableFit& fit, std::size_t points);

//! The folders a scenario, campaign or tune file is found in by its name: each of
//! EPCLUTCH_SCENARIOS_PATH (':'-separated; the pip-installed package sets its own scenarios),
//! then the scenarios/ of the source tree this build was made from, where it exists.
std::vector<std::filesystem::path> scenario_folders();
//! `path` itself where it exists (or is absolute); else, a name such as
//! "thesis-ch6-observer-dual-mode" or "campaigns/worn-cold-low-supply" (with or without .toml),
//! the first file of that name in scenario_folders(); else `path` (its reader names it missing).
std::filesystem::path find_input_file(const std::filesystem::path& path);

//! Reads and validates a scenario (at most kMaxScenarioBytes), found by find_input_file. `overrides` are "KEY=VALUE" strings applied before
//! validation (VALUE is a TOML value; a bare word is taken as a string). `seed` overrides
//! simulation.seed. Throws InputError. The checks that need dynamics are not run here: a
//! dual-mode epsilon = "auto" is left NaN and the plant step is not probed; app::load_scenario
//! (app/commands.hpp) reads and completes a scenario, and is what a run uses.
Scenario read_scenario(const std::filesystem::path& path, const std::vector<std::string>& overrides = {},
                       std::optional<std::uint64_t> seed = std::nullopt);

//! The actuator of a scenario file: its [plant] and [valves] tables (the others are not read),
//! then the overrides (plant.KEY, valves.KEY).
Scenario read_actuator(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});

//! A requirements file (--requirements): its [requirements] and [metrics] tables, checked as a
//! scenario's are (messages naming the file, the line and the key; any other table refused), as
//! --set overrides (KEY=VALUE) that give any scenario that requirement.
std::vector<std::string> read_requirements_file(const std::filesystem::path& path);

//! Reads a scenario whose [plant] and [valves] tables are replaced by those of `actuator` (as
//! resolved): the scenario's reference, metrics and duration on another actuator (`bound --plant`).
Scenario read_scenario_with_actuator(const std::filesystem::path& path, const Scenario& actuator,
                                     const std::vector<std::string>& overrides = {}, std::optional<std::uint64_t> seed = std::nullopt);

//! Reads scenario text; `file` names it in messages and anchors relative paths at its directory.
Scenario read_scenario_text(const std::string& text, const std::string& file, const std::vector<std::string>& overrides = {},
                        std::optional<std::uint64_t> seed = std::nullopt);

//! A scenario's text parsed once and read many times with different overrides (the runs of a
//! campaign): read(o) is read_scenario_text(text, file, base + o), without parsing the text again.
class ScenarioTemplate {
 public:
  //! Parses `text` (InputError on a TOML error) and keeps `base` overrides, applied first.
  ScenarioTemplate(const std::string& text, const std::string& file, std::vector<std::string> base = {});
  Scenario read(const std::vector<std::string>& overrides = {}, std::optional<std::uint64_t> seed = std::nullopt) const;

 private:
  struct Document;
  std::shared_ptr<const Document> doc_;
  std::string file_;
  std::vector<std::string> base_;
};

//! The text of everything the physical floor of a run depends on (plant, integrator, valves,
//! reference, metrics settings, duration): equal texts, equal floors.
std::string floor_key(const Scenario& s);
//! The text of the resolved [controller] table (epsilon excluded): equal texts, equal attraction levels.
std::string controller_key(const Scenario& s);

//! A scenario with the plant preset and every other table at its default (replay --plant NAME),
//! then the overrides. InputError naming --plant for an unknown preset.
Scenario read_plant_preset_scenario(const std::string& preset, const std::vector<std::string>& overrides = {},
                                    std::optional<std::uint64_t> seed = std::nullopt);

//! Observer settings for `epclutch observe`: an [observer] table of the given kind with the
//! "observer.KEY=VALUE" overrides, over the model of `observer.model` (by default the plant of
//! `actuator`, else thesis-ch5), for a log of the given sample period. `resolved` receives the
//! fully resolved [observer] table, its model written as an [observer.model] table.
estimation::ObserverParams observer_settings(const std::string& kind, const std::vector<std::string>& overrides,
                                             double sample_period, std::string* resolved = nullptr,
                                             const Scenario* actuator = nullptr);

//! Every key of a scenario file, per table, with its type or unit, range and meaning, as
//! markdown (`epclutch keys`, docs/scenario-keys.md): the schema the reader and writer use.
std::string scenario_keys_markdown();

//! The keys one kind has, as markdown: `kind` is "observer.ekf", "controller.predictive", ...
//! (InputError naming the choices for another).
std::string scenario_kind_keys_markdown(const std::string& kind);

//! Whether the schema describes `key` of the table `table` (e.g. "plant", "mass_kg").
bool scenario_key_described(std::string_view table, std::string_view key);

//! `s` as a TOML basic string, quotes and escapes included: a path or a name goes into a
//! scenario or an override as data, whatever characters it holds.
std::string toml_quoted(std::string_view s);

//! A design model as an inline TOML table of every [plant] key (`{ preset = "...", mass_kg = ...
//! }`): the value of observer.model or controller.model in an override that stands alone.
std::string model_inline_table(std::string_view preset, const plant::PlantParams& model);

//! Writes the fully resolved [observer] table of a scenario: its kind and every key the kind has.
void write_observer_table(std::ostream& out, const Scenario& s);

//! Writes the resolved [plant] (with its integrator) and [valves] tables of a scenario: the
//! actuator, a scenario file of its own (`--plant FILE`), the model beside an output.
void write_plant_tables(std::ostream& out, const Scenario& s);

//! Writes the fully resolved scenario: every table, every key, defaults included. Files it
//! refers to are named by `commands_name` / `reference_name` (copied beside it by the caller).
void write_scenario(std::ostream& out, const Scenario& s, const std::string& commands_name = "commands.csv",
                    const std::string& reference_name = "reference.csv");

}  // namespace epclutch::io
