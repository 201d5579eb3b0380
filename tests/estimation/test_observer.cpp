// SPDX-License-Identifier: Apache-2.0
// Chapter 5 observers against their propositions: Prop. 5.2.3 (convergence of v~, m~_B, and with
// PE of m~_A, z~), the Lyapunov functions (5.15), (5.18), (5.24) not increasing, the adaptation
// converging to the true theta and D from the thesis's two initial conditions, the
// differentiation-free form against the ydot form, frozen adaptation under noise at rest.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <tuple>

#include "epclutch/estimation/estimators.hpp"
#include "epclutch/physics/chamber.hpp"
#include "epclutch/physics/valve_flow.hpp"
#include "epclutch/plant/presets.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;
using namespace epclutch::estimation;

namespace {
// The plant run the observer watches: the observer-design model itself (thesis-ch5, D_z = 0),
// measured without noise every `period`, driven through the clutch sequence by the PD-PWM
// baseline (persistently exciting, and inside the stroke: the end stops are not part of (5.5)).
sim::SimulationResult plant_run(double duration, double period, double step = 1e-4, bool ideal_valves = false) {
  sim::SimulationConfig c;
  if (ideal_valves) c.valves = {0.0, 0.0, 0.0};
  c.plant = *plant::plant_preset("thesis-ch5");
  c.integrator.step = step;
  c.sensors.sample_period = period;
  c.sensors.position_noise_mean = 0.0;
  c.sensors.position_noise_std = 0.0;
  control::PdPwmParams pd;
  pd.sample_period = period;
  pd.duty_start = c.plant.flow.duty_start_supply;
  pd.duty_full = c.plant.flow.duty_full_supply;
  c.controller = pd;
  c.reference = sim::ReferenceProfile::clutch_sequence(static_cast<int>(std::ceil(duration / 2.5)));
  c.duration = duration;
  return sim::simulate(c);
}

// An observer design of any kind of Chapter 5, set field by field (Table 5.2 by default);
// `observer_params` makes the parameters of the kind it names, `with_observer` runs a body on
// the observer of that kind.
struct Settings {
  std::string kind;
  plant::PlantParams model{};
  double sample_period = 1e-3;
  double step = 1e-4;
  std::array<double, 4> theta0{};
  double d0 = 2500.0;
  struct {
    double l_y = 10.0, l_v = 2000.0, l_m = 1e-5, gamma = 0.1, gamma_boost = 30.0, gamma_d = 1e6;
    double freeze_threshold = estimation::FreezeRule{}.threshold, freeze_window = 10e-3;
  } gains;
  struct {
    double theta_min = 0.0, theta_max = 1e3, d_min = 0.0, d_max = 1e5, f_min = 1.0, f_max = 1e4;
  } bounds;
  estimation::NoiseRobustAdaptation robust{};
};
estimation::ObserverParams observer_params(const Settings& s) {
  auto p = *kind_by_name<estimation::ObserverParams>(s.kind);
  std::visit(
      [&](auto& q) {
        q.base.model = s.model;
        q.base.sample_period = s.sample_period;
        q.base.step = s.step;
        q.base.l_v = s.gains.l_v;
        q.base.l_m = s.gains.l_m;
        if constexpr (requires { q.theta0; }) {
          q.theta0 = s.theta0;
          q.d0 = s.d0;
        } else {
          q.theta = s.theta0;
          q.d = s.d0;
        }
        if constexpr (requires { q.l_y; }) q.l_y = s.gains.l_y;
        if constexpr (requires { q.freeze; }) {
          q.freeze.threshold = s.gains.freeze_threshold;
          q.freeze.window = s.gains.freeze_window;
        }
        const auto& b = s.bounds;
        if constexpr (requires { q.adaptation; }) {
          q.adaptation.gamma = s.gains.gamma;
          q.adaptation.gamma_boost = s.gains.gamma_boost;
          q.adaptation.gamma_d = s.gains.gamma_d;
          std::tie(q.adaptation.theta_min, q.adaptation.theta_max, q.adaptation.d_min, q.adaptation.d_max) =
              std::tie(b.theta_min, b.theta_max, b.d_min, b.d_max);
        }
        if constexpr (requires { q.gradient; }) {
          std::tie(q.gradient.theta_min, q.gradient.theta_max, q.gradient.d_min, q.gradient.d_max, q.gradient.f_min, q.gradient.f_max) =
              std::tie(b.theta_min, b.theta_max, b.d_min, b.d_max, b.f_min, b.f_max);
        }
        if constexpr (requires { q.robust; }) q.robust = s.robust;
      },
      p);
  return p;
}
Settings params(const char* kind, double period, double step = 1e-4) {
  Settings p;
  p.kind = kind;
  p.model = *plant::plant_preset("thesis-ch5");
  p.sample_period = period;
  p.step = step;
  p.theta0 = p.model.load.theta;
  p.d0 = p.model.friction.viscous;
  return p;
}

template <class Body>
void with_observer(const Settings& s, Body&& body) {
  std::visit([&](const auto& q) {
    using P = std::decay_t<decltype(q)>;
    if constexpr (!std::is_base_of_v<estimation::KalmanParams, P>) {  // the Luenberger-type observers of Chapter 5
      KindOf<P> obs(q);
      body(obs);
    }
  }, observer_params(s));
}
template <class P>
KindOf<P> make(const Settings& s) {
  return KindOf<P>(std::get<P>(observer_params(s)));
}

struct Truth {
  double y, v, m_a, m_b, z;
};
Truth truth(const plant::PlantParams& m, const sim::Trace& t, std::size_t k) {
  const double y = (*t.column("y_m"))[k];
  return {y, (*t.column("v_m_s"))[k],
          physics::mass_from_pressure(m.chamber, (*t.column("p_a_pa"))[k], physics::volume_a(m.chamber, y)),
          physics::mass_from_pressure(m.chamber, (*t.column("p_b_pa"))[k], physics::volume_b(m.chamber, y)), (*t.column("z"))[k]};
}
ValveCommand command(const sim::Trace& t, std::size_t k) { return {(*t.column("u_supply"))[k], (*t.column("u_exhaust"))[k]}; }

// The observer state with initial errors relative to the true state at rest.
template <class State>
State perturbed(const Settings& p, double dv, double rel_ma, double rel_mb, double z) {
  State x;
  const auto& c = p.model.chamber;
  x.v_hat = dv;
  x.z_hat = z;
  x.m_a = (1 + rel_ma) * physics::mass_from_pressure(c, c.ambient_pressure, c.volume_a0);
  x.m_b = (1 + rel_mb) * physics::mass_from_pressure(c, c.ambient_pressure, c.volume_b0);
  if constexpr (requires { x.theta; }) {
    x.theta = p.theta0;
    x.d = p.d0;
  }
  if constexpr (requires { x.f; }) x.f = p.model.friction.coulomb;
  return x;
}
}  // namespace

