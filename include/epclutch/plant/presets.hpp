// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Named parameter sets, each with the thesis table it comes from (`epclutch presets`).

#include <optional>
#include <span>
#include <string_view>

#include "epclutch/plant/model.hpp"
#include "epclutch/plant/valves.hpp"

namespace epclutch::plant {

struct PresetInfo {
  std::string_view name;
  std::string_view source;  //!< the thesis table, and what was filled in from elsewhere
};

//! thesis-ch4 (Table 4.2), thesis-ch5 (Table 5.1), thesis-ch6 (Table 6.1), thesis-appendix-a.
std::span<const PresetInfo> plant_presets() noexcept;
std::optional<PlantParams> plant_preset(std::string_view name);

//! pre-prototype, prototype (Tables 2.1/2.2), ideal (no delay).
std::span<const PresetInfo> valve_presets() noexcept;
std::optional<ValveSetParams> valve_preset(std::string_view name);

//! The weights theta a basis gets on the command line when none are given: thesis-ch3 [4, 5]
//! (Figure 3.2, Table 5.1), appendix-a the ballistic fit of Appendix A Table 1, exponential [1]
//! with the pre-prototype load of Table 4.3.
physics::LoadModel default_load(physics::LoadBasisKind kind);

}  // namespace epclutch::plant
