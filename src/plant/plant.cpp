// SPDX-License-Identifier: Apache-2.0
#include "epclutch/plant/plant.hpp"

#include <cmath>

namespace epclutch::plant {

Status Plant::step(const ValveCommand& duties) noexcept {
  const auto& f = p_.flow;
  const double os = physics::mean_valve_opening(duties.supply, f.duty_start_supply, f.duty_full_supply);
  const double oe = physics::mean_valve_opening(duties.exhaust, f.duty_start_exhaust, f.duty_full_exhaust);
  switch (s_.kind) {
    case Integrator::Euler: x_ = euler_step(p_, x_, os, oe, s_.step); break;
    case Integrator::Rk4: x_ = rk4_step(p_, x_, os, oe, s_.step); break;
    case Integrator::Dopri5:
      if (!dopri5_integrate(p_, x_, os, oe, s_.step, h_, s_.dopri5)) return Status::NonFinite;
      break;
  }
  apply_end_stops(x_, p_.stroke);
  return check_state(p_, x_);
}

}  // namespace epclutch::plant