TEST(Observer, Proposition523ReducedOrderErrorsConverge) {
  const double period = 1e-4;
  const auto run = plant_run(3.0, period);
  ASSERT_EQ(run.status, Status::Ok);
  const auto p = params("reduced-order", period);
  auto obs = make<ReducedOrderObserverParams>(p);
  obs.reset(perturbed<ReducedOrderObserver::State>(p, 0.05, 0.3, 0.1, 0.5));
  const auto& tr = run.trace;
  double ev = 0, ema = 0, emb = 0, ez = 0;
  for (std::size_t k = 0; k < tr.rows(); ++k) {
    Measurement m;
    m.y = (*tr.column("y_meas_m"))[k];
    ASSERT_EQ(obs.update(m, command(tr, k)), Status::Ok);
    if (k + 1 < tr.rows() && (*tr.column("t_s"))[k + 1] > 2.5) {  // the last half second
      const Truth x = truth(p.model, tr, k + 1);
      const auto& s = obs.state();
      ev = std::max(ev, std::abs(s.v_hat - x.v));
      ema = std::max(ema, std::abs(s.m_a - x.m_a) / x.m_a);
      emb = std::max(emb, std::abs(s.m_b - x.m_b) / x.m_b);
      ez = std::max(ez, std::abs(s.z_hat - x.z));
    }
  }
  // from 0.05 m/s, 30 %, 10 % and 0.5 initial errors
  EXPECT_LT(ev, 2e-3);
  EXPECT_LT(emb, 1e-4);
  EXPECT_LT(ema, 5e-3) << "with a persistently exciting input also m~_A";
  EXPECT_LT(ez, 0.05) << "and z~";
}

