// SPDX-License-Identifier: Apache-2.0
#pragma once
//! `epclutch ecu-config SCENARIO --out ecu_params.hpp [--format json]`: the ECU's complete
//! configuration of a scenario (the estimator with its model, valve delays and limits; the
//! controller with its model and settings; the fault monitor) as a C++ header of constexpr
//! structures the ECU core (sim/ecu.hpp) takes, or as JSON with the same values. The values are
//! the ones `simulate` runs (epsilon = "auto" computed, presets and tables resolved), written so
//! that they read back bit for bit (shortest round-trip decimals).

#include <cstddef>
#include <string>
#include <vector>

#include "epclutch/io/scenario.hpp"

namespace epclutch::app {

enum class EcuConfigFormat { Cpp, Json };

//! Why the scenario's design cannot run on the ECU ("" where it can): the true-state estimator
//! reads the plant, an open-loop schedule and "none" are not controllers of a clutch.
std::string ecu_config_problem(const io::Scenario& s);

struct EcuConfigOptions {
  EcuConfigFormat format = EcuConfigFormat::Cpp;
  std::string name_space = "ecu_params";  //!< the C++ namespace of the header's constants
  std::string scenario;                   //!< how the scenario is named in the header's comment
  std::string generator = "epclutch";     //!< the program and version that writes it
};

//! The configuration as the header's or the JSON's text. InputError where ecu_config_problem()
//! has a reason (key "controller" or "observer").
std::string ecu_config(const io::Scenario& s, const EcuConfigOptions& o);

namespace detail {
//! The number of fields the configuration describes of a default value of each parameter struct
//! it writes, against the struct's own count of members (a test: a member added to a struct and
//! not to the writer is missed on the ECU). {name, described, members}.
struct EcuFieldCount {
  std::string type;
  std::size_t described = 0, members = 0;
};
std::vector<EcuFieldCount> ecu_field_counts();
}  // namespace detail

}  // namespace epclutch::app
