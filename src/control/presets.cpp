// SPDX-License-Identifier: Apache-2.0
#include "epclutch/control/presets.hpp"

#include <array>

namespace epclutch::control {
namespace {
constexpr std::array<ControllerPresetInfo, 2> kPresets{{
    {"pre-prototype", "Table 4.3 pre-prototype column (Feb. 2008): K_l 4000, L_l 500, M_l 20000, alpha_1 400, lambda_1 0.01, alpha_2 3.839, lambda_2 1, k 382, b 10; beta_1 = alpha_1/k^2 = 2.741e-3 (printed 0.03); model Table 4.2", 0.03},
    {"prototype", "Table 4.3 prototype column (Apr. 2009): K_l 5300, L_l 700, M_l 20000, alpha_1 400, beta_1 4, lambda_1 1e-5, alpha_2 2.726, lambda_2 1, k 10, b 10; model Table 4.2", 4.0},
}};
}  // namespace

std::span<const ControllerPresetInfo> controller_presets() noexcept { return kPresets; }

ControlModelParams table_4_2_model(const physics::ExponentialLoadParams& load) {
  ControlModelParams m;  // the defaults are Table 4.2
  m.load.basis = physics::LoadBasis::exponential(load);
  m.load.theta = {1.0, 0.0, 0.0, 0.0};
  return m;
}

std::optional<SwitchedControllerParams> controller_preset(std::string_view name) {
  SwitchedControllerParams p;
  if (name == "pre-prototype") {
    p.model = table_4_2_model({4000.0, 500.0, 20000.0});
    p.local = {382.0, 400.0, 400.0 / (382.0 * 382.0), 0.01, 10.0};
    p.global = {3.839, 1.0};
    p.epsilon = 9.7e-7;  // Remark 4.2.3 (the analysis recomputes it: `epclutch analyze`)
  } else if (name == "prototype") {
    p.model = table_4_2_model({5300.0, 700.0, 20000.0});
    p.local = {10.0, 400.0, 4.0, 1e-5, 10.0};
    p.global = {2.726, 1.0};
    p.epsilon = 4.5e-7;
  } else {
    return std::nullopt;
  }
  p.deadband = 0.4e-3;  // 4.5.3
  return p;
}

}  // namespace epclutch::control