TEST(Observer, WithoutExcitationTheMassErrorStays) {
  // Remark 5.2.4: at rest with closed valves (a(t) = 0), m~_A does not converge
  // with the deflection error balancing the mass error (5.11), v~ stays zero
  const auto p = params("reduced-order", 1e-3);
  auto obs = make<ReducedOrderObserverParams>(p);
  const auto& c = p.model.chamber;
  const double dm = 1e-5;  // kg, about 6 % of the air in A
  auto x0 = perturbed<ReducedOrderObserver::State>(p, 0.0, 0.0, 0.0, 0.0);
  x0.m_a += dm;
  x0.z_hat = c.area_a * c.gas_constant * c.temperature / (c.volume_a0 * p.model.friction.coulomb) * dm;
  ASSERT_LT(x0.z_hat, 1.0);
  obs.reset(x0);
  const double before = obs.state().m_a;
  Measurement m;
  for (int k = 0; k < 2000; ++k) ASSERT_EQ(obs.update(m, {}), Status::Ok);
  EXPECT_NEAR(obs.state().m_a, before, 1e-6 * before);
  EXPECT_NEAR(obs.state().v_hat, 0.0, 1e-9);
}

namespace {
// (5.10) U, with b0 the smallest -dw_r/dm_B over the pressures visited and V_Bmin = V_B(stroke).
struct LyapunovWeights {
  double m, z, ma, mb, gamma_inv, gamma_d_inv, alpha;
};
LyapunovWeights weights(const Settings& p, double alpha) {
  const auto& c = p.model.chamber;
  const double rt = c.gas_constant * c.temperature;
  const double vbmin = physics::volume_b(c, p.model.stroke);
  // b(t) = -(dw_r/dp_B) R T0 / V_B; over p_B in [0.9, 1.1] P0 its minimum is at the ends
  double b0 = 1e300;
  for (double pb : {0.9 * c.ambient_pressure, 1.1 * c.ambient_pressure}) {
    const double h = 1.0;
    const double dw = (physics::restriction_flow(p.model.flow, c.ambient_pressure, pb + h) -
                       physics::restriction_flow(p.model.flow, c.ambient_pressure, pb - h)) / (2 * h);
    b0 = std::min(b0, -dw * rt / physics::volume_b(c, 0.0));
  }
  const double ab = c.area_b * rt / vbmin;
  return {p.model.mass, p.model.friction.coulomb * p.model.friction.coulomb / p.model.friction.stiffness,
          c.area_a * rt / p.gains.l_m, ab * ab / (p.model.friction.viscous * b0), 1.0 / p.gains.gamma, 1.0 / p.gains.gamma_d,
          alpha};
}
// U (5.10) of the reduced-order observer, V (5.15) with the adapted theta and D, W (5.24) with y_hat.
template <class State>
double lyapunov(const LyapunovWeights& w, const State& s, const Truth& x, const plant::PlantParams& m) {
  double v = 0.5 * w.m * std::pow(s.v_hat - x.v, 2) + 0.5 * w.z * std::pow(s.z_hat - x.z, 2) +
             0.5 * w.ma * std::pow(s.m_a - x.m_a, 2) + 0.5 * w.mb * std::pow(s.m_b - x.m_b, 2);
  if constexpr (requires { s.theta; }) {
    for (int i = 0; i < m.load.basis.size(); ++i) v += 0.5 * w.gamma_inv * std::pow(s.theta[static_cast<std::size_t>(i)] - m.load.theta[static_cast<std::size_t>(i)], 2);
    v += 0.5 * w.gamma_d_inv * std::pow(s.d - m.friction.viscous, 2);
  }
  if constexpr (requires { s.y_hat; }) v += 0.5 * w.alpha * std::pow(s.y_hat - x.y, 2);
  return v;
}
}  // namespace

