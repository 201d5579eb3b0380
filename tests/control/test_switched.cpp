// SPDX-License-Identifier: Apache-2.0
// Chapter 4 controllers against their own theory: the equilibrium (4.5), the derivatives behind
// (4.15c), (4.17) and (4.35), V2 never increasing under the global law, V1 decreasing inside the
// epsilon-region under the local law, the dual-mode choice (4.41), the deadband.
#include <gtest/gtest.h>

#include <random>

#include "epclutch/control/analysis.hpp"
#include "epclutch/control/presets.hpp"

using namespace epclutch;
using namespace epclutch::control;

namespace {
SwitchedControllerParams preset(const char* name) {
  auto p = *controller_preset(name);
  p.deadband = 0.0;
  return p;
}

//! A controller's decision on an estimate at a reference (the rest of the input at its defaults).
template <class C>
ControlDecision decide(const C& c, const StateEstimate& e, double ref) {
  ControlInput in;
  in.estimate = e;
  in.reference = ref;
  return c.decide(in);
}

ControlModelParams spline_model() {
  ControlModelParams m;
  m.load.basis = physics::LoadBasis::thesis_ch3();
  m.load.theta = {3.0, 6.0, 0.0, 0.0};
  return m;
}

StateEstimate estimate(const ControlState& x) {
  StateEstimate e;
  e.y = x.x1;
  e.v = x.x2;
  e.x3 = x.x3;
  return e;
}

// One RK4 step of the control-design model (4.4) with u held.
ControlState rk4(const ControlModelParams& m, const ControlState& x, double u, double dt) {
  const LoadView l = LoadView::of(m);
  auto f = [&](const ControlState& s) { return control_model_derivative(m, l, s, u); };
  auto add = [](const ControlState& a, const ControlState& b, double h) {
    return ControlState{a.x1 + h * b.x1, a.x2 + h * b.x2, a.x3 + h * b.x3};
  };
  const auto k1 = f(x), k2 = f(add(x, k1, dt / 2)), k3 = f(add(x, k2, dt / 2)), k4 = f(add(x, k3, dt));
  return {x.x1 + dt / 6 * (k1.x1 + 2 * k2.x1 + 2 * k3.x1 + k4.x1), x.x2 + dt / 6 * (k1.x2 + 2 * k2.x2 + 2 * k3.x2 + k4.x2),
          x.x3 + dt / 6 * (k1.x3 + 2 * k2.x3 + 2 * k3.x3 + k4.x3)};
}
}  // namespace

TEST(ControlModel, X3StarIsTheEquilibriumOfTheModel) {
  for (const ControlModelParams& m : {preset("pre-prototype").model, spline_model()}) {
    const LoadView l = LoadView::of(m);
    for (double x1s = 0.0; x1s <= 0.025; x1s += 0.0025) {
      const ControlState x{x1s, 0.0, x3_star(m, l, x1s)};
      const auto d = control_model_derivative(m, l, x, 0.0);
      const double force = m.area * x.x3 / m.volume(x1s);  // the pressure force it balances
      EXPECT_LE(std::abs(d.x2 * m.mass), 1e-9 * force) << x1s;
      EXPECT_EQ(d.x1, 0.0);
      EXPECT_EQ(d.x3, 0.0);
    }
  }
}

