// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Controller presets of Table 4.3 (pre-prototype and prototype tuning) over the control-design
//! model of Table 4.2.

#include <optional>
#include <span>
#include <string_view>

#include "epclutch/control/switched.hpp"

namespace epclutch::control {

struct ControllerPresetInfo {
  std::string_view name;
  std::string_view source;
  double beta1_printed;  //!< beta_1 as Table 4.3 prints it
};

std::span<const ControllerPresetInfo> controller_presets() noexcept;

//! The Table 4.2 model with Table 4.3's load terms and gains. beta_1 = alpha_1 / k^2 as the
//! backstepping design requires (THESIS-NOTES.md: the pre-prototype column prints 0.03).
std::optional<SwitchedControllerParams> controller_preset(std::string_view name);

//! The Table 4.2 control-design model with an exponential load (4.2).
ControlModelParams table_4_2_model(const physics::ExponentialLoadParams& load);

}  // namespace epclutch::control
