// SPDX-License-Identifier: Apache-2.0
// The scenario as the commands take it (a file, a text, a preset, an actuator with --plant), with
// the checks that need dynamics; a record as JSON (--json, fit.json).
#include "epclutch/app/commands.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <type_traits>

#include "epclutch/control/analysis.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/physics/valve_flow.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/presets.hpp"
#include "epclutch/sim/bound.hpp"
#include "bytes.hpp"

namespace epclutch::app {

using namespace io;

std::string detail::bytes(double b) {
  if (b >= 1e9) return fmt::format("{:.3g} GB", b / 1e9);
  if (b >= 1e6) return fmt::format("{:.3g} MB", b / 1e6);
  return fmt::format("{:.3g} kB", b / 1e3);
}

void detail::check_steps(const Scenario& s) {
  const std::string where = s.file.empty() ? "scenario" : s.file;
  // the run's steps, or the 0.1 s probe's where the run is shorter
  const double steps = std::max(0.1, s.config.duration) / s.config.integrator.step;
  if (steps > kMaxPlantSteps) {
    throw InputError(where, 0, 0, "plant.step_s",
                     fmt::format("the run needs {} plant steps ({} s in steps of {} s), more than {} (about an hour): use a larger "
                                 "plant.step_s or a shorter simulation.duration_s",
                                 engineering(steps), engineering(s.config.duration), engineering(s.config.integrator.step),
                                 engineering(kMaxPlantSteps)));
  }
}

void complete_scenario(Scenario& s, bool epsilon) {
  detail::check_steps(s);
  const auto& c = s.config;
  // a step that makes the integration unstable for this plant is bad input, found before the
  // run: a 0.1 s probe (supply open, hold, exhaust open, hold; 26 us at 0.1 ms Euler) must stay
  // within the plant's state checks
  plant::Plant probe(c.plant, c.integrator);
  const double h = c.integrator.step;
  const long n = std::max(1L, std::lround(0.1 / h));
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * h;
    const ValveCommand u = t < 0.03 ? ValveCommand{1.0, 0.0} : (t >= 0.05 && t < 0.08) ? ValveCommand{0.0, 1.0} : ValveCommand{0.0, 0.0};
    const Status st = probe.step(u);
    if (st != Status::Ok) {
      const auto& at = s.plant_location;
      throw InputError(at.file, at.line, at.column, "plant",
                       fmt::format("step_s = {:.10g} s is too large for the {} integration of this plant: a 0.1 s probe (supply open, hold, "
                                   "exhaust open) became {} at t = {:.10g} s; use a smaller plant.step_s or integrator = \"rk4\", or "
                                   "check the parameters",
                                   h, c.integrator.kind == plant::Integrator::Euler ? "explicit Euler" : "chosen", status_name(st), t + h));
    }
  }
  // epsilon = "auto" after every other check: the analysis takes about a second where it is not
  // remembered
  if (auto* dm = std::get_if<control::DualModeControllerParams>(&s.config.controller); dm && s.epsilon_auto && epsilon) {
    dm->epsilon = auto_epsilon(s, *dm);
  }
}

Scenario load_scenario(const std::filesystem::path& path, const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed) {
  Scenario s = io::read_scenario(path, overrides, seed);
  complete_scenario(s);
  return s;
}

Scenario parse_scenario(const std::string& text, const std::string& file, const std::vector<std::string>& overrides,
                        std::optional<std::uint64_t> seed) {
  Scenario s = io::read_scenario_text(text, file, overrides, seed);
  complete_scenario(s);
  return s;
}

Scenario scenario_from_plant_preset(const std::string& preset, const std::vector<std::string>& overrides,
                                    std::optional<std::uint64_t> seed) {
  Scenario s = io::read_plant_preset_scenario(preset, overrides, seed);
  complete_scenario(s);
  return s;
}

bool names_a_file(const std::string& plant) {
  // a folder is not an actuator: one named like a preset does not shadow the preset
  std::error_code ec;
  return plant.find(".toml") != std::string::npos || std::filesystem::is_regular_file(plant, ec);
}

Scenario actuator_scenario(const std::string& plant, const std::vector<std::string>& overrides) {
  for (const auto& kv : overrides) {
    if (kv.rfind("plant.", 0) != 0 && kv.rfind("valves.", 0) != 0) {
      throw InputError("--set", 0, 0, kv, "the actuator takes plant.KEY=VALUE and valves.KEY=VALUE overrides only");
    }
  }
  if (names_a_file(plant)) return io::read_actuator(plant, overrides);
  // the simulation table is not used: its duration only satisfies the scenario's own checks
  std::vector<std::string> sets = overrides;
  sets.emplace_back("simulation.duration_s=1");
  return io::read_plant_preset_scenario(plant, sets);
}

Scenario load_scenario_on_actuator(const std::filesystem::path& path, const std::string& plant, const std::vector<std::string>& overrides) {
  std::vector<std::string> actuator_sets, rest;
  for (const auto& kv : overrides) (kv.rfind("plant.", 0) == 0 || kv.rfind("valves.", 0) == 0 ? actuator_sets : rest).push_back(kv);
  Scenario s = io::read_scenario_with_actuator(path, actuator_scenario(plant, actuator_sets), rest);
  complete_scenario(s);
  return s;
}

std::string actuator_text(const Scenario& s, const std::string& what) {
  std::ostringstream o;
  o << "# " << what << "\n# Every parameter in force; `--plant` of this file gives the same actuator.\n\n";
  io::write_plant_tables(o, s);
  return o.str();
}

namespace {
nlohmann::ordered_json json_of(const Record& r);
nlohmann::ordered_json json_of(const Value& x) {
  return std::visit(
      [](const auto& v) -> nlohmann::ordered_json {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, std::monostate>) {
          return nullptr;
        } else if constexpr (std::is_same_v<V, std::vector<Record>>) {
          auto a = nlohmann::ordered_json::array();
          for (const auto& r : v) a.push_back(json_of(r));
          return a;
        } else {
          return nlohmann::ordered_json(v);
        }
      },
      x.v);
}
nlohmann::ordered_json json_of(const Record& r) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : r) j[k] = json_of(v);
  return j;
}
}  // namespace

std::string to_json(const Record& r) { return json_of(r).dump(2); }

}  // namespace epclutch::app