TEST(LocalController, VirtualControlRateIsTheTimeDerivativeOfPhi2) {
  // (4.15c): dphi_2/dt along (4.4), checked against a central difference in time
  const auto p = preset("pre-prototype");
  for (const ControlModelParams& m : {p.model, spline_model()}) {
    const LoadView l = LoadView::of(m);
    std::mt19937 g(1);
    std::uniform_real_distribution<double> ux(1e-3, 24e-3), uv(-0.1, 0.1), ud(-3.0, 3.0);
    for (int i = 0; i < 50; ++i) {
      const double x1s = ux(g);
      ControlState x{ux(g), uv(g), 0.0};
      x.x3 = x3_star(m, l, x.x1) + ud(g);
      const Xi xi = backstepping_coordinates(m, l, p.local, x.x1, x.x2, x.x3, x1s);
      const double h = 1e-7;
      auto phi2_at = [&](double t) {
        const auto d = control_model_derivative(m, l, x, 0.0);
        const ControlState y{x.x1 + t * d.x1, x.x2 + t * d.x2, x.x3 + t * d.x3};
        const Xi z = backstepping_coordinates(m, l, p.local, y.x1, y.x2, y.x3, x1s);
        return virtual_control_x3(m, l, p.local, y.x1, z.xi1, z.xi2);
      };
      const double fd = (phi2_at(h) - phi2_at(-h)) / (2 * h);
      const double an = virtual_control_rate(m, l, p.local, x.x1, xi);
      EXPECT_NEAR(an, fd, 1e-5 * std::abs(an) + 1e-3) << i;
    }
  }
}

TEST(LocalController, UnrestrictedBacksteppingInputGivesTheDesignedV1Derivative) {
  // with u = a(xi) / (R T0 Umax), (4.18): V1dot = -alpha1 k xi1^2 - beta1 D/M xi2^2 - lambda1 b xi3^2
  const auto p = preset("pre-prototype");
  const auto& m = p.model;
  const LoadView l = LoadView::of(m);
  std::mt19937 g(2);
  std::uniform_real_distribution<double> ux(1e-3, 24e-3), uv(-0.05, 0.05), ud(-1.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const double x1s = ux(g);
    ControlState x{ux(g), uv(g), 0.0};
    x.x3 = x3_star(m, l, x.x1) + ud(g);
    const Xi xi = backstepping_coordinates(m, l, p.local, x.x1, x.x2, x.x3, x1s);
    const double u = backstepping_flow(m, l, p.local, x.x1, xi) / m.rt0_umax();
    const double h = 1e-8;
    auto v1_at = [&](double t) {
      const auto d = control_model_derivative(m, l, x, u);
      const ControlState y{x.x1 + t * d.x1, x.x2 + t * d.x2, x.x3 + t * d.x3};
      return local_lyapunov(p.local, backstepping_coordinates(m, l, p.local, y.x1, y.x2, y.x3, x1s));
    };
    const double fd = (v1_at(h) - v1_at(-h)) / (2 * h);
    const auto& k = p.local;
    const double designed = -k.alpha1 * k.k * xi.xi1 * xi.xi1 - k.beta1 * m.viscous / m.mass * xi.xi2 * xi.xi2 -
                            k.lambda1 * k.b * xi.xi3 * xi.xi3;
    EXPECT_NEAR(fd, designed, 1e-5 * std::abs(designed) + 1e-9) << i;
  }
}

TEST(LocalController, SignOfTheSwitchingLaw) {
  // (4.19) corrected: too much air (xi3 > 0) exhausts, too little supplies
  EXPECT_EQ(local_input(Xi{0, 0, 1.0}), -1);
  EXPECT_EQ(local_input(Xi{0, 0, -1.0}), 1);
  EXPECT_EQ(local_input(Xi{0, 0, 0.0}), 0);
}

TEST(GlobalController, V2DerivativeIsEquation4_35) {
  const auto p = preset("pre-prototype");
  for (const ControlModelParams& m : {p.model, spline_model()}) {
    const LoadView l = LoadView::of(m);
    std::mt19937 g(3);
    std::uniform_real_distribution<double> ux(1e-3, 24e-3), uv(-0.1, 0.1), ud(-5.0, 5.0), uu(-1.0, 1.0);
    for (int i = 0; i < 50; ++i) {
      const double x1s = ux(g), u = uu(g);
      ControlState x{ux(g), uv(g), 0.0};
      x.x3 = x3_star(m, l, x1s) + ud(g);
      const double h = 1e-7;
      auto v2_at = [&](double t) {
        const auto d = control_model_derivative(m, l, x, u);
        return global_lyapunov(m, l, p.global, {x.x1 + t * d.x1, x.x2 + t * d.x2, x.x3 + t * d.x3}, x1s);
      };
      const double fd = (v2_at(h) - v2_at(-h)) / (2 * h);
      const double s = global_switching_function(m, l, p.global, x.x1, x.x3, x1s);
      const double expected = -p.global.alpha2 * m.viscous / m.mass * x.x2 * x.x2 + s * m.rt0_umax() * u;
      EXPECT_NEAR(fd, expected, 1e-5 * std::abs(expected) + 1e-6) << i;
    }
  }
}

