#pragma once
// The CLI's commands, one file each; main.cpp wires them into CLI11.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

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

//! --map and --scale of the commands that read a log (observe, identify).
inline void add_log_options(CLI::App* c, std::vector<std::string>& map, std::vector<std::string>& scale) {
  c->add_option("--map", map, "LOG.csv names of the log's columns: t_s=time,y_m=pos,... (repeatable)");
  c->add_option("--scale", scale, "factors to SI of the log's columns: y_m=1e-3,t_s=1e-3,... (repeatable; or a units row)");
}

//! --requirements FILE of the commands that judge steps (simulate, replay, bound, campaign, tune).
inline void add_requirements_option(CLI::App* c, std::string& file) {
  c->add_option("--requirements", file, "A TOML file of [requirements] (and [metrics] zone and bands) every step is judged by, before --set");
}
//! The requirements file's keys as overrides, then `sets` (the command line's own win).
std::vector<std::string> with_requirements(const std::string& file, const std::vector<std::string>& sets);

}  // namespace epclutch::cli
