// SPDX-License-Identifier: Apache-2.0
// The PD-PWM baseline: duty mapping through the inverse of (3.19), direction, deadband, derivative.
#include <gtest/gtest.h>

#include "epclutch/control/pd_pwm.hpp"
#include "epclutch/physics/valve_flow.hpp"

using namespace epclutch;
using namespace epclutch::control;

TEST(PdPwm, MeanOpeningIsProportionalToTheEffort) {
  PdPwmParams p;
  p.kd = 0.0;
  for (double err : {0.25e-3, 0.5e-3, 0.75e-3, 1e-3, 3e-3}) {
    PdPwmController c(p);
    const auto d = c.decide(5e-3 - err, 5e-3);
    const double opening = physics::mean_valve_opening(d.duties.supply, p.duty_start, p.duty_full);
    EXPECT_NEAR(opening, std::min(p.kp * err, 1.0), 1e-12) << err;
    EXPECT_EQ(d.duties.exhaust, 0.0);
    EXPECT_EQ(d.mode, ControlMode::PdPwm);
    PdPwmController c2(p);
    const auto e = c2.decide(5e-3 + err, 5e-3);
    EXPECT_NEAR(physics::mean_valve_opening(e.duties.exhaust, p.duty_start, p.duty_full), std::min(p.kp * err, 1.0), 1e-12);
    EXPECT_EQ(e.duties.supply, 0.0);
  }
}

TEST(PdPwm, DeadbandClosesBothValves) {
  PdPwmController c({});
  const auto d = c.decide(5.1e-3, 5e-3);
  EXPECT_EQ(d.duties, (ValveCommand{0, 0}));
  EXPECT_EQ(d.mode, ControlMode::Off);
}

TEST(PdPwm, DerivativeOnTheMeasurementBrakesAnApproach) {
  PdPwmParams p;
  p.kp = 100.0;
  PdPwmController still(p), moving(p);
  double y = 0.0;
  ControlDecision a, b;
  for (int k = 0; k < 50; ++k) {
    a = still.decide(2e-3, 5e-3);
    b = moving.decide(y, 5e-3);
    y = std::min(y + 0.1e-3, 2e-3);  // arriving at 0.1 m/s, then at rest at 2 mm
    if (k == 15) {
      EXPECT_LT(b.duties.supply, a.duties.supply) << "moving towards the set point opens less";
    }
  }
}
