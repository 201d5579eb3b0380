// SPDX-License-Identifier: Apache-2.0
// The stability analysis reproduces its own inputs.
#include <gtest/gtest.h>

#include <random>

#include "epclutch/control/analysis.hpp"
#include "epclutch/control/presets.hpp"

using namespace epclutch::control;

namespace {
// The positive-definiteness condition behind (4.32): |P(x1) - P(x1*)| > 2 r A / M |ln(V(x1)/V(x1*))|.
bool positive_definite_everywhere(const ControlModelParams& m, double ratio, int n) {
  const LoadView l = LoadView::of(m);
  auto P = [&](double x) { return m.volume(x) * (l.force(x) + m.area * m.ambient_pressure); };
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double x1 = 0.025 * i / n, x1s = 0.025 * j / n;
      if (i == j) continue;
      if (!(std::abs(P(x1) - P(x1s)) > 2 * ratio * m.area / m.mass * std::abs(std::log(m.volume(x1) / m.volume(x1s))))) return false;
    }
  }
  return true;
}
}  // namespace

TEST(Analysis, AlphaRatioBoundIsMetJustUnderAndViolatedJustAbove) {
  for (const char* name : {"pre-prototype", "prototype"}) {
    const auto p = *controller_preset(name);
    const auto b = alpha_ratio_bound(p.model);
    EXPECT_TRUE(positive_definite_everywhere(p.model, 0.999 * b.bound, 250)) << name;
    // just above, the condition fails next to the minimiser (off-diagonal neighbours of it)
    const LoadView l = LoadView::of(p.model);
    auto P = [&](double x) { return p.model.volume(x) * (l.force(x) + p.model.area * p.model.ambient_pressure); };
    const double x1 = b.x1 + 1e-6, x1s = b.x1s - 1e-6;
    const double lhs = std::abs(P(x1) - P(x1s));
    const double rhs = 2 * 1.001 * b.bound * p.model.area / p.model.mass * std::abs(std::log(p.model.volume(x1) / p.model.volume(x1s)));
    EXPECT_LT(lhs, rhs) << name;
    EXPECT_LT(p.global.alpha2 / p.global.lambda2, b.bound) << name << ": the preset satisfies (4.32)";
  }
}

TEST(Analysis, LHospitalLimitIsTheDiagonalValue) {
  const auto p = *controller_preset("pre-prototype");
  for (double x : {0.0, 3e-3, 8.8e-3, 20e-3}) {
    const double limit = alpha_ratio_limit(p.model, x, x);
    EXPECT_NEAR(alpha_ratio_limit(p.model, x + 1e-6, x), limit, 1e-3 * limit);
    EXPECT_NEAR(alpha_ratio_limit(p.model, x, x + 1e-6), limit, 1e-3 * limit);
  }
}

TEST(Analysis, AttractionLevelSetLiesInOmega1AndTouchesItsBoundary) {
  for (const char* name : {"pre-prototype", "prototype"}) {
    const auto p = *controller_preset(name);
    const auto r = attraction_level(p);
    ASSERT_GT(r.epsilon, 0.0);
    const auto& m = p.model;
    const LoadView l = LoadView::of(m);
    const double limit = m.rt0_umax();
    // the limiting point is on the boundary at level epsilon
    EXPECT_NEAR(std::abs(backstepping_flow(m, l, p.local, r.x1s_worst + r.xi_worst.xi1, r.xi_worst)), limit, 1e-6 * limit) << name;
    EXPECT_NEAR(local_lyapunov(p.local, r.xi_worst), r.epsilon, 1e-6 * r.epsilon);
    // random points of the sub-level set {V1 <= epsilon} lie inside Omega_1 = {|a| <= R T0 Umax}
    std::mt19937 g(5);
    std::normal_distribution<double> n01;
    std::uniform_real_distribution<double> ux(0.0, 0.025), ur(0.0, 1.0);
    for (int i = 0; i < 20000; ++i) {
      double d[3] = {n01(g), n01(g), n01(g)};
      const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double rho = std::cbrt(ur(g)) * std::sqrt(2 * r.epsilon) * (1 - 1e-9);
      const Xi xi{rho * d[0] / norm / std::sqrt(p.local.alpha1), rho * d[1] / norm / std::sqrt(p.local.beta1),
                  rho * d[2] / norm / std::sqrt(p.local.lambda1)};
      const double x1s = ux(g);
      ASSERT_LE(std::abs(backstepping_flow(m, l, p.local, x1s + xi.xi1, xi)), limit * (1 + 1e-9)) << name << " " << i;
    }
    // and beyond epsilon there are points outside: epsilon is the largest such level
    const Xi out{r.xi_worst.xi1 * 1.01, r.xi_worst.xi2 * 1.01, r.xi_worst.xi3 * 1.01};
    EXPECT_GT(std::abs(backstepping_flow(m, l, p.local, r.x1s_worst + out.xi1, out)), limit) << name;
  }
}

TEST(Analysis, MlBoundIsWherePStopsIncreasing) {
  const auto p = *controller_preset("pre-prototype");
  const auto b = ml_bound(p.model);
  EXPECT_NEAR(b.at_x_max, 84314.8, 0.1);  // (4.27) with Tables 4.2/4.3: A(K_l + A P0)/(A x + V) at 25 mm
  auto dP = [&](double ml, double x) {
    auto m = p.model;
    auto e = m.load.basis.exponential_params();
    e.m = ml;
    m.load.basis = epclutch::physics::LoadBasis::exponential(e);
    const LoadView l = LoadView::of(m);
    return m.area * (l.force(x) + m.area * m.ambient_pressure) + m.volume(x) * l.slope(x);
  };
  for (double x = 1e-5; x <= 0.025; x += 1e-5) ASSERT_GT(dP(0.999 * b.worst, x), 0.0) << x;
  bool negative = false;
  for (double x = 1e-5; x <= 0.025 + 1e-12; x += 1e-5) negative = negative || dP(1.001 * b.worst, x) < 0.0;
  EXPECT_TRUE(negative);
}

// The analysis on threads: each start and each refinement computed in its own place, so one,
// two and three threads give the same level, worst point and count of evaluations, bit for bit.
TEST(Analysis, AttractionLevelIsTheSameOnAnyNumberOfThreads) {
  const auto p = *controller_preset("prototype");
  const auto one = attraction_level(p, 0.0, 0.025, 1);
  for (int threads : {2, 3}) {
    const auto r = attraction_level(p, 0.0, 0.025, threads);
    EXPECT_EQ(r.epsilon, one.epsilon) << threads;
    EXPECT_EQ(r.x1s_worst, one.x1s_worst) << threads;
    EXPECT_EQ(r.xi_worst.xi1, one.xi_worst.xi1) << threads;
    EXPECT_EQ(r.xi_worst.xi2, one.xi_worst.xi2) << threads;
    EXPECT_EQ(r.xi_worst.xi3, one.xi_worst.xi3) << threads;
    EXPECT_EQ(r.evaluations, one.evaluations) << threads;
  }
  EXPECT_GT(one.evaluations, 1000000) << "the multistart's rays";
}
