// SPDX-License-Identifier: Apache-2.0
#pragma once
// The CLI's commands, one file each; main.cpp wires them into CLI11.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "epclutch/log.hpp"

namespace epclutch::cli {

//! Each register_* adds its subcommand and returns the action to run when it was chosen.
std::function<int()> register_simulate(CLI::App& app);
std::function<int()> register_replay(CLI::App& app);
std::function<int()> register_load_curve(CLI::App& app);
std::function<int()> register_presets(CLI::App& app);
std::function<int()> register_keys(CLI::App& app);
std::function<int()> register_analyze(CLI::App& app);
std::function<int()> register_observe(CLI::App& app);
std::function<int()> register_bound(CLI::App& app);
std::function<int()> register_identify(CLI::App& app);
std::function<int()> register_campaign(CLI::App& app);
std::function<int()> register_tune(CLI::App& app);
std::function<int()> register_compare(CLI::App& app);
std::function<int()> register_report(CLI::App& app);
std::function<int()> register_ecu_config(CLI::App& app);

//! How the commands that read a log (observe, identify) take its columns: --map, --scale,
//! --offset, --gauge (io::LogOptions).
struct LogArgs {
  std::vector<std::string> map, scale, offset, gauge;
};
void add_log_options(CLI::App* c, LogArgs& a);
//! The log, read with the options; what reading it skipped printed as a warning each.
Log read_log_warned(const std::string& file, const LogArgs& a);

//! --requirements FILE of the commands that judge steps (simulate, replay, bound, campaign, tune).
inline void add_requirements_option(CLI::App* c, std::string& file) {
  c->add_option("--requirements", file, "A TOML file of [requirements] (and [metrics] zone and bands) every step is judged by, before --set");
}
//! The requirements file's keys as overrides, then `sets` (the command line's own win).
std::vector<std::string> with_requirements(const std::string& file, const std::vector<std::string>& sets);

}  // namespace epclutch::cli
