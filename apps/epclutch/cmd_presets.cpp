// SPDX-License-Identifier: Apache-2.0
// epclutch presets: every named preset with its source.

#include <fmt/core.h>

#include "commands.hpp"
#include "epclutch/app/commands.hpp"

namespace epclutch::cli {

std::function<int()> register_presets(CLI::App& app) {
  CLI::App* c = app.add_subcommand("presets", "List every named preset with its source (thesis table)");
  return [c]() -> int {
    if (!c->parsed()) return -1;
    const char* titles[][2] = {
        {"plant", "plant presets ([plant] preset = ...):"},
        {"valves", "valve sets ([valves] preset = ...; without one: 2 ms supply / 3.5 ms exhaust delay, 6.1.1):"},
        {"controller", "controller presets ([controller] preset = ..., epclutch analyze --preset ...):"},
        {"basis", "load bases (load_basis = ..., epclutch load-curve --basis ...):"},
    };
    const auto rows = app::preset_rows();
    for (const auto& t : titles) {
      fmt::print("{}\n", t[1]);
      for (const auto& r : rows) {
        if (r.kind == t[0]) fmt::print("  {:<20} {}\n", r.name, r.source);
      }
    }
    return 0;
  };
}

}  // namespace epclutch::cli
