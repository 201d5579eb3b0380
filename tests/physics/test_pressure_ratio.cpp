// SPDX-License-Identifier: Apache-2.0
// (3.12)-(3.16): values, continuity at r = B0 and r = 1, monotonicity, range.
#include <gtest/gtest.h>

#include "epclutch/physics/pressure_ratio.hpp"

using namespace epclutch::physics;

namespace {
const double kBs[] = {-1.0, -0.7, -0.3, 0.0, 0.1, 0.5, 1.0};
}

TEST(PressureRatio, Omega0Values) {
  EXPECT_DOUBLE_EQ(omega0(0.0), 1.0);
  EXPECT_DOUBLE_EQ(omega0(0.6), 0.8);  // sqrt(1 - 0.36)
  EXPECT_DOUBLE_EQ(omega0(1.0), 0.0);
  EXPECT_DOUBLE_EQ(omega0(1.5), 0.0);  // no reverse flow through the model orifice
}

TEST(PressureRatio, ExtremeBGiveTheirFlowTypes) {
  for (double r = 0.0; r <= 1.0; r += 0.01) {
    // B = 1: isentropic (choked below B0), B = -1: incompressible laminar 1 - r
    const double iso = r <= kCriticalPressureRatio ? 1.0 : std::sqrt(1.0 - std::pow((r - 0.528) / (1 - 0.528), 2));
    EXPECT_NEAR(omega(r, 1.0), iso, 1e-12) << r;
    EXPECT_NEAR(omega(r, -1.0), 1.0 - r, 1e-12) << r;
    EXPECT_EQ(omega(r, 0.0), omega0(r));
  }
}

TEST(PressureRatio, ContinuousAtCriticalRatioAndAtOne) {
  for (double b : kBs) {
    const double d = 1e-12;
    EXPECT_NEAR(omega(kCriticalPressureRatio - d, b), omega(kCriticalPressureRatio + d, b), 1e-9) << b;
    // near r = 1 the functions behave like sqrt(1 - r): the jump over 2d is O(sqrt(d))
    EXPECT_NEAR(omega(1.0 - d, b), omega(1.0 + d, b), 1e-5) << b;
    EXPECT_EQ(omega(1.0, b), 0.0) << b;
  }
}

TEST(PressureRatio, NonIncreasingAndInUnitRangeOnDenseGrid) {
  for (double b : kBs) {
    double prev = omega(0.0, b);
    EXPECT_NEAR(prev, 1.0, 1e-15);
    for (int i = 1; i <= 120000; ++i) {
      const double r = i * 1e-5;
      const double w = omega(r, b);
      ASSERT_LE(w, prev + 1e-15) << "b=" << b << " r=" << r;
      ASSERT_GE(w, 0.0);
      ASSERT_LE(w, 1.0);
      prev = w;
    }
  }
}

namespace {
// a minimal forward-mode dual number: what sqrt_bounded_slope needs of ceres::Jet
struct Dual {
  double a = 0.0, v = 0.0;
};
}  // namespace

TEST(PressureRatio, SqrtBoundedSlopeIsExactForDoublesAndBoundsTheDerivative) {
  using epclutch::physics::kSqrtSlopeFloor;
  using epclutch::physics::sqrt_bounded_slope;
  for (double x : {0.0, 1e-12, 1e-6, kSqrtSlopeFloor, 0.25, 1.0}) EXPECT_EQ(sqrt_bounded_slope(x), std::sqrt(x));
  // above the floor: the exact derivative 1 / (2 sqrt x)
  const Dual big = sqrt_bounded_slope(Dual{0.25, 1.0});
  EXPECT_DOUBLE_EQ(big.a, 0.5);
  EXPECT_DOUBLE_EQ(big.v, 1.0);
  // below it: exact value, derivative held at the floor's
  const Dual small = sqrt_bounded_slope(Dual{1e-10, 1.0});
  EXPECT_DOUBLE_EQ(small.a, 1e-5);
  EXPECT_DOUBLE_EQ(small.v, 0.5 / std::sqrt(kSqrtSlopeFloor));
}
