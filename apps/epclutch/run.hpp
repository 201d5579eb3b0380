// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shared by simulate and replay: run a scenario and write trace.csv, metrics.json, scenario.toml.

#include <filesystem>
#include <string>
#include <vector>

#include "epclutch/io/scenario.hpp"
#include "options.hpp"

namespace epclutch::cli {

struct RunOptions {
  std::filesystem::path out;
  bool force = false;
  bool quiet = false;
  bool no_trace = false;  //!< metrics only: no trace.csv, a fraction of the memory
  const char* command = "simulate";
};


//! "45 s", "3 min 20 s", "1.5 h".
std::string duration_text(double seconds);
//! "[#####.....]  45.0 %, 1 min 20 s left" for the share `fraction` done after `elapsed` seconds.
std::string progress_bar(double fraction, double elapsed);

//! Runs the scenario; throws io::InputError / io::SimulationFailure. Returns 0.
int run_scenario(const io::Scenario& s, const RunOptions& o);

}  // namespace epclutch::cli
