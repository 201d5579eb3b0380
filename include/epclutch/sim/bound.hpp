// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The physical floor of position tracking (`epclutch bound`): for each reference step, start at
//! rest in equilibrium at the old set point, hold the valve that moves towards the new one fully
//! open (after its delay) until the position is within tolerance. The time that takes is the
//! minimum reach time of the step; the integral of |y - ref| until then is the least error any
//! controller can accumulate with these valves. Summed over the run and divided by its length it
//! is the floor of the mean absolute position error.

#include <vector>

#include "epclutch/sim/simulation.hpp"

namespace epclutch::sim {

struct StepBound {
  double t_start = 0.0;     //!< time of the reference change [s]
  double from = 0.0, to = 0.0;  //!< set points [m]
  double hold = 0.0;        //!< length of the hold [s]
  double tolerance = 0.0;   //!< band of the reach [m]
  bool reached = false;     //!< within the band before the hold ended
  double reach_time = 0.0;  //!< minimum reach time [s] (the hold length if not reached)
  double error_integral = 0.0;  //!< int |y - to| dt until reached [m s]
};

struct Bound {
  std::vector<StepBound> steps;
  double duration = 0.0;               //!< [s]
  double floor_mean_abs_error = 0.0;   //!< sum of the integrals / duration [m]
};

//! The floor for the scenario's plant (noise-free, its integrator and step), valves and reference.
Bound physical_floor(const SimulationConfig& c);

//! Equilibrium of the plant at rest at position y with p_B = P_0 and no friction force:
//! p_A = (f_l(y) + (A_B + A_0) P_0) / A_A.
plant::PlantState rest_state(const plant::PlantParams& p, double y);

}  // namespace epclutch::sim
