// SPDX-License-Identifier: Apache-2.0
// epclutch bound SCENARIO.toml [--json]: the physical floor of tracking for the scenario's
// plant, valves and reference (minimum reach time per step, floor of the mean absolute error).

#include <fmt/core.h>

#include <memory>

#include "commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/app/commands.hpp"

namespace epclutch::cli {

std::function<int()> register_bound(CLI::App& app) {
  struct Args {
    std::string scenario, plant, requirements;
    std::vector<std::string> sets;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("bound", "The physical floor of position tracking for a scenario's plant, valves and reference");
  c->add_option("scenario", a->scenario, "Scenario TOML file")->required();
  c->add_option("--plant", a->plant, "The actuator: a plant preset or a scenario file whose [plant] and [valves] replace the scenario's");
  c->add_option("-s,--set", a->sets, "Override a scenario key: KEY=VALUE (plant.KEY and valves.KEY apply to --plant's actuator)");
  add_requirements_option(c, a->requirements);
  c->add_flag("--json", a->json, "Print JSON");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const auto sets = with_requirements(a->requirements, a->sets);
    const auto s = a->plant.empty() ? app::load_scenario(a->scenario, sets) : app::load_scenario_on_actuator(a->scenario, a->plant, sets);
    const app::BoundReport r = app::bound(s, a->scenario);
    if (a->json) {
      fmt::print("{}\n", app::to_json(r.record()));
      return 0;
    }
    fmt::print("physical floor of tracking: {} (plant {}{}, valve delays {:.3g} / {:.3g} ms)\n", a->scenario, a->plant.empty() ? s.plant_preset : a->plant,
               a->plant.empty() || !app::names_a_file(a->plant) ? "" : " (preset " + s.plant_preset + ")", 1e3 * s.config.valves.supply_delay, 1e3 * s.config.valves.exhaust_delay);
    fmt::print("  {:>8} {:>8} {:>8} {:>10} {:>14} {:>16} {:>14}\n", "t [s]", "from", "to [mm]", "tol [mm]", "min reach [ms]", "error int [mm s]",
               "required [ms]");
    for (const auto& st : r.bound.steps) {
      if (st.t_start >= r.cycle_length) continue;  // one cycle's steps
      const std::string required = r.requirement.judged(st.to)
                                       ? fmt::format("{:.1f}{}", 1e3 * r.requirement.required_reach_time(std::abs(st.to - st.from)),
                                                     r.impossible(st) ? " impossible" : "")
                                       : std::string("-");
      fmt::print("  {:8.3f} {:8.2f} {:8.2f} {:10.2f} {:>14} {:16.4f} {:>14}\n", st.t_start, 1e3 * st.from, 1e3 * st.to, 1e3 * st.tolerance,
                 st.reached ? fmt::format("{:.1f}", 1e3 * st.reach_time) : std::string("not reached"), 1e3 * st.error_integral, required);
    }
    fmt::print("  floor of the mean absolute position error over {:.1f} s: {:.4f} mm\n", r.bound.duration,
               1e3 * r.bound.floor_mean_abs_error);
    if (const long n = r.impossible_steps(); n > 0) {
      fmt::print("  {} judged step{} cannot meet the requirement's reach time on this actuator (its minimum reach time is longer)\n", n,
                 n == 1 ? "" : "s");
    }
    return 0;
  };
}

}  // namespace epclutch::cli
