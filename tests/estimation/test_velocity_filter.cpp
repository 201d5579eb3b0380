// SPDX-License-Identifier: Apache-2.0
// The velocity filter s a^2 / (s + a)^2 of 4.1.1.
#include <gtest/gtest.h>

#include <cmath>

#include "epclutch/estimation/velocity_filter.hpp"

using epclutch::estimation::VelocityFilter;

TEST(VelocityFilter, ConstantGivesZeroAndRampGivesItsSlope) {
  VelocityFilter f(40.0, 1e-3);
  for (int k = 0; k < 100; ++k) EXPECT_NEAR(f.update(5e-3), 0.0, 1e-15);
  VelocityFilter g(40.0, 1e-3);
  double v = 0.0;
  for (int k = 0; k < 1000; ++k) v = g.update(0.05 * k * 1e-3);  // 0.05 m/s
  // the held (staircase) input adds a sawtooth whose filtered ripple is ~1e-4 of the slope
  EXPECT_NEAR(v, 0.05, 1e-3 * 0.05);
}

TEST(VelocityFilter, GainAtThePoleFrequencyIsHalfTheDerivative) {
  // |H(j a)| = a * a^2 / (a^2 + a^2) = a / 2: a sine of angular frequency a comes out with half
  // the amplitude of its derivative (up to the ZOH, a 1 ms sample being small against 1/40 s)
  const double a = 40.0, T = 1e-3;
  VelocityFilter f(a, T);
  double peak = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double v = f.update(std::sin(a * k * T));
    if (k > 10000) peak = std::max(peak, std::abs(v));
  }
  EXPECT_NEAR(peak, a / 2, 0.02 * a / 2);
}
