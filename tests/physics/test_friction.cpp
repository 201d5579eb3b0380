// SPDX-License-Identifier: Apache-2.0
// LuGre (3.7)/(3.8) against the normalized form (5.1)/(5.2); steady state; |z| <= 1.
#include <gtest/gtest.h>

#include <random>

#include "epclutch/physics/friction.hpp"

using namespace epclutch::physics;

TEST(Friction, NormalizedFormEqualsFullLuGreUnderRescaling) {
  FrictionParams p{5000.0, 200.0, 1e6, 5000.0};  // Appendix A: D_v, F_C, K_z, D_z
  std::mt19937 g(3);
  std::uniform_real_distribution<double> uv(-0.3, 0.3), uz(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const double v = uv(g), zn = uz(g);
    const double zd = p.coulomb / p.stiffness * zn;  // z_defl = (F/K_z) z
    EXPECT_NEAR(lugre_deflection_rate(p, v, zd) * p.stiffness / p.coulomb, normalized_deflection_rate(p, v, zn), 1e-9);
    EXPECT_NEAR(lugre_friction_force(p, v, zd), normalized_friction_force(p, v, zn), 1e-9);
  }
}

TEST(Friction, SteadySlidingGivesCoulombPlusViscous) {
  FrictionParams p{2500.0, 400.0, 1e6, 0.0};
  const double v = 0.05;
  double z = 0.0;
  for (int k = 0; k < 20000; ++k) z += 1e-5 * normalized_deflection_rate(p, v, z);
  EXPECT_NEAR(z, 1.0, 1e-9);
  EXPECT_NEAR(normalized_friction_force(p, v, z), p.coulomb + p.viscous * v, 1e-5);
}

TEST(Friction, DeflectionStaysWithinOne) {
  FrictionParams p{2500.0, 200.0, 1e6, 0.0};
  std::mt19937 g(5);
  std::uniform_real_distribution<double> uv(-0.2, 0.2);
  double z = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double v = uv(g);
    z += 1e-6 * normalized_deflection_rate(p, v, z);  // K_z/F |v| dt <= 1: Euler keeps |z| <= 1
    ASSERT_LE(std::abs(z), 1.0 + 1e-12);
  }
}
