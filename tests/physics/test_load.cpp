// SPDX-License-Identifier: Apache-2.0
// Spline conditions of 3.5 and (A.15)-(A.20) at every knot, f_l' against finite differences,
// the printed xi_1 of (A.21), the exponential load (4.2).
#include <gtest/gtest.h>

#include <random>

#include "epclutch/physics/load.hpp"

using namespace epclutch::physics;

namespace {
// Relative check: |a - b| <= 1e-9 * scale.
void expect_rel(double a, double b, double scale, const char* what) {
  EXPECT_LE(std::abs(a - b), 1e-9 * scale) << what << ": " << a << " vs " << b;
}
// Both pieces meeting at x agree in value (and in slope if `smooth`).
void expect_joint(const PiecewisePolynomial& f, int left, double x, double vscale, double sscale, bool smooth, const char* what) {
  expect_rel(f.piece_value(left, x), f.piece_value(left + 1, x), vscale, what);
  if (smooth) expect_rel(f.piece_slope(left, x), f.piece_slope(left + 1, x), sscale, what);
}
}  // namespace

class Ch3Knots : public ::testing::TestWithParam<std::array<double, 3>> {};

TEST_P(Ch3Knots, ConditionsHoldAtEveryKnot) {
  const auto t = GetParam();
  const LoadBasis b = LoadBasis::thesis_ch3(t).value();
  const auto& p1 = b.spline(0);
  const auto& p2 = b.spline(1);
  // phi_1: zero at t1 (continuous), value 400 and slope 0 at t2, constant after
  expect_joint(p1, 0, t[0], 400, 400 / t[1], false, "phi1 continuous at t1");
  expect_rel(p1.piece_value(1, t[1]), 400.0, 400, "phi1(t2) = 400");
  expect_rel(p1.piece_slope(1, t[1]), 0.0, 400 / (t[1] - t[0]), "phi1'(t2) = 0");
  expect_joint(p1, 1, t[1], 400, 400 / (t[1] - t[0]), true, "phi1 smooth at t2");
  // phi_2: 1e5 (x - t1) on [t1, t2); smooth at t2; slope 0 at t3; constant after
  const double top = 1e5 * (t[1] - t[0]) + 1e5 * (t[2] - t[1]) / 2;
  expect_joint(p2, 0, t[0], top, 1e5, false, "phi2 continuous at t1");
  expect_rel(p2.piece_slope(1, 0.5 * (t[0] + t[1])), 1e5, 1e5, "phi2 linear slope 1e5");
  expect_rel(p2.piece_value(2, t[1]), 1e5 * (t[1] - t[0]), top, "phi2 value at t2");
  expect_joint(p2, 1, t[1], top, 1e5, true, "phi2 smooth at t2");
  expect_rel(p2.piece_slope(2, t[2]), 0.0, 1e5, "phi2'(t3) = 0");
  expect_joint(p2, 2, t[2], top, 1e5, true, "phi2 smooth at t3");
  expect_rel(p2.value(1.0), top, top, "phi2 top value");
  // the thesis's eta_1 for t1 = 0: a1 = -400 / t2^2, b1 = 800 / t2 (from A_1^-1 B_1)
  if (t[0] == 0.0) {
    const auto eta1 = p1.absolute_coefficients(1);
    expect_rel(eta1[0], -400 / (t[1] * t[1]), 400 / (t[1] * t[1]), "a1");
    expect_rel(eta1[1], 800 / t[1], 800 / t[1], "b1");
  }
}
INSTANTIATE_TEST_SUITE_P(Knots, Ch3Knots,
                         ::testing::Values(std::array<double, 3>{0.0, 0.5e-3, 8e-3}, std::array<double, 3>{1e-3, 2e-3, 9e-3},
                                           std::array<double, 3>{0.0, 1.5e-3, 6e-3}));

class AppendixKnots : public ::testing::TestWithParam<std::array<double, 4>> {};

