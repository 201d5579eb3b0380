// SPDX-License-Identifier: Apache-2.0
// `epclutch presets`: every preset with its source.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/physics/valve_flow.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/presets.hpp"

namespace epclutch::app {

using namespace io;

std::vector<PresetRow> preset_rows() {
  std::vector<PresetRow> rows;
  for (const auto& p : plant::plant_presets()) rows.push_back({"plant", std::string(p.name), std::string(p.source)});
  for (const auto& p : plant::valve_presets()) rows.push_back({"valves", std::string(p.name), std::string(p.source)});
  for (const auto& p : control::controller_presets()) rows.push_back({"controller", std::string(p.name), std::string(p.source)});
  rows.push_back({"basis", "thesis-ch3", "two B-splines of 3.5, knots 0 / 0.5 / 8 mm, (3.25)/(3.26)"});
  rows.push_back({"basis", "appendix-a", "three B-splines of Appendix A, knots 0 / 2 / 8.5 / 11.5 mm, (A.14)-(A.21)"});
  rows.push_back({"basis", "exponential", "K_l (1 - e^{-L_l y}) - M_l y, (4.2), Table 4.3"});
  return rows;
}

}  // namespace epclutch::app