// Property: along closed-loop trajectories of the controller's own model (no noise, no delay,
// the law evaluated every integration step dt), V2 never increases by more than the sampling
// allowance 2 lambda2 (R T0 Umax)^2 dt^2 per step (s can change sign within one held step at
// rate at most ~ lambda2 R T0 Umax).
TEST(GlobalController, V2NeverIncreasesAlongClosedLoopTrajectories) {
  for (const char* name : {"pre-prototype", "prototype"}) {
    const auto p = preset(name);
    const GlobalController ctrl(GlobalControllerParams::of(p));
    const auto& m = p.model;
    const LoadView l = LoadView::of(m);
    const double dt = 1e-5, allowance = 2 * p.global.lambda2 * m.rt0_umax() * m.rt0_umax() * dt * dt;
    std::mt19937 g(7);
    std::uniform_real_distribution<double> ux(0.5e-3, 24e-3), uv(-0.05, 0.05), ud(-20.0, 20.0);
    for (int trial = 0; trial < 12; ++trial) {
      const double x1s = ux(g);
      ControlState x{ux(g), uv(g), 0.0};
      x.x3 = x3_star(m, l, x.x1) + ud(g);
      double v2 = global_lyapunov(m, l, p.global, x, x1s);
      const double v2_start = v2;
      for (int k = 0; k < 50000; ++k) {  // 0.5 s
        const int u = decide(ctrl, estimate(x), x1s).u;
        x = rk4(m, x, u, dt);
        const double next = global_lyapunov(m, l, p.global, x, x1s);
        ASSERT_LE(next, v2 + allowance + 1e-12 * std::abs(v2)) << name << " trial " << trial << " step " << k;
        v2 = next;
      }
      EXPECT_LT(v2, v2_start) << "V2 decreases overall";
    }
  }
}

// Property: started inside {V1 <= epsilon} (epsilon from the analysis), the local law keeps V1
// non-increasing (same sampling allowance, with lambda1 and |dxi3/dt| <= 2 R T0 Umax) and the
// state inside the region.
TEST(LocalController, V1DecreasesInsideTheAttractionRegion) {
  for (const char* name : {"pre-prototype", "prototype"}) {
    const auto p = preset(name);
    const LocalController ctrl(LocalControllerParams::of(p));
    const auto& m = p.model;
    const LoadView l = LoadView::of(m);
    const double eps = attraction_level(p).epsilon;
    const double dt = 1e-6, allowance = 4 * p.local.lambda1 * m.rt0_umax() * m.rt0_umax() * dt * dt;
    std::mt19937 g(11);
    std::normal_distribution<double> n01;
    std::uniform_real_distribution<double> ux(1e-3, 24e-3), ur(0.2, 0.95);
    for (int trial = 0; trial < 12; ++trial) {
      const double x1s = ux(g);
      double d[3] = {n01(g), n01(g), n01(g)};
      const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double rho = ur(g) * std::sqrt(2 * eps);
      const Xi xi0{rho * d[0] / norm / std::sqrt(p.local.alpha1), rho * d[1] / norm / std::sqrt(p.local.beta1),
                   rho * d[2] / norm / std::sqrt(p.local.lambda1)};
      const double x1 = x1s + xi0.xi1;
      const double x2 = xi0.xi2 - p.local.k * xi0.xi1;
      ControlState x{x1, x2, xi0.xi3 + virtual_control_x3(m, l, p.local, x1, xi0.xi1, xi0.xi2)};
      double v1 = local_lyapunov(p.local, backstepping_coordinates(m, l, p.local, x.x1, x.x2, x.x3, x1s));
      ASSERT_LE(v1, eps);
      const double v1_start = v1;
      for (int k = 0; k < 20000; ++k) {  // 20 ms
        const int u = decide(ctrl, estimate(x), x1s).u;
        x = rk4(m, x, u, dt);
        const double next = local_lyapunov(p.local, backstepping_coordinates(m, l, p.local, x.x1, x.x2, x.x3, x1s));
        ASSERT_LE(next, v1 + allowance + 1e-12 * v1) << name << " trial " << trial << " step " << k;
        ASSERT_LE(next, eps * (1 + 1e-9) + allowance) << "the region is invariant";
        v1 = next;
      }
      // inside Omega_1, V1dot <= -sigma V1 with sigma = 2 min(k, D/M, b) (Proposition 4.2.2), up to the
      // sliding band |xi3| <= R T0 Umax dt of the sampled law
      const double sigma = 2 * std::min({p.local.k, m.viscous / m.mass, p.local.b});
      const double band = 0.5 * p.local.lambda1 * std::pow(2 * m.rt0_umax() * dt, 2);
      EXPECT_LE(v1, v1_start * std::exp(-sigma * 20000 * dt) + band) << name << " trial " << trial;
    }
  }
}

