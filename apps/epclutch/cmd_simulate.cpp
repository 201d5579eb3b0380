// SPDX-License-Identifier: Apache-2.0
// epclutch simulate SCENARIO.toml --out DIR [--set KEY=VALUE]... [--seed N]
// epclutch replay COMMANDS.csv --plant PRESET_OR_SCENARIO --out DIR

#include <charconv>
#include <memory>

#include "commands.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"
#include "run.hpp"

namespace epclutch::cli {
namespace {
struct SimulateArgs {
  std::string scenario;
  std::vector<std::string> sets;
  std::optional<std::string> seed;
  RunOptions run;
  std::string plant;  // replay
  std::string requirements;
};

void add_common(CLI::App* c, SimulateArgs& a) {
  c->add_option("-o,--out", a.run.out, "Output folder (created; replaced only with --force)")->required();
  c->add_flag("-f,--force", a.run.force, "Replace an existing output folder");
  c->add_flag("-q,--quiet", a.run.quiet, "No progress or summary");
  c->add_flag("--no-trace", a.run.no_trace, "Metrics only: no trace.csv (a fraction of the memory for long runs)");
  c->add_option("-s,--set", a.sets, "Override a scenario key: KEY=VALUE (TOML value), repeatable");
  c->add_option("--seed", a.seed, "Noise seed, an integer from 0 to 2^63 - 1 (overrides simulation.seed)");
  add_requirements_option(c, a.requirements);
}

}  // namespace

std::vector<std::string> with_requirements(const std::string& file, const std::vector<std::string>& sets) {
  if (file.empty()) return sets;
  std::vector<std::string> all = io::read_requirements_file(file);
  all.insert(all.end(), sets.begin(), sets.end());
  return all;
}

std::function<int()> register_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* c = app.add_subcommand("simulate", "Run a scenario: plant, valves, sensors, commands or controller, reference");
  c->add_option("scenario", a->scenario, "Scenario TOML file")->required();
  add_common(c, *a);
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    a->run.command = "simulate";
    const io::Scenario s = app::load_scenario(a->scenario, with_requirements(a->requirements, a->sets), parse_seed(a->seed));
    return run_scenario(s, a->run);
  };
}

std::function<int()> register_replay(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* c = app.add_subcommand("replay", "Feed recorded valve commands to the plant model (open loop, 6.1.1)");
  c->add_option("commands", a->scenario, "COMMANDS.csv: t_s,u_supply,u_exhaust or t_s,u")->required();
  c->add_option("--plant", a->plant, "Plant preset name or scenario file")->required();
  add_common(c, *a);
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    a->run.command = "replay";
    const io::Scenario s = app::replay_scenario(a->scenario, a->plant, with_requirements(a->requirements, a->sets), parse_seed(a->seed));
    return run_scenario(s, a->run);
  };
}

}  // namespace epclutch::cli