TEST_P(AppendixKnots, ConditionsHoldAtEveryKnot) {
  const auto t = GetParam();
  const double t5 = 2 * t[3] - t[1];
  const LoadBasis b = LoadBasis::appendix_a(t).value();
  const auto& p1 = b.spline(0);
  const auto& p2 = b.spline(1);
  const auto& p3 = b.spline(2);
  const double s = 1e-2;  // value scale [m]
  // (A.15)
  expect_joint(p1, 0, t[0], s, 1, false, "phi1 continuous at t1");
  expect_rel(p1.piece_value(2, t[1]), t[1] - t[0], s, "a1 t2^2 + b1 t2 + c1 = t2 - t1");
  expect_rel(p1.piece_slope(2, t[1]), 1.0, 1, "2 a1 t2 + b1 = 1");
  expect_joint(p1, 1, t[1], s, 1, true, "phi1 smooth at t2");
  expect_rel(p1.piece_slope(2, t[2]), 0.0, 1, "2 a1 t3 + b1 = 0");
  expect_joint(p1, 2, t[2], s, 1, true, "phi1 smooth at t3");
  // (A.16)
  expect_rel(p2.piece_value(1, t[1]), 0.0, s, "a2 t2^2 + b2 t2 + c2 = 0");
  expect_rel(p2.piece_slope(1, t[1]), 0.0, 1, "2 a2 t2 + b2 = 0");
  expect_joint(p2, 1, t[2], s, 1, true, "phi2 continuous at t3 (y + d2)");
  expect_rel(p2.piece_slope(1, t[2]), 1.0, 1, "2 a2 t3 + b2 = 1");
  expect_rel(p2.piece_slope(2, t[2] + 5e-3), 1.0, 1, "slope one after t3");
  // (A.17)
  expect_rel(p3.piece_value(1, t[1]), 0.0, 1e-3, "phi3(t2) = 0");
  expect_rel(p3.piece_slope(1, t[1]), 0.0, 1, "phi3'(t2) = 0");
  expect_rel(p3.piece_value(1, t[3]), 1e-3, 1e-3, "first cubic 1 mm at t4");
  expect_rel(p3.piece_value(2, t[3]), 1e-3, 1e-3, "second cubic 1 mm at t4");
  expect_rel(p3.piece_slope(1, t[3]), 0.0, 1, "first cubic flat at t4");
  expect_rel(p3.piece_slope(2, t[3]), 0.0, 1, "second cubic flat at t4");
  expect_rel(p3.piece_value(2, t5), 0.0, 1e-3, "phi3(t5) = 0");
  expect_rel(p3.piece_slope(2, t5), 0.0, 1, "phi3'(t5) = 0");
  expect_joint(p3, 2, t5, 1e-3, 1, true, "phi3 smooth at t5");
}
INSTANTIATE_TEST_SUITE_P(Knots, AppendixKnots,
                         ::testing::Values(std::array<double, 4>{0.0, 2e-3, 8.5e-3, 11.5e-3},
                                           std::array<double, 4>{0.5e-3, 3e-3, 7e-3, 10e-3}));

TEST(AppendixA, PrintedXi1IsReproduced) {
  // (A.21) prints xi_1 = [-76.92308, 1.3077, -3.0769e-4] (metres); xi_2 and xi_3 are misprinted
  // (THESIS-NOTES.md) and are checked through their conditions above.
  const auto xi1 = LoadBasis::appendix_a().spline(0).absolute_coefficients(2);
  EXPECT_NEAR(xi1[0], -76.92308, 1e-5);
  EXPECT_NEAR(xi1[1], 1.3077, 1e-4);
  EXPECT_NEAR(xi1[2], -3.0769e-4, 1e-8);
}

TEST(Load, Ch3ForceAtTheThesisWeights) {
  // phi1 = 400 and phi2 = 1e5 * 0.5e-3 + 1e5 * 7.5e-3 / 2 = 425 beyond 8 mm
  LoadModel m;
  m.basis = LoadBasis::thesis_ch3();
  m.theta = {4.0, 5.0, 0, 0};
  EXPECT_NEAR(m.force(0.010), 4 * 400.0 + 5 * 425.0, 1e-9);
  EXPECT_EQ(m.force(0.0), 0.0);
  EXPECT_EQ(m.force(-1e-3), 0.0);
}

