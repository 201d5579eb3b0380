// SPDX-License-Identifier: Apache-2.0
#pragma once
// The readers of the [plant], [observer] and [controller] tables, shared by scenarios and
// `epclutch observe`: internal to io.

#include <filesystem>
#include <string>

#include "epclutch/io/scenario.hpp"
#include "toml_reader.hpp"

namespace epclutch::io::detail {

//! A scenario file's text (at most kMaxScenarioBytes); InputError naming the file: a folder,
//! not there, unreadable or too large.
std::string scenario_file_text(const std::filesystem::path& path);

//! The [plant] table of a scenario (its preset, keys, load and integrator) into s.config.plant,
//! s.plant_preset and s.config.integrator, with the cross-checks.
void read_plant(Reader r, Scenario& s);

//! plant.load_table = [[y_m, f_n], ...] or load_table_file = "FILE.csv" (y_m,f_n): a measured
//! release-force table fitted to the basis in force, its weights replacing theta, a note in s.notes
//! saying how well (load_table.cpp).
void read_load_table(Reader& r, Scenario& s, plant::PlantParams& p);

//! The load basis of a name the reader has already checked against the list.
physics::LoadBasisKind basis_kind(const Reader& r, const std::string& key, const std::string& s);

//! The [controller] table (controller_table.cpp): its kind and that kind's keys into s.config.controller.
void read_controller(Reader r, Scenario& s);

//! The tables a scenario file may hold; a file read for a part of it (a --plant actuator, a
//! design model, model.toml) is refused, naming file, line and table, for any other top-level key
//! (a misspelt [valve] read as no valves at all, silently).
void check_scenario_tables(const toml::table& doc, const std::string& file);

//! A design model key (observer.model, controller.model): a plant preset; "plant" (`fallback`,
//! the scenario's plant); a scenario file whose [plant] table is the model (relative to the
//! scenario's folder); or a table of [plant] keys. `name` receives the preset, "" for the
//! fallback, or kModelTable (written back as a table); `preset` the preset the model starts from.
plant::PlantParams read_design_model(Reader& r, std::string_view key, const plant::PlantParams& fallback, std::string& name,
                                     std::string& preset);

//! The [observer] table (observer_table.cpp): its kind and that kind's keys into s.config.estimator.
void read_observer(Reader r, Scenario& s);

}  // namespace epclutch::io::detail