// Propositions 5.2.3 / 5.3.3 / 5.3.5 / 5.4.1: U (5.10), V (5.15), Z (5.18), W (5.24) along
// noise-free trajectories from random initial errors. The propositions are about the
// continuous-time observers with ydot: the test runs their Euler discretisation with the exact
// inputs (ydot = v of the plant, the valve openings the plant sees, ideal valves), every plant
// step. (The differentiation-free form with a held measurement lags ydot by one step, which
// adds a velocity bias of order l_v h dv/dt / (D + l_v) that the continuous proofs do not cover.)
// Tolerance per step: Euler's growth of a quadratic form, 2 (h L)^2 relative (below). Adaptation runs
// always (the freeze of 5.3.3 is not part of the proofs), Gamma is constant (no boost), and for
// the full-order observer l_y satisfies the condition of Proposition 5.4.1 (Table 5.2's l_y = 10
// does not: with K ~ 1.6e6 1/m (phi_1' at y = 0) and theta_max ~ 14 it needs l_y > 2 K theta_max /
// l_v ~ 2.2e4), with a step small enough for it. Besides the per-step allowance, a floor of 1e-8
// of the initial value (where the error has converged to the discretisation level); and the
// function must decrease overall.
TEST(Observer, LyapunovFunctionsDoNotIncrease) {
  struct Case {
    std::string kind;
    double step, l_y, alpha;
  };
  const Case cases[] = {{"reduced-order", 1e-4, 10, 0},
                        {"adaptive-reduced-order", 1e-4, 10, 0},
                        {"full-order", 2e-6, 3e4, 1.6e6 * 14}};
  std::mt19937 g(17);
  std::uniform_real_distribution<double> uv(-0.05, 0.05), um(-0.2, 0.2), uz(-0.5, 0.5), ut(-2.0, 2.0), ud(-1000, 1000);
  for (const Case& cs : cases) {
    const bool full = cs.kind == "full-order";
    const double period = cs.step, duration = full ? 0.3 : 2.0;
    const auto run = plant_run(duration, period, cs.step, true);
    ASSERT_EQ(run.status, Status::Ok);
    const auto& tr = run.trace;
    for (int trial = 0; trial < 3; ++trial) {
      auto p = params(cs.kind.c_str(), period, cs.step);
      p.gains.l_y = cs.l_y;
      p.gains.gamma_boost = 1.0;
      p.gains.freeze_threshold = 0.0;
      p.gains.freeze_window = period;
      p.bounds = {-1e9, 1e9, -1e9, 1e9, 1.0, 1e9};
      const bool adaptive = cs.kind != "reduced-order";
      p.theta0 = {4 + (adaptive ? ut(g) : 0), 5 + (adaptive ? ut(g) : 0), 0, 0};
      p.d0 = 2500 + (adaptive ? ud(g) : 0);
      // the random draws in a fixed order, whatever the kind
      const double dv = uv(g), dma = um(g), dmb = um(g) / 4, dz = uz(g);
      with_observer(p, [&](auto& obs) {
      using State = std::decay_t<decltype(obs.state())>;
      auto x0 = perturbed<State>(p, dv, dma, dmb, dz);
      if constexpr (requires { x0.y_hat; }) x0.y_hat = 0.0;
      obs.reset(x0);
      const auto w = weights(p, cs.alpha);
      // Euler's x + h A x grows a quadratic form by at most h^2 |A x|^2 when its derivative is zero:
      // per step a relative allowance 2 (h L)^2, with L the fastest rate of the error dynamics
      // (the z~-v~ and m~_A-v~ couplings, the v~ damping, the z~ decay at 0.3 m/s, l_y)
      const auto& mc = p.model.chamber;
      const double rt = mc.gas_constant * mc.temperature;
      const double kz = p.model.friction.stiffness, fc = p.model.friction.coulomb;
      const double l2 = std::max({kz / p.model.mass, mc.area_a * rt * p.gains.l_m / (p.model.mass * mc.volume_a0 * mc.volume_a0),
                                  std::pow((p.model.friction.viscous + p.gains.l_v) / p.model.mass, 2), std::pow(kz / fc * 0.3, 2),
                                  full ? p.gains.l_y * p.gains.l_y : 0.0});
      const double allowance = 2 * cs.step * cs.step * l2;
      double prev = lyapunov(w, obs.state(), truth(p.model, tr, 0), p.model);
      const double start = prev;
      const auto& f = p.model.flow;
      for (std::size_t k = 0; k + 1 < tr.rows(); ++k) {
        const Truth now = truth(p.model, tr, k);
        const ValveCommand u = command(tr, k);
        obs.euler_step(now.y, now.v * cs.step, physics::mean_valve_opening(u.supply, f.duty_start_supply, f.duty_full_supply),
                       physics::mean_valve_opening(u.exhaust, f.duty_start_exhaust, f.duty_full_exhaust), adaptive);
        const double v = lyapunov(w, obs.state(), truth(p.model, tr, k + 1), p.model);
        ASSERT_LE(v, prev * (1 + allowance) + 1e-8 * start) << "kind " << cs.kind << " trial " << trial << " step " << k;
        prev = v;
      }
      EXPECT_LT(prev, 0.99 * start) << "kind " << cs.kind << " trial " << trial;
      });
    }
  }
}

