// SPDX-License-Identifier: Apache-2.0
// Convergence orders on a smooth stretch: Euler 1, RK4 4, against DOPRI5 at tight tolerance;
// our DOPRI5 against Boost.Odeint's.
#include <gtest/gtest.h>

#include <array>
#include <boost/numeric/odeint.hpp>

#include "epclutch/plant/integrators.hpp"
#include "epclutch/plant/presets.hpp"

using namespace epclutch::plant;

namespace {
// Smooth stretch: sliding forward (v > 0, z = 1 so |v| z is smooth), inside (t2, t3) of the
// Ch. 3 basis, supply half open, both pressure ratios far from 1.
struct Stretch {
  PlantParams p = *plant_preset("thesis-ch6");
  PlantState x0{4e-3, 0.05, 3.8e5, 1.02e5, 1.0};  // p_B > P_0: away from r = 1 where omega has infinite slope
  double os = 0.5, oe = 0.0, T = 10e-3;
};

double weighted_error(const PlantParams& p, const PlantState& a, const PlantState& b) {
  return std::max({std::abs(a.y - b.y) / p.stroke, std::abs(a.v - b.v), std::abs(a.p_a - b.p_a) / p.flow.supply_pressure,
                   std::abs(a.p_b - b.p_b) / p.flow.supply_pressure, std::abs(a.z - b.z)});
}

PlantState reference(const Stretch& s) {
  PlantState x = s.x0;
  double h = 0.0;
  EXPECT_TRUE(dopri5_integrate(s.p, x, s.os, s.oe, s.T, h, {1e-13, 1e-13, 1000000}));
  return x;
}

template <class Step>
double error_with(const Stretch& s, int n, Step step) {
  PlantState x = s.x0;
  const double h = s.T / n;
  for (int i = 0; i < n; ++i) x = step(s.p, x, s.os, s.oe, h);
  return weighted_error(s.p, x, reference(s));
}
}  // namespace

TEST(Integrators, StretchStaysSmooth) {
  Stretch s;
  PlantState x = s.x0;
  for (int i = 0; i < 1000; ++i) {
    x = rk4_step(s.p, x, s.os, s.oe, s.T / 1000);
    ASSERT_GT(x.v, 0.0);
    ASSERT_GT(x.y, 0.5e-3);
    ASSERT_LT(x.y, 8e-3);
    ASSERT_GT(x.p_b, 1.001 * s.p.chamber.ambient_pressure);
    ASSERT_LT(x.p_a, 0.9 * s.p.flow.supply_pressure);
  }
}

// Observed order log2(e(h) / e(h/2)) for each halving from n0 steps over the stretch.
template <class Step>
void expect_order(Step step, int n0, int halvings, double order, double tolerance) {
  Stretch s;
  double prev = error_with(s, n0, step);
  for (int n = 2 * n0, i = 0; i < halvings; n *= 2, ++i) {
    const double e = error_with(s, n, step);
    EXPECT_NEAR(std::log2(prev / e), order, tolerance) << "n=" << n << " e=" << e;
    prev = e;
  }
}

TEST(Integrators, EulerConvergesAtOrderOne) {
  expect_order([](const PlantParams& p, const PlantState& x, double os, double oe, double h) { return euler_step(p, x, os, oe, h); },
               40, 3, 1.0, 0.15);
}

TEST(Integrators, Rk4ConvergesAtOrderFour) {
  expect_order([](const PlantParams& p, const PlantState& x, double os, double oe, double h) { return rk4_step(p, x, os, oe, h); },
               20, 3, 4.0, 0.3);
}

TEST(Integrators, OurDopri5AgreesWithBoostOdeint) {
  Stretch s;
  const PlantState ours = reference(s);
  using State = std::array<double, 5>;
  auto rhs = [&](const State& x, State& dx, double) {
    const PlantState ps{x[0], x[1], x[2], x[3], x[4]};
    const auto d = plant_derivative(s.p, ps, s.os, s.oe);
    dx = {d.y, d.v, d.p_a, d.p_b, d.z};
  };
  State x{s.x0.y, s.x0.v, s.x0.p_a, s.x0.p_b, s.x0.z};
  namespace odeint = boost::numeric::odeint;
  odeint::integrate_adaptive(odeint::make_controlled(1e-12, 1e-12, odeint::runge_kutta_dopri5<State>()), rhs, x, 0.0, s.T, 1e-5);
  const PlantState theirs{x[0], x[1], x[2], x[3], x[4]};
  EXPECT_LT(weighted_error(s.p, ours, theirs), 1e-9);
}