TEST(Load, BasisFunctionsNonDecreasingWhereTheThesisDrawsThem) {
  const LoadBasis a = LoadBasis::thesis_ch3();
  const LoadBasis b = LoadBasis::appendix_a();
  double pa[2], pb[3], qa[2] = {0, 0}, qb[3] = {0, 0, 0};
  for (double y = 0.0; y <= 0.025; y += 1e-5) {
    a.evaluate(y, pa);
    b.evaluate(y, pb);
    for (int i = 0; i < 2; ++i) ASSERT_GE(pa[i], qa[i] - 1e-12);
    for (int i = 0; i < 2; ++i) ASSERT_GE(pb[i], qb[i] - 1e-15);  // phi_3 is a bump, not monotone
    std::copy(pa, pa + 2, qa);
    std::copy(pb, pb + 3, qb);
  }
}

TEST(Load, SlopeMatchesFiniteDifferenceAwayFromKnots) {
  std::vector<LoadModel> models(3);
  models[0].basis = LoadBasis::thesis_ch3();
  models[0].theta = {4, 5, 0, 0};
  models[1].basis = LoadBasis::appendix_a();
  models[1].theta = {9.385e5, -0.5817e5, 0.3909e5, 0};
  models[2].basis = LoadBasis::exponential({4000, 500, 20000});
  models[2].theta = {1, 0, 0, 0};
  std::mt19937 g(11);
  std::uniform_real_distribution<double> uy(0.0, 0.025);
  for (const auto& m : models) {
    std::vector<double> knots(m.basis.knots().begin(), m.basis.knots().end());
    if (m.basis.kind() == LoadBasisKind::AppendixA) knots.push_back(2 * knots[3] - knots[1]);
    for (int i = 0; i < 500; ++i) {
      const double y = uy(g);
      bool near = false;
      for (double k : knots) near = near || std::abs(y - k) < 1e-5;
      if (near) continue;
      const double h = 1e-7;
      const double fd = (m.force(y + h) - m.force(y - h)) / (2 * h);
      const double an = m.force_slope(y);
      EXPECT_NEAR(an, fd, 1e-5 * std::max(1.0, std::abs(an)) + 1e-3) << m.basis.name() << " y=" << y;
    }
  }
}

TEST(Load, ExponentialLoadIsEquation4_2) {
  const LoadBasis b = LoadBasis::exponential({4000, 500, 20000});
  for (double y = 0.0; y < 0.025; y += 1e-3) {
    double f, d;
    b.evaluate(y, &f);
    b.evaluate_slope(y, &d);
    EXPECT_NEAR(f, 4000 * (1 - std::exp(-500 * y)) - 20000 * y, 1e-9);
    EXPECT_NEAR(d, 4000 * 500 * std::exp(-500 * y) - 20000, 1e-9);
  }
}

TEST(Load, BadKnotsAreRejected) {
  const std::array<double, 3> bad{0.0, 8e-3, 0.5e-3};
  EXPECT_FALSE(LoadBasis::thesis_ch3(bad).has_value());
  EXPECT_STREQ(LoadBasis::knots_problem(LoadBasisKind::ThesisCh3, bad), "knots must increase strictly");
  const std::array<double, 3> three{0.0, 2e-3, 8e-3};
  EXPECT_FALSE(LoadBasis::appendix_a(three).has_value());
  EXPECT_STREQ(LoadBasis::knots_problem(LoadBasisKind::AppendixA, three), "appendix-a needs 4 knots");
  const std::array<double, 3> nan{0.0, std::nan(""), 8e-3};
  EXPECT_STREQ(LoadBasis::knots_problem(LoadBasisKind::ThesisCh3, nan), "knots must be finite");
  EXPECT_EQ(LoadBasis::knots_problem(LoadBasisKind::ThesisCh3, LoadBasis::default_knots(LoadBasisKind::ThesisCh3)), nullptr);
}