// 5.3.3: from theta0 = [10, 10], D0 = 50 and from [1, 1], 5000 the estimates converge to the
// true theta = [4, 5], D = 2500 on a persistently exciting, noise-free run. Measured every Euler
// step (0.1 ms): with the 1 ms sample-and-hold of 6.1.1 the measurement increment lags the
// observer's velocity integral by one sample, which biases D_hat (docs/thesis-comparison.md).
// The clutch sequence rests mostly at 0 and 20 mm, where phi_1 and phi_2 are both constant, so it
// excites their weighted sum (the load beyond 8 mm) much better than their split: the sum
// converges within tens of seconds, the split with a time constant of the order of 1000 s at
// Table 5.2's Gamma. Tolerances after 200 s: f_l at 8 and 15 mm within 1 %, D within 5 %; from
// [10, 10] also each theta_i within 5 %; from [1, 1] the split error |theta_hat - theta| must
// shrink between 100 s and 200 s (converging, not yet converged).
TEST(Observer, AdaptationConvergesFromBothInitialConditions) {
  const double period = 1e-4;
  const auto run = plant_run(200.0, period);
  ASSERT_EQ(run.status, Status::Ok);
  const auto& tr = run.trace;
  struct Init {
    std::array<double, 4> theta;
    double d;
  };
  for (const char* kind : {"adaptive-reduced-order", "full-order"}) {
    for (const Init& in : {Init{{10, 10, 0, 0}, 50}, Init{{1, 1, 0, 0}, 5000}}) {
      auto p = params(kind, period);
      p.theta0 = in.theta;
      p.d0 = in.d;
      with_observer(p, [&](auto& obs) {
      if constexpr (requires { obs.state().theta; }) {
      double split_100 = 0.0;
      for (std::size_t k = 0; k < tr.rows(); ++k) {
        Measurement m;
        m.y = (*tr.column("y_meas_m"))[k];
        ASSERT_EQ(obs.update(m, command(tr, k)), Status::Ok);
        if (k == tr.rows() / 2) split_100 = std::hypot(obs.state().theta[0] - 4.0, obs.state().theta[1] - 5.0);
      }
      const auto& s = obs.state();
      SCOPED_TRACE(::testing::Message() << "kind " << kind << " from theta " << in.theta[0] << " D " << in.d);
      for (double y : {8e-3, 15e-3}) {
        const double truth_f = p.model.load.force(y), est = p.model.load.force_with(y, s.theta.data());
        EXPECT_NEAR(est, truth_f, 0.01 * truth_f) << "f_l at " << y;
      }
      EXPECT_NEAR(s.d, 2500.0, 0.05 * 2500.0);
      if (in.theta[0] == 10) {
        EXPECT_NEAR(s.theta[0], 4.0, 0.05 * 4.0);
        EXPECT_NEAR(s.theta[1], 5.0, 0.05 * 5.0);
      } else {
        EXPECT_LT(std::hypot(s.theta[0] - 4.0, s.theta[1] - 5.0), split_100);
      }
      }
      });
    }
  }
}

