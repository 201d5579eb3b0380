// SPDX-License-Identifier: Apache-2.0
#include "epclutch/plant/presets.hpp"

#include <array>

namespace epclutch::plant {
namespace {

//! Table 5.1: the observer experiments of Chapter 5 (Nov. 2007 truck data, pre-prototype valves).
PlantParams table_5_1() {
  PlantParams p;
  p.mass = 10.0;
  p.chamber.area_a = 12.3e-3;
  p.chamber.area_b = 11.848e-3;
  p.chamber.area_rod = 4.52e-4;
  p.chamber.ambient_pressure = 1e5;
  p.chamber.temperature = 293.0;
  p.chamber.gas_constant = 288.0;
  p.chamber.volume_a0 = 0.148e-3;
  p.chamber.volume_b0 = 0.012;
  p.flow.supply_pressure = 9.5e5;
  p.flow.density = 1.185;
  p.flow.conductance_restriction = 5e-8;
  p.flow.conductance_supply = 17e-9;
  p.flow.conductance_exhaust = 23e-9;
  p.flow.duty_start_supply = 0.07;
  p.flow.duty_start_exhaust = 0.07;
  p.flow.duty_full_supply = 0.93;
  p.flow.duty_full_exhaust = 0.93;
  p.friction.viscous = 2500.0;
  p.friction.stiffness = 1e6;
  p.friction.coulomb = 400.0;
  p.friction.deflection_damping = 0.0;
  p.load.basis = physics::LoadBasis::thesis_ch3();
  p.load.theta = {4.0, 5.0, 0.0, 0.0};
  return p;
}

PlantParams table_6_1() {
  PlantParams p = table_5_1();  // R_0/R_1 are not in Table 6.1 (on/off valves): Table 5.1's are kept
  p.friction.viscous = 2500.0;
  p.friction.coulomb = 200.0;
  p.load.theta = {3.0, 6.0, 0.0, 0.0};
  p.flow.conductance_exhaust = 32.5e-9;
  return p;
}

PlantParams table_4_2() {
  // Table 4.2 is the control-design model: one area, one volume, one conductance C for both
  // valves, D = 2000. What a 5-state plant needs beyond it (A_B, A_0, V_B0, C_r, K_z, F, R_0/R_1)
  // comes from Table 5.1; the load is the exponential (4.2) with Table 4.3's pre-prototype terms.
  PlantParams p = table_5_1();
  p.friction.viscous = 2000.0;
  p.flow.conductance_supply = 26.7e-9;
  p.flow.conductance_exhaust = 26.7e-9;
  p.load.basis = physics::LoadBasis::exponential({4000.0, 500.0, 20000.0});
  p.load.theta = {1.0, 0.0, 0.0, 0.0};
  return p;
}

PlantParams appendix_a_table() {
  PlantParams p;
  p.mass = 10.0;
  p.chamber.area_a = 12.3e-3;
  p.chamber.area_b = 11.848e-3;
  p.chamber.area_rod = 12.3e-3 - 11.848e-3;
  p.chamber.volume_a0 = 0.148e-3;
  // Printed 1.2e-4 m^3: with V_B = V_B0 - A_B y chamber B would vanish at y = 10 mm, inside the
  // stroke. The 0.012 m^3 of Tables 5.1/6.1 (same actuator) is used (docs/model.md).
  p.chamber.volume_b0 = 1.2e-2;
  p.chamber.ambient_pressure = 1.095e5;
  p.chamber.temperature = 293.0;
  p.chamber.gas_constant = 288.0;
  p.flow.supply_pressure = 9e5;
  p.flow.density = 1.185;  // not in the Appendix A table: Table 5.1's
  p.flow.conductance_supply = 19e-9;
  p.flow.conductance_exhaust = 21.4e-9;
  p.flow.conductance_restriction = 5e-8;
  p.flow.b_supply = 0.1;
  p.flow.b_exhaust = -0.7;
  p.flow.b_in = 0.5;
  p.flow.b_out = 0.5;  // B_out is not printed: taken equal to B_in (docs/model.md)
  p.flow.critical_ratio = physics::kCriticalPressureRatio;  // printed 0.582, a digit swap
  p.flow.duty_start_supply = 0.07;
  p.flow.duty_start_exhaust = 0.07;
  p.flow.duty_full_supply = 0.93;
  p.flow.duty_full_exhaust = 0.93;
  p.friction.viscous = 5000.0;
  p.friction.stiffness = 1e6;
  p.friction.deflection_damping = 5000.0;
  p.friction.coulomb = 200.0;
  p.load.basis = physics::LoadBasis::appendix_a();
  p.load.theta = {9.3850e5, -0.5817e5, 0.3909e5, 0.0};  // Table 1, ballistic
  return p;
}

constexpr std::array<PresetInfo, 4> kPlantPresets{{
    {"thesis-ch4", "Table 4.2 (control-design model; A_B, A_0, V_B0, C_r, K_z, F, R_0/R_1 from Table 5.1; exponential load (4.2) with Table 4.3 pre-prototype K_l, L_l, M_l)"},
    {"thesis-ch5", "Table 5.1 (observer experiments; two-spline load of 3.5, theta = [4, 5])"},
    {"thesis-ch6", "Table 6.1 (simulations of Chapter 6; theta = [3, 6]; R_0/R_1 from Table 5.1)"},
    {"thesis-appendix-a", "Appendix A parameter table (B-valued flows, full LuGre with D_z, P0 = 1.095e5, P_S = 9e5; three-spline load, theta from Table 1 ballistic; V_B0 = 0.012 and B_out = B_in, see docs/model.md)"},
}};

constexpr std::array<PresetInfo, 3> kValvePresets{{
    {"pre-prototype", "Tables 2.1/2.2, pre-prototype SO valve set: 0.67 ms input-to-air delay, both valves"},
    {"prototype", "Tables 2.1/2.2, prototype SO valve set: 5 ms input-to-air delay, both valves (the 20 ms opening restriction of 2.2.2 is min_open_interval_s, off)"},
    {"ideal", "no delay, no restriction"},
}};

}  // namespace

std::span<const PresetInfo> plant_presets() noexcept { return kPlantPresets; }

std::optional<PlantParams> plant_preset(std::string_view name) {
  if (name == "thesis-ch4") return table_4_2();
  if (name == "thesis-ch5") return table_5_1();
  if (name == "thesis-ch6") return table_6_1();
  if (name == "thesis-appendix-a") return appendix_a_table();
  return std::nullopt;
}

std::span<const PresetInfo> valve_presets() noexcept { return kValvePresets; }

std::optional<ValveSetParams> valve_preset(std::string_view name) {
  if (name == "pre-prototype") return ValveSetParams{0.67e-3, 0.67e-3, 0.0};
  if (name == "prototype") return ValveSetParams{5e-3, 5e-3, 0.0};
  if (name == "ideal") return ValveSetParams{0.0, 0.0, 0.0};
  return std::nullopt;
}

physics::LoadModel default_load(physics::LoadBasisKind kind) {
  physics::LoadModel m;
  switch (kind) {
    case physics::LoadBasisKind::ThesisCh3:
      m.basis = physics::LoadBasis::thesis_ch3();
      m.theta = {4.0, 5.0, 0.0, 0.0};
      break;
    case physics::LoadBasisKind::AppendixA:
      m.basis = physics::LoadBasis::appendix_a();
      m.theta = {9.3850e5, -0.5817e5, 0.3909e5, 0.0};
      break;
    case physics::LoadBasisKind::Exponential:
      m.basis = physics::LoadBasis::exponential({4000.0, 500.0, 20000.0});
      m.theta = {1.0, 0.0, 0.0, 0.0};
      break;
  }
  return m;
}

}  // namespace epclutch::plant
