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


//! Runs the scenario; throws io::InputError / io::SimulationFailure. Returns 0.
int run_scenario(const io::Scenario& s, const RunOptions& o);

}  // namespace epclutch::cli