TEST(Observer, DifferentiationFreeFormEqualsTheYdotForm) {
  // On a smooth input the increment y_k - y_{k-1} and ydot h differ by O(h^2) per step: the two
  // forms agree to O(h), and the gap shrinks with h.
  auto gap = [](double h) {
    auto p = params("adaptive-reduced-order", h, h);
    p.theta0 = {6, 7, 0, 0};
    auto a = make<AdaptiveReducedOrderObserverParams>(p), b = make<AdaptiveReducedOrderObserverParams>(p);
    const double w = 2 * 3.14159265358979 * 2.0, amp = 3e-3, base = 5e-3;
    double worst = 0;
    for (int k = 0; k < static_cast<int>(0.5 / h); ++k) {
      const double t = k * h;
      const double y0 = base + amp * std::sin(w * t), y1 = base + amp * std::sin(w * (t + h));
      const double ydot = amp * w * std::cos(w * t);
      a.euler_step(y0, y1 - y0, 0.3, 0.0, true);
      b.euler_step(y0, ydot * h, 0.3, 0.0, true);
      worst = std::max(worst, std::abs(a.state().v_hat - b.state().v_hat));
    }
    return worst;
  };
  const double g1 = gap(1e-4), g2 = gap(5e-5);
  EXPECT_LT(g1, 1e-3);
  EXPECT_LT(g2, 0.6 * g1);
}

TEST(Observer, FrozenAdaptationDoesNotDriftAtRestUnderNoise) {
  auto p = params("full-order", 1e-3);
  p.theta0 = {4, 5, 0, 0};
  auto obs = make<FullOrderObserverParams>(p);
  std::mt19937 g(23);
  std::normal_distribution<double> noise(-0.0183e-3, 0.0986e-3);
  for (int k = 0; k < 600000; ++k) {  // 10 minutes at rest
    Measurement m;
    m.y = noise(g);
    ASSERT_EQ(obs.update(m, {}), Status::Ok);
  }
  EXPECT_NEAR(obs.state().theta[0], 4.0, 0.05);
  EXPECT_NEAR(obs.state().theta[1], 5.0, 0.05);
  EXPECT_NEAR(obs.state().d, 2500.0, 100.0);
}

TEST(Observer, RejectsNaNAndOutOfRangeMeasurements) {
  auto p = params("full-order", 1e-3);
  auto obs = make<FullOrderObserverParams>(p);
  Measurement m;
  m.y = 1e-3;
  ASSERT_EQ(obs.update(m, {}), Status::Ok);
  m.y = std::nan("");
  ASSERT_EQ(obs.update(m, {}), Status::Ok);
  m.y = 0.05;  // 25 mm beyond the stroke
  ASSERT_EQ(obs.update(m, {}), Status::Ok);
  EXPECT_EQ(obs.rejected(), 2);
  EXPECT_TRUE(std::isfinite(obs.state().v_hat));
  EXPECT_EQ(obs.state().y_meas, 1e-3);
}

TEST(Observer, EstimatesStayPhysical) {
  // a wild start: the clamps keep |z| <= 1 and the masses positive
  auto p = params("full-order", 1e-3);
  auto obs = make<FullOrderObserverParams>(p);
  auto x = perturbed<FullOrderObserver::State>(p, 0.5, -0.9, -0.9, 1.0);
  obs.reset(x);
  Measurement m;
  for (int k = 0; k < 3000; ++k) {
    m.y = 5e-3 * (k % 200 < 100);
    ASSERT_EQ(obs.update(m, ValveCommand::from_switched(k % 50 < 25 ? 1 : -1)), Status::Ok);
    ASSERT_LE(std::abs(obs.state().z_hat), 1.0);
    ASSERT_GT(obs.state().m_a, 0.0);
    ASSERT_GT(obs.state().m_b, 0.0);
  }
}

// Numerical guards (issue: reliability): an estimate outside the physical bounds stops the run.
TEST(Observer, PressureEstimateAboveTheBoundIsReported) {
  FullOrderObserverParams p;
  p.base.model = *plant::plant_preset("thesis-ch6");
  FullOrderObserver o(p);
  Measurement m;
  m.y = 5e-3;
  ASSERT_EQ(o.update(m, {0.0, 0.0}), Status::Ok);
  auto x = o.state();
  x.m_a *= 50.0;  // about 50 bar in chamber A
  o.reset(x);
  EXPECT_EQ(o.update(m, {0.0, 0.0}), Status::PressureOutOfRange);
}

