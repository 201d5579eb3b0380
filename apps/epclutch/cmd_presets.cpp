// epclutch presets: every named preset with its source.

#include <fmt/core.h>

#include "commands.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/plant/presets.hpp"

namespace epclutch::cli {

std::function<int()> register_presets(CLI::App& app) {
  CLI::App* c = app.add_subcommand("presets", "List every named preset with its source (thesis table)");
  return [c]() -> int {
    if (!c->parsed()) return -1;
    fmt::print("plant presets ([plant] preset = ...):\n");
    for (const auto& p : plant::plant_presets()) fmt::print("  {:<20} {}\n", p.name, p.source);
    fmt::print("valve sets ([valves] preset = ...; without one: 2 ms supply / 3.5 ms exhaust delay, 6.1.1):\n");
    for (const auto& p : plant::valve_presets()) fmt::print("  {:<20} {}\n", p.name, p.source);
    fmt::print("controller presets ([controller] preset = ..., epclutch analyze --preset ...):\n");
    for (const auto& p : control::controller_presets()) fmt::print("  {:<20} {}\n", p.name, p.source);
    fmt::print("load bases (load_basis = ..., epclutch load-curve --basis ...):\n");
    fmt::print("  {:<20} {}\n", "thesis-ch3", "two B-splines of 3.5, knots 0 / 0.5 / 8 mm, (3.25)/(3.26)");
    fmt::print("  {:<20} {}\n", "appendix-a", "three B-splines of Appendix A, knots 0 / 2 / 8.5 / 11.5 mm, (A.14)-(A.21)");
    fmt::print("  {:<20} {}\n", "exponential", "K_l (1 - e^{-L_l y}) - M_l y, (4.2), Table 4.3");
    return 0;
  };
}

}  // namespace epclutch::cli
