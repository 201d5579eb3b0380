// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The plant of several clutches at once (a batch of lanes, one clutch per lane): the model (6.1)
//! with its end stops and state check as plant::Plant, its state and parameters as a structure of
//! arrays, stepped a SIMD register of lanes at a time (xsimd where the build has it, else one lane
//! at a time). Every lane gives the numbers plant::Plant gives for its clutch, to the last bit: the
//! same operations in the same order (sqrt, +, -, *, / are exactly rounded in a SIMD lane as in a
//! scalar; the branches of the flows, the load's pieces and the end stops become selections; the
//! exponential load's exp is the scalar std::exp per lane). Off-line (the sim floor): the ECU
//! core stays scalar.

#include <array>
#include <span>

#include "epclutch/plant/plant.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::sim {

class BatchPlant {
 public:
  static constexpr int kMaxLanes = 8;

  //! Whether two clutches can share a batch: the integrator (Euler or RK4, one step), the load's
  //! basis (kind, pieces, coefficients), the flows' B values and duty thresholds and whether the
  //! LuGre deflection damping is on are the same; every other constant may differ by lane.
  static bool compatible(const plant::PlantParams& a, const plant::IntegratorSettings& ia, const plant::PlantParams& b,
                         const plant::IntegratorSettings& ib) noexcept;
  //! Whether an integrator can be batched at all (Dopri5's adaptive substeps cannot).
  static bool batchable(const plant::IntegratorSettings& s) noexcept { return s.kind != plant::Integrator::Dopri5; }

  //! `lanes` clutches (1 .. kMaxLanes, compatible with the first), each at its initial state.
  BatchPlant(std::span<const plant::PlantParams> lanes, const plant::IntegratorSettings& s) noexcept;

  int lanes() const noexcept { return n_; }
  void set_state(int lane, const plant::PlantState& x) noexcept;
  plant::PlantState state(int lane) const noexcept;
  //! The supply pressure of one lane from now on (a supply fault) [Pa].
  void set_supply_pressure(int lane, double p) noexcept;
  //! One step of every lane with its duties (after the delays), as plant::Plant::step; the state
  //! check of each lane into `status`.
  void step(const ValveCommand* duties, Status* status) noexcept;

  //! The lanes a step takes at once on this machine's build (1 without SIMD).
  static int simd_width() noexcept;

  //! The constants per lane, structure of arrays (public for the kernel's translation unit).
  struct Lanes {
    using A = std::array<double, kMaxLanes>;
    A y{}, v{}, pa{}, pb{}, z{};                    // state
    A mass{}, area_a{}, area_b{}, rod_force{};      // M, A_A, A_B, A_0 P_0
    A va0{}, vb0{}, rt{}, p0{}, ps{};              // V_A0, V_B0, R T_0, P_0, P_S
    A ks{}, ke{}, kr{};                             // rho_0 C_s, rho_0 C_e, rho_0 C_r
    A coulomb{}, viscous{}, stiffness{}, damping{}; // F, D, K_z, D_z F / K_z
    A stroke{};
    std::array<A, 4> theta{};                       // load weights
    A os{}, oe{};                                   // the step's mean openings
  };

 private:
  int n_ = 0;
  plant::PlantParams first_;  // the shared structure (basis, B values, thresholds)
  plant::IntegratorSettings s_;
  bool damping_on_ = false;
  Lanes l_{};
};

}  // namespace epclutch::sim