namespace {
sim::SimulationResult noisy_truck_log(double duration) {
  sim::SimulationConfig c;
  c.plant = *plant::plant_preset("thesis-ch5");
  control::PdPwmParams pd;
  pd.duty_start = c.plant.flow.duty_start_supply;
  pd.duty_full = c.plant.flow.duty_full_supply;
  c.controller = pd;
  c.reference = sim::ReferenceProfile::clutch_sequence(static_cast<int>(std::ceil(duration / 2.5)));
  c.duration = duration;
  return sim::simulate(c);  // the white position noise of 2.2.4 by default
}
template <class O>
double mean_pressure_error(O& obs, const sim::Trace& tr, double t0) {
  double sum = 0;
  long n = 0;
  for (std::size_t k = 0; k + 1 < tr.rows(); ++k) {
    Measurement m;
    m.y = (*tr.column("y_meas_m"))[k];
    EXPECT_EQ(obs.update(m, command(tr, k)), Status::Ok);
    if ((*tr.column("t_s"))[k + 1] >= t0) {
      sum += std::abs(obs.estimate().p_a - (*tr.column("p_a_pa"))[k + 1]);
      ++n;
    }
  }
  return sum / static_cast<double>(n);
}
}  // namespace

// 7.2: with y_hat dot in place of the differentiated measurement, the full-order observer keeps
// its accuracy under the white production noise, where the thesis's law loses it (one algorithm
// against the other on the same log, from theta0 = [10, 10], D0 = 50): the pressure error at most
// a third of the thesis law's, and D_hat near the truth instead of drifting upwards.
TEST(Observer, FilteredFullOrderSurvivesWhiteNoise) {
  const auto run = noisy_truck_log(60.0);
  ASSERT_EQ(run.status, Status::Ok);
  auto p = params("full-order", 1e-3);
  p.theta0 = {10, 10, 0, 0};
  p.d0 = 50;
  auto thesis = make<FullOrderObserverParams>(p);
  p.kind = "full-order-filtered";
  auto filtered = make<FilteredFullOrderObserverParams>(p);
  const double e_thesis = mean_pressure_error(thesis, run.trace, 50.0);
  const double e_filtered = mean_pressure_error(filtered, run.trace, 50.0);
  EXPECT_LT(e_filtered, e_thesis / 3) << "thesis " << e_thesis << " Pa";
  EXPECT_LT(e_filtered, 5e3);
  EXPECT_NEAR(filtered.state().d, 2500.0, 0.3 * 2500.0);
  EXPECT_GT(thesis.state().d, 1.3 * 2500.0) << "the thesis law's D_hat drifts with white noise (docs)";
}

// The dead zone holds the adaptation while the position error is noise alone, and the freeze rule
// holds it at rest: 10 minutes at rest under the production noise move nothing.
TEST(Observer, FilteredFullOrderDoesNotDriftAtRest) {
  auto p = params("full-order-filtered", 1e-3);
  p.theta0 = {4, 5, 0, 0};
  p.robust.leakage = 0.0;
  auto obs = make<FilteredFullOrderObserverParams>(p);
  std::mt19937 g(29);
  std::normal_distribution<double> noise(-0.0183e-3, 0.0986e-3);
  double worst = 0;
  for (int k = 0; k < 600000; ++k) {
    Measurement m;
    m.y = noise(g);
    ASSERT_EQ(obs.update(m, {}), Status::Ok);
    worst = std::max(worst, std::abs(obs.estimate().p_a - 1e5));
  }
  EXPECT_NEAR(obs.state().theta[0], 4.0, 0.05);
  EXPECT_NEAR(obs.state().theta[1], 5.0, 0.05);
  EXPECT_NEAR(obs.state().d, 2500.0, 100.0);
  EXPECT_LT(worst, 5e3);
}

// The leakage pulls theta_hat and D_hat back to the prior at the rate it names, and only there.
TEST(Observer, FilteredFullOrderLeakageDecaysToThePrior) {
  auto p = params("full-order-filtered", 1e-3);
  p.theta0 = {4, 5, 0, 0};
  p.robust.leakage = 2.0;  // 1/s
  auto obs = make<FilteredFullOrderObserverParams>(p);
  auto x = obs.state();
  x.theta = {6, 5, 0, 0};
  obs.reset(x);
  Measurement m;
  for (int k = 0; k < 500; ++k) ASSERT_EQ(obs.update(m, {}), Status::Ok);  // 0.5 s at rest: no adaptation
  EXPECT_NEAR(obs.state().theta[0], 4.0 + 2.0 * std::exp(-2.0 * 0.5), 0.01);
  EXPECT_NEAR(obs.state().theta[1], 5.0, 1e-12);
}