TEST(DualMode, PicksLocalExactlyWhereV1IsWithinEpsilon) {
  auto p = preset("pre-prototype");
  p.epsilon = 1e-2;  // large enough that both modes occur in the sample
  const DualModeController ctrl(DualModeControllerParams::of(p));
  const auto& m = p.model;
  const LoadView l = LoadView::of(m);
  std::mt19937 g(13);
  std::uniform_real_distribution<double> ux(1e-3, 24e-3), ue(-1e-3, 1e-3), uv(-0.01, 0.01), ud(-1.5, 1.5);
  int local = 0, global = 0;
  for (int i = 0; i < 5000; ++i) {
    const double x1s = ux(g);
    ControlState x{x1s + ue(g), uv(g), 0.0};
    x.x3 = x3_star(m, l, x.x1) + ud(g);
    const auto d = decide(ctrl, estimate(x), x1s);
    const Xi xi = backstepping_coordinates(m, l, p.local, x.x1, x.x2, x.x3, x1s);
    if (local_lyapunov(p.local, xi) <= p.epsilon) {
      ASSERT_EQ(d.mode, ControlMode::Local);
      ASSERT_EQ(d.u, local_input(xi));
      ++local;
    } else {
      ASSERT_EQ(d.mode, ControlMode::Global);
      ASSERT_EQ(d.u, global_input(global_switching_function(m, l, p.global, x.x1, x.x3, x1s)));
      ++global;
    }
  }
  EXPECT_GT(local, 100);
  EXPECT_GT(global, 100);
}

TEST(Deadband, ValvesClosedInsideTheSteadyStateRequirement) {
  auto p = *controller_preset("pre-prototype");
  const DualModeController ctrl(DualModeControllerParams::of(p));
  StateEstimate e;
  e.y = 5e-3 + 0.39e-3;
  e.x3 = 100.0;
  auto d = decide(ctrl, e, 5e-3);
  EXPECT_EQ(d.mode, ControlMode::Off);
  EXPECT_EQ(d.u, 0);
  EXPECT_EQ(d.duties, (ValveCommand{0, 0}));
  e.y = 5e-3 + 0.41e-3;
  EXPECT_NE(decide(ctrl, e, 5e-3).mode, ControlMode::Off);
}

TEST(Estimate, AdaptedLoadReplacesTheControllersOwn) {
  auto p = *controller_preset("pre-prototype");
  p.model = spline_model();
  StateEstimate e;
  e.has_load = true;
  e.theta = {5.0, 9.0, 0, 0};
  e.d = 4500;
  const LoadView l = LoadView::of(p.model, e);
  EXPECT_DOUBLE_EQ(l.force(0.01), 5 * 400.0 + 9 * 425.0);
  EXPECT_EQ(l.viscous, 4500.0);
  EXPECT_DOUBLE_EQ(LoadView::of(p.model).force(0.01), 3 * 400.0 + 6 * 425.0);
}
