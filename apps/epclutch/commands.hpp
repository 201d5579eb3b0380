#pragma once
// The CLI's commands, one file each; main.cpp wires them into CLI11.

#include <CLI/CLI.hpp>
#include <functional>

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

}  // namespace epclutch::cli
