// SPDX-License-Identifier: Apache-2.0
#pragma once
// The schema of [controller] kind = "pd-pwm": the production PD with PWM and its deadband.
#include "epclutch/control/pd_pwm.hpp"
#include "shared.hpp"

namespace epclutch::io::schema {

template <>
struct KindSchema<control::PdPwmParams> {
  static const KeyBlock& gains() {
    static const KeyBlock b{"the production PD with PWM", rows(pd_pwm())};
    return b;
  }
  static std::vector<const KeyBlock*> blocks() { return {&gains(), &deadband_block()}; }
  static void read(detail::Reader& r, Scenario& s, control::PdPwmParams& p) {
    p.duty_start = s.config.plant.flow.duty_start_supply;  // the production knows its valves
    p.duty_full = s.config.plant.flow.duty_full_supply;
    schema::read(r, pd_pwm(), p);
    schema::read(r, deadband(), p.deadband);
    if (!(p.duty_full > p.duty_start)) r.fail("duty_full", "must exceed duty_start");
  }
  static void write(const Lines& w, const WriteContext&, const control::PdPwmParams& p) {
    schema::write(w.o, pd_pwm(), p);
    schema::write(w.o, deadband(), p.deadband);
  }
};

}  // namespace epclutch::io::schema
