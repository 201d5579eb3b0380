// SPDX-License-Identifier: Apache-2.0
// The Kalman filters on the augmented observer-design model: the Jacobian against central
// differences of the model, convergence from the thesis's two starts on noise-free data, the
// normalised estimation error squared (NEES) consistent with the covariance on data from the
// filter's own model, the covariance symmetric positive definite every sample for 10 minutes,
// no drift at rest or under a held reference, float against double, outlier rejection.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/predictive.hpp"
#include "epclutch/estimation/estimators.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/physics/chamber.hpp"
#include "epclutch/physics/valve_flow.hpp"
#include "epclutch/plant/presets.hpp"
#include "epclutch/sim/loop.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;
using namespace epclutch::estimation;

namespace {

// The Chapter 5 stand-in: the thesis-ch5 plant under the PD-PWM baseline through the clutch
// sequence, valve delays 2 / 3.5 ms, measured every 1 ms with the given position noise.
sim::SimulationResult truck_log(double duration, double noise_std, double noise_mean, std::uint64_t seed = 1, double correlation = 0.0) {
  sim::SimulationConfig c;
  c.plant = *plant::plant_preset("thesis-ch5");
  c.sensors.position_noise_mean = noise_mean;
  c.sensors.position_noise_std = noise_std;
  c.sensors.position_noise_correlation = correlation;
  c.seed = seed;
  control::PdPwmParams pd;
  pd.duty_start = c.plant.flow.duty_start_supply;
  pd.duty_full = c.plant.flow.duty_full_supply;
  c.controller = pd;
  c.reference = sim::ReferenceProfile::clutch_sequence(static_cast<int>(std::ceil(duration / 2.5)));
  c.duration = duration;
  return sim::simulate(c);
}

//! A Kalman filter's parameters over the observer chapter's model (Table 5.1, no D_z (5.1)).
template <class P>
P filter_params(std::array<double, 4> theta0 = {4, 5, 0, 0}, double d0 = 2500.0) {
  P p;
  p.base.model = *plant::plant_preset("thesis-ch5");
  p.base.model.friction.deflection_damping = 0.0;
  p.theta0 = theta0;
  p.d0 = d0;
  return p;
}

ValveCommand command(const sim::Trace& t, std::size_t k) { return {(*t.column("u_supply"))[k], (*t.column("u_exhaust"))[k]}; }

// Runs a filter over a log; returns the mean |p_A_hat - p_A| over [t0, t1] and the filter.
template <class F>
double run_log(F& f, const sim::Trace& tr, double t0, double t1, double* max_error = nullptr) {
  double sum = 0, mx = 0;
  long n = 0;
  const auto& t = *tr.column("t_s");
  const auto& y = *tr.column("y_meas_m");
  const auto& pa = *tr.column("p_a_pa");
  for (std::size_t k = 0; k + 1 < tr.rows(); ++k) {
    Measurement m;
    m.t = t[k];
    m.y = y[k];
    EXPECT_EQ(f.update(m, command(tr, k)), Status::Ok) << "at " << t[k];
    if (t[k + 1] >= t0 && t[k + 1] <= t1) {  // estimate() is the prediction for the next sample
      const double e = std::abs(f.estimate().p_a - pa[k + 1]);
      sum += e;
      mx = std::max(mx, e);
      ++n;
    }
  }
  if (max_error) *max_error = mx;
  return n > 0 ? sum / static_cast<double>(n) : std::nan("");
}

// Runs body on the EKF (kind 0) or the UKF (kind 1) of the same parameters.
template <class Body>
void with_filter(int kind, const KalmanParams& p, Body&& body) {
  if (kind == 0) {
    ExtendedKalmanFilterParams q;
    static_cast<KalmanParams&>(q) = p;
    ExtendedKalmanFilter f(q);
    body(f);
  } else {
    UnscentedKalmanFilterParams q;
    static_cast<KalmanParams&>(q) = p;
    UnscentedKalmanFilter f(q);
    body(f);
  }
}

// The load phi(y)^T theta_hat against the truth over 3-8 mm, largest relative error.
double load_error(const plant::PlantParams& truth, const std::array<double, 4>& theta) {
  double worst = 0;
  for (double y = 3e-3; y <= 8e-3 + 1e-12; y += 0.25e-3) {
    const double f = truth.load.force(y), fh = truth.load.force_with(y, theta.data());
    worst = std::max(worst, std::abs(fh - f) / std::abs(f));
  }
  return worst;
}

}  // namespace

TEST(Kalman, JacobianMatchesCentralDifferences) {
  auto p = filter_params<ExtendedKalmanFilterParams>();
  ExtendedKalmanFilter f(p);
  const int n = f.states();
  ASSERT_EQ(n, 8);
  const auto& c = p.base.model.chamber;
  const double rt = c.gas_constant * c.temperature;
  std::mt19937 g(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 60; ++trial) {
    KalmanVector<double> x{};
    x[0] = 2e-3 + 16e-3 * u(g);
    x[1] = (u(g) < 0.5 ? -1 : 1) * (0.01 + 0.2 * u(g));
    const double pa = 1.3e5 + 7e5 * u(g), pb = 0.8e5 + 0.4e5 * u(g);
    if (std::abs(pb - c.ambient_pressure) < 2e3) continue;  // the bounded slope of sqrt(1 - r^2) at equal pressures
    x[2] = pa * physics::volume_a(c, x[0]) / rt;
    x[3] = pb * physics::volume_b(c, x[0]) / rt;
    x[4] = -0.9 + 1.8 * u(g);
    x[5] = 1 + 8 * u(g);
    x[6] = 1 + 8 * u(g);
    x[7] = 500 + 5000 * u(g);
    const double os = trial % 3 == 0 ? 1.0 : (trial % 3 == 1 ? 0.0 : 0.4), oe = trial % 3 == 1 ? 0.7 : 0.0;
    std::array<double, kMaxKalmanStates * kMaxKalmanStates> jac{};
    auto x0 = x;
    f.model_step(x0, os, oe, jac.data());
    for (int k = 0; k < n; ++k) {
      const double h = 1e-5 * std::max(std::abs(x[static_cast<std::size_t>(k)]), k == 4 ? 1.0 : 1e-6);
      auto xp = x, xm = x;
      xp[static_cast<std::size_t>(k)] += h;
      xm[static_cast<std::size_t>(k)] -= h;
      f.model_step(xp, os, oe, nullptr);
      f.model_step(xm, os, oe, nullptr);
      for (int i = 0; i < n; ++i) {
        const double fd = (xp[static_cast<std::size_t>(i)] - xm[static_cast<std::size_t>(i)]) / (2 * h);
        const double an = jac[static_cast<std::size_t>(i * n + k)];
        // central differences: truncation O(h^2), rounding about eps |x_i| / h
        EXPECT_NEAR(an, fd, 1e-5 * std::abs(fd) + 10 * 2.2e-16 * std::abs(xp[static_cast<std::size_t>(i)]) / h) << "d x" << i << " / d x" << k << " trial " << trial;
      }
    }
  }
}

// From theta0 = [10, 10], D0 = 50 and from [1, 1], 5000, on noise-free data of the model
// (the observer-design model is the log's plant but for D_z), over 60 s of the clutch sequence:
// the pressure within 2 kPa on average over the last 10 s, the load over 3-8 mm within 3 %,
// D_hat within 30 %, for both filters.
TEST(Kalman, ConvergeOnNoiseFreeDataFromBothStarts) {
  const auto run = truck_log(60.0, 0.0, 0.0);
  ASSERT_EQ(run.status, Status::Ok);
  const auto truth = *plant::plant_preset("thesis-ch5");
  for (const auto& [theta0, d0] : {std::pair{std::array<double, 4>{10, 10, 0, 0}, 50.0}, std::pair{std::array<double, 4>{1, 1, 0, 0}, 5000.0}}) {
    auto pe = filter_params<ExtendedKalmanFilterParams>(theta0, d0);
    pe.noise.measurement_bias = 0.0;
    ExtendedKalmanFilter ekf(pe);
    const double e_ekf = run_log(ekf, run.trace, 50, 60);
    auto pu = filter_params<UnscentedKalmanFilterParams>(theta0, d0);
    pu.noise.measurement_bias = 0.0;
    UnscentedKalmanFilter ukf(pu);
    const double e_ukf = run_log(ukf, run.trace, 50, 60);
    const StateEstimate a = ekf.estimate(), b = ukf.estimate();
    EXPECT_LT(e_ekf, 2e3) << "EKF from theta0 " << theta0[0];
    EXPECT_LT(e_ukf, 2e3) << "UKF from theta0 " << theta0[0];
    EXPECT_LT(load_error(truth, a.theta), 0.03) << "EKF load";
    EXPECT_LT(load_error(truth, b.theta), 0.03) << "UKF load";
    EXPECT_NEAR(a.d, truth.friction.viscous, 0.3 * truth.friction.viscous);
    EXPECT_NEAR(b.d, truth.friction.viscous, 0.3 * truth.friction.viscous);
  }
}

// With the production white noise: within the targets of docs/thesis-comparison.md (5 / 25 kPa).
TEST(Kalman, WhiteProductionNoiseTargets) {
  const auto run = truck_log(60.0, 0.0986e-3, -0.0183e-3);
  ASSERT_EQ(run.status, Status::Ok);
  auto pe = filter_params<ExtendedKalmanFilterParams>({10, 10, 0, 0}, 50.0);
  ExtendedKalmanFilter ekf(pe);
  double mx = 0;
  const double mean = run_log(ekf, run.trace, 50, 60, &mx);
  EXPECT_LT(mean, 5e3);
  EXPECT_LT(mx, 25e3);
  EXPECT_LT(load_error(*plant::plant_preset("thesis-ch5"), ekf.estimate().theta), 0.03);
}

namespace {
// Chi-square quantile (Wilson-Hilferty), enough for the bounds of the NEES test.
double chi2_quantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1 - a + z * std::sqrt(a), 3);
}
}  // namespace

// On data from the filter's own model, with exactly the process and measurement noise it
// assumes, the error is consistent with the covariance: at each check time the NEES averaged
// over M runs lies within the two-sided 95 % bounds of chi^2(M n) / M in most checks. Both
// filters, without and with the valves' flow capacities as states (the truth's capacities drawn
// from the prior and random-walking while their valve is open, as the filter assumes).
TEST(Kalman, NeesIsConsistentWithTheCovariance) {
  const char* names[] = {"EKF", "UKF", "EKF with flow capacities", "UKF with flow capacities"};
  for (int kind = 0; kind < 4; ++kind) {
    const char* name = names[kind];
    auto p = filter_params<ExtendedKalmanFilterParams>();
    p.noise.flow_scale0_std = kind >= 2 ? 0.15 : 0.0;
    p.base.valves = {0.0, 0.0, 0.0};  // the truth below applies the commands at once too
    p.base.model.initial_position = 8e-3;
    p.noise.measurement_bias = 0.0;
    p.noise.theta0_std = 0.5;
    p.noise.d0_std = 300.0;
    p.freeze = {0.0, 1e-3, 1};  // the parameters random-walk every sample, in the filter and the truth
    const int runs = 24, samples = 8000;
    std::vector<double> sum_nees(samples / 200, 0.0);
    int n = 0;
    for (int r = 0; r < runs; ++r) {
      std::mt19937_64 g(1000 + r);
      std::normal_distribution<double> N(0.0, 1.0);
      auto run = [&](auto& f) {
        n = f.states();
        const int fi = f.flow_index(), di = fi > 0 ? fi - 1 : n - 1;  // D, then the flow capacities
        // the truth starts from the filter's prior, drawn with its covariance (diagonal), but for
        // chamber B at ambient as the filter's mean (A.24): an error there meets the infinite slope
        // of sqrt(1 - r^2) at r = 1, which no linearisation follows (docs/model.md)
        KalmanVector<double> x = f.vector();
        for (int i = 1; i < n; ++i) x[static_cast<std::size_t>(i)] += i == 3 ? 0.0 : std::sqrt(f.covariance(i, i)) * N(g);
        x[4] = std::clamp(x[4], -1.0, 1.0);
        const auto& fl = p.base.model.flow;
        const double ts = p.base.sample_period;
        int u = 0;
        double ref = 12e-3;
        for (int k = 0; k < samples; ++k) {
          if (k % 1500 == 0) ref = ref > 10e-3 ? 6e-3 : 14e-3;
          Measurement m;
          m.y = x[0] + p.noise.measurement_std * N(g);
          // bang-bang on the measurement with a 0.5 mm deadband: excites and stays inside the stroke
          u = m.y < ref - 0.5e-3 ? 1 : (m.y > ref + 0.5e-3 ? -1 : 0);
          const ValveCommand cmd = ValveCommand::from_switched(u);
          ASSERT_EQ(f.update(m, cmd), Status::Ok);
          // the truth over the sample, then the process noise the filter assumes
          const double os = physics::mean_valve_opening(cmd.supply, fl.duty_start_supply, fl.duty_full_supply);
          const double oe = physics::mean_valve_opening(cmd.exhaust, fl.duty_start_exhaust, fl.duty_full_exhaust);
          const double ma = x[2], mb = x[3];
          for (int s = 0; s < 10; ++s) f.model_step(x, os, oe, nullptr);
          x[1] += p.noise.force_std * ts / p.base.model.mass * N(g);
          const double dma = x[2] - ma, dmb = x[3] - mb, fr = p.noise.flow_relative_std, fa = p.noise.flow_std * ts;
          x[2] += std::sqrt(fr * fr * dma * dma + fa * fa) * N(g);
          x[3] += std::sqrt(fr * fr * dmb * dmb + fa * fa) * N(g);
          if (f.adapting()) {
            x[4] = std::clamp(x[4] + p.noise.deflection_std * N(g), -1.0, 1.0);
            for (int i = 5; i < di; ++i) x[static_cast<std::size_t>(i)] += p.noise.theta_rate_std * std::sqrt(ts) * N(g);
            x[static_cast<std::size_t>(di)] += p.noise.d_rate_std * std::sqrt(ts) * N(g);
          }
          if (fi > 0) {
            if (os > 0.0) x[static_cast<std::size_t>(fi)] += p.noise.flow_scale_rate_std * std::sqrt(ts) * N(g);
            if (oe > 0.0) x[static_cast<std::size_t>(fi + 1)] += p.noise.flow_scale_rate_std * std::sqrt(ts) * N(g);
          }
          if (k > 0 && k % 200 == 0) {  // the filter's prediction for t_{k+1} against the truth at t_{k+1}
            KalmanVector<double> e{};
            const auto est = f.vector();
            for (int i = 0; i < n; ++i) e[static_cast<std::size_t>(i)] = est[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(i)];
            const double v = f.nees(e);
            ASSERT_TRUE(std::isfinite(v));
            sum_nees[static_cast<std::size_t>(k / 200)] += v;
          }
        }
      };
      with_filter(kind % 2, p, run);
    }
    const double lo = chi2_quantile(runs * n, -1.96) / runs, hi = chi2_quantile(runs * n, 1.96) / runs;
    int inside = 0, checks = 0;
    double mean = 0;
    for (std::size_t i = 1; i < sum_nees.size(); ++i) {
      const double anees = sum_nees[i] / runs;
      inside += anees >= lo && anees <= hi;
      mean += anees;
      ++checks;
      EXPECT_LT(anees, 2 * hi) << name << " check " << i;
    }
    mean /= checks;
    // measured: EKF 7.8, UKF 7.2 against n = 8; with the flow capacities 10.6 and 9.8 against n = 10
    EXPECT_NEAR(mean, n, 0.25 * n) << name;
    EXPECT_GE(inside, 0.6 * checks) << name << ": ANEES inside [" << lo << ", " << hi << "] in " << inside << " of " << checks;
    fmt::print("{}: n = {}, mean ANEES {:.2f}, {} of {} checks inside [{:.2f}, {:.2f}]\n", name, n, mean, inside, checks, lo, hi);
  }
}

// The covariance is symmetric positive definite after every sample of 10 minutes of the clutch
// sequence with the production noise, in double and float, for both filters.
TEST(Kalman, CovarianceStaysSymmetricPositiveDefiniteForTenMinutes) {
#if defined(__SANITIZE_ADDRESS__)
  // under the sanitizers two minutes (the memory checks see every code path in them); ten in the release build
  const double minutes = 2.0;
#else
  const double minutes = 10.0;
#endif
  const auto run = truck_log(60.0 * minutes, 0.0986e-3, -0.0183e-3, 3);
  ASSERT_EQ(run.status, Status::Ok);
  const auto& tr = run.trace;
  const auto& y = *tr.column("y_meas_m");
  auto check = [&](auto& f, const char* name) {
    for (std::size_t k = 0; k < tr.rows(); ++k) {
      Measurement m;
      m.y = y[k];
      ASSERT_EQ(f.update(m, command(tr, k)), Status::Ok) << name << " sample " << k;
      ASSERT_TRUE(f.covariance_positive_definite()) << name << " sample " << k;
    }
  };
  const auto pe = filter_params<ExtendedKalmanFilterParams>({10, 10, 0, 0}, 50.0);
  const auto pu = filter_params<UnscentedKalmanFilterParams>({10, 10, 0, 0}, 50.0);
  ExtendedKalmanFilter e(pe);
  ExtendedKalmanFilterF ef(pe);
  UnscentedKalmanFilter u(pu);
  UnscentedKalmanFilterF uf(pu);
  check(e, "EKF");
  check(ef, "EKF float");
  check(u, "UKF");
  check(uf, "UKF float");
}

// Float against double on 60 s of the white-noise log: the pressure within 1 kPa at every
// sample of the last 10 s, theta within 1 %, D within 2 %.
TEST(Kalman, FloatAgreesWithDouble) {
  const auto run = truck_log(60.0, 0.0986e-3, -0.0183e-3, 2);
  ASSERT_EQ(run.status, Status::Ok);
  const auto& tr = run.trace;
  const auto& y = *tr.column("y_meas_m");
  const auto& t = *tr.column("t_s");
  const auto pe = filter_params<ExtendedKalmanFilterParams>({10, 10, 0, 0}, 50.0);
  const auto pu = filter_params<UnscentedKalmanFilterParams>({10, 10, 0, 0}, 50.0);
  ExtendedKalmanFilter e(pe);
  ExtendedKalmanFilterF ef(pe);
  UnscentedKalmanFilter u(pu);
  UnscentedKalmanFilterF uf(pu);
  double worst_e = 0, worst_u = 0;
  for (std::size_t k = 0; k < tr.rows(); ++k) {
    Measurement m;
    m.y = y[k];
    ASSERT_EQ(e.update(m, command(tr, k)), Status::Ok);
    ASSERT_EQ(ef.update(m, command(tr, k)), Status::Ok);
    ASSERT_EQ(u.update(m, command(tr, k)), Status::Ok);
    ASSERT_EQ(uf.update(m, command(tr, k)), Status::Ok);
    if (t[k] >= 50) {
      worst_e = std::max(worst_e, std::abs(e.estimate().p_a - ef.estimate().p_a));
      worst_u = std::max(worst_u, std::abs(u.estimate().p_a - uf.estimate().p_a));
    }
  }
  EXPECT_LT(worst_e, 1e3);
  EXPECT_LT(worst_u, 1e3);
  for (int i = 0; i < 2; ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_NEAR(ef.estimate().theta[k], e.estimate().theta[k], 0.01 * e.estimate().theta[k]);
    EXPECT_NEAR(uf.estimate().theta[k], u.estimate().theta[k], 0.01 * u.estimate().theta[k]);
  }
  EXPECT_NEAR(ef.estimate().d, e.estimate().d, 0.02 * e.estimate().d);
  EXPECT_NEAR(uf.estimate().d, u.estimate().d, 0.02 * u.estimate().d);
}

// Ten minutes at rest under the production noise, after the filter has learned the load: the
// parameters do not random-walk while the freeze rule holds them (docs: within 1 % and 2 %), the
// pressure estimate stays at the truth (ambient) within 2 kPa, the covariance stays bounded.
TEST(Kalman, NothingDriftsAtRestUnderNoise) {
#if defined(__SANITIZE_ADDRESS__)
  // ten simulated minutes per filter: run in the release build; the sanitizers see the same code
  // paths in the shorter Kalman tests
  GTEST_SKIP() << "a ten-minute hold: release build only";
#endif
  for (int kind = 0; kind < 2; ++kind) {
    auto p = filter_params<ExtendedKalmanFilterParams>();
    std::mt19937 g(23);
    std::normal_distribution<double> noise(-0.0183e-3, 0.0986e-3);
    auto rest = [&](auto& f) {
      double worst = 0;
      for (int k = 0; k < 600000; ++k) {
        Measurement m;
        m.y = noise(g);
        ASSERT_EQ(f.update(m, {}), Status::Ok);
        worst = std::max(worst, std::abs(f.estimate().p_a - 1e5));
      }
      EXPECT_NEAR(f.estimate().theta[0], 4.0, 0.04);
      EXPECT_NEAR(f.estimate().theta[1], 5.0, 0.05);
      EXPECT_NEAR(f.estimate().d, 2500.0, 50.0);
      EXPECT_LT(worst, 2e3);
      EXPECT_LE(f.covariance(5, 5), p.noise.theta0_std * p.noise.theta0_std * (1 + 1e-9));
    };
    with_filter(kind, p, rest);
  }
}

// A reading off by 5 mm (a spike fault) is an outlier: taken with its variance inflated onto the
// innovation gate, it moves the estimate by a few hundredths of a millimetre; NaN is rejected by
// the range check. A jump that stays (a re-mounted sensor) is kReinitAfter outliers in a row, then
// one re-initialisation of the position and velocity from the readings (counted for the trace),
// after which the filter follows the readings. Without the re-initialisation it would still be
// walking the model towards 5 mm against the load with closed valves.
TEST(Kalman, DeweightsOutliersAndReinitialisesAfterAJump) {
  auto p = filter_params<ExtendedKalmanFilterParams>();
  p.base.model.initial_position = 0.0;
  ExtendedKalmanFilter f(p);
  Measurement m;
  for (int k = 0; k < 500; ++k) ASSERT_EQ(f.update(m, {}), Status::Ok);
  m.y = 5e-3;
  ASSERT_EQ(f.update(m, {}), Status::Ok);
  EXPECT_EQ(f.gated(), 1);
  EXPECT_LT(std::abs(f.estimate().y), 0.05e-3) << "the spike moved the estimate by more than 0.05 mm";
  EXPECT_TRUE(f.covariance_positive_definite());
  m.y = std::nan("");
  ASSERT_EQ(f.update(m, {}), Status::Ok);
  EXPECT_EQ(f.rejected(), 1);
  m.y = 5e-3;  // the position really is elsewhere now (the sensor was re-mounted)
  for (int k = 0; k < ExtendedKalmanFilter::kReinitAfter - 2; ++k) ASSERT_EQ(f.update(m, {}), Status::Ok);
  EXPECT_EQ(f.resets(), 0);
  EXPECT_LT(f.estimate().y, 1e-3) << "outliers alone do not move the estimate far";
  ASSERT_EQ(f.update(m, {}), Status::Ok);
  EXPECT_EQ(f.resets(), 1) << "the spike and the first 9 of the jump are 10 outliers in a row";
  EXPECT_NEAR(f.estimate().y, 5e-3, 0.3e-3) << "re-initialised from the readings (then predicted one sample on)";
  EXPECT_TRUE(f.covariance_positive_definite());
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(f.update(m, {}), Status::Ok);
  EXPECT_NEAR(f.estimate().y, 5e-3, 0.5e-3);
  EXPECT_EQ(f.resets(), 1) << "back inside the gate";
  EXPECT_TRUE(f.covariance_positive_definite());
  for (int i = 0; i < f.states(); ++i) EXPECT_LE(f.covariance(i, i), f.variance_cap(i) * (1 + 1e-9)) << "state " << i;
}

// The main job's loop (dual-mode controller, position sensor only) holding 10 mm for 10 minutes
// after one step, with each of the new estimators. At rest inside the stroke the pressure is
// observable only up to the friction band F / A_A (the force balance cannot tell F z from A_A p_A),
// and the load only as f_l at the held position: over the last five minutes the estimates stand
// still (p_A_hat within 2 kPa, f_l(y) within 1 %, D_hat within 1 %), and the pressure error stays
// inside the friction band.
TEST(Kalman, NothingDriftsUnderAHeldReference) {
#if defined(__SANITIZE_ADDRESS__)
  // ten simulated minutes per filter: run in the release build; the sanitizers see the same code
  // paths in the shorter Kalman tests
  GTEST_SKIP() << "a ten-minute hold: release build only";
#endif
  for (const char* kind : {"ekf", "ukf", "full-order-filtered"}) {
    SCOPED_TRACE(kind);
    const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                       {std::string("observer.kind=\"") + kind + "\"", "controller.epsilon=1.2e-6", "reference.kind=\"steps\"",
                                        "reference.steps=[[0.0, 0.0], [0.5, 0.01]]", "reference.length_s=600.0", "reference.repeat=1"});
    const auto r = sim::simulate(sc.config);
    ASSERT_EQ(r.status, Status::Ok);
    const auto& t = *r.trace.column("t_s");
    const auto& y = *r.trace.column("y_m");
    const auto& d = *r.trace.column("d_hat");
    const auto& pa = *r.trace.column("p_a_pa");
    const auto& pah = *r.trace.column("p_a_hat_pa");
    const auto& m = sc.config.plant;
    auto load = [&](std::size_t k) {
      const std::array<double, 4> th{(*r.trace.column("theta_hat_1"))[k], (*r.trace.column("theta_hat_2"))[k], 0, 0};
      return m.load.force_with(y[k], th.data());
    };
    // means over 30 s at 5 and at 10 minutes (the filtered observer's p_A_hat carries the noise)
    auto mean = [&](auto&& f, double t0) {
      double sum = 0;
      long n = 0;
      for (std::size_t k = 0; k < t.size(); ++k) {
        if (t[k] >= t0 && t[k] < t0 + 30.0) {
          sum += f(k);
          ++n;
        }
      }
      return sum / static_cast<double>(n);
    };
    auto p_hat = [&](std::size_t k) { return pah[k]; };
    auto d_hat = [&](std::size_t k) { return d[k]; };
    EXPECT_NEAR(mean(p_hat, 570.0), mean(p_hat, 300.0), 2e3);
    EXPECT_NEAR(mean(load, 570.0), mean(load, 300.0), 0.01 * mean(load, 300.0));
    EXPECT_NEAR(mean(d_hat, 570.0), mean(d_hat, 300.0), 0.01 * mean(d_hat, 300.0));
    double worst = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] >= 300.0) worst = std::max(worst, std::abs(pah[k] - pa[k]));
    }
    EXPECT_LT(worst, m.friction.coulomb / m.chamber.area_a);
  }
}

// A property over random clutches of the example fleet's spread (scenarios/campaigns/
// worn-cold-low-supply.toml: wear, cold, a low supply, slower and weaker valves, more friction, a
// noisier sensor), each in the closed loop of the predictive controller with the nominal model:
// the filter, with and without the flow-capacity states, never produces a non-finite estimate,
// its covariance stays symmetric positive definite with every variance within its state's
// physical range, and a healthy clutch never makes it re-initialise (what its fault monitor
// counts). The filter of the previous design diverged on a fifth of these clutches.
TEST(Kalman, NeverDivergesOnRandomClutchesOfTheFleet) {
  std::mt19937_64 g(20261220);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); };
  auto clipped_normal = [&](double mean, double std, double lo, double hi) {
    return std::clamp(std::normal_distribution<double>(mean, std)(g), lo, hi);
  };
  for (int clutch = 0; clutch < 12; ++clutch) {
    const std::vector<std::string> spread = {
        fmt::format("plant.theta=[{}, {}]", uniform(2.4, 4.0), uniform(5.0, 7.5)),
        fmt::format("plant.temperature_k={}", clipped_normal(268.0, 15.0, 233.0, 303.0)),
        fmt::format("plant.supply_pressure_pa={}", clipped_normal(8.6e5, 0.4e5, 7.5e5, 9.5e5)),
        fmt::format("valves.supply_delay_s={}", uniform(0.002, 0.003)),
        fmt::format("valves.exhaust_delay_s={}", uniform(0.0035, 0.005)),
        fmt::format("plant.conductance_supply={}", uniform(1.2e-8, 1.9e-8)),
        fmt::format("plant.conductance_exhaust={}", uniform(2.4e-8, 3.6e-8)),
        fmt::format("plant.coulomb_friction_n={}", uniform(150.0, 350.0)),
        fmt::format("sensors.position_noise_std_m={}", uniform(0.9e-4, 1.5e-4))};
    for (const char* file : {"epclutch-predictive-ekf.toml", "epclutch-recommended.toml"}) {
      SCOPED_TRACE(fmt::format("clutch {} {}: {}", clutch, file, fmt::join(spread, " ")));
      auto sets = spread;
      for (const char* k : {"reference.repeat=2", "observer.model=\"thesis-ch6\"", "observer.supply_delay_s=0.002", "observer.exhaust_delay_s=0.0035",
                            "controller.theta=[3.0, 6.0]"}) {
        sets.emplace_back(k);
      }
      const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/" + file, sets, 1 + static_cast<std::uint64_t>(clutch));
      sim::NoRecorder none;
      sim::Loop<ExtendedKalmanFilter, control::PredictiveController> loop(sc.config, std::get<ExtendedKalmanFilterParams>(sc.config.estimator),
                                                                            std::get<control::PredictiveControllerParams>(sc.config.controller), none);
      const auto& f = loop.estimator();
      bool running = true;
      for (long k = 0; running; ++k) {
        running = loop.step();
        ASSERT_EQ(loop.failure().status, Status::Ok) << "at " << loop.failure().time << " s";
        const StateEstimate e = f.estimate();
        ASSERT_TRUE(std::isfinite(e.y) && std::isfinite(e.v) && std::isfinite(e.p_a) && std::isfinite(e.p_b) && std::isfinite(e.d));
        for (int i = 0; i < f.states(); ++i) {
          ASSERT_TRUE(std::isfinite(f.covariance(i, i)));
          ASSERT_LE(f.covariance(i, i), f.variance_cap(i) * (1 + 1e-9)) << "state " << i << " at sample " << k;
        }
        if (k % 50 == 0) {
          ASSERT_TRUE(f.covariance_positive_definite()) << "at sample " << k;
        }
      }
      EXPECT_EQ(f.resets(), 0);
      EXPECT_EQ(f.flow_index() >= 0, std::string(file) == "epclutch-recommended.toml");
    }
  }
}

// The EKF's prediction over one sample uses the structure of the steps' Jacobians (the parameter
// rows are unit rows); it must be the dense product J = F_10 ... F_1 and P = J P J^T of the model's
// own Jacobians (model_step, checked against central differences above), in physical units, with
// and without the flow scales, at every sample of 3 s of the clutch sequence (valves switching,
// the end stop, the parameters' cross-covariances built up). The state is the model's Euler steps
// bit for bit.
TEST(Kalman, ThePredictionIsTheDenseProductOfTheStepsJacobians) {
  const auto run = truck_log(3.0, 0.0986e-3, -0.0183e-3, 3);
  ASSERT_EQ(run.status, Status::Ok);
  const auto& tr = run.trace;
  const auto& y = *tr.column("y_meas_m");
  for (const double flow_std : {0.0, 0.15}) {
    auto p = filter_params<ExtendedKalmanFilterParams>({3, 6, 0, 0}, 2000.0);
    p.noise.flow_scale0_std = flow_std;
    ExtendedKalmanFilter f(p);
    const int n = f.states();
    ASSERT_EQ(n, flow_std > 0 ? 10 : 8);
    const auto nz = static_cast<std::size_t>(n);
    const int steps = static_cast<int>(std::lround(p.base.sample_period / p.base.step));
    plant::DelayLine ds, de;  // the filter's copies of the valves' delays, to know its openings
    ds.reset(p.base.valves.supply_delay, 0.0);
    de.reset(p.base.valves.exhaust_delay, 0.0);
    const auto& fl = p.base.model.flow;
    double worst = 0;
    int checked = 0;
    for (std::size_t k = 0; k + 1 < tr.rows(); ++k) {
      Measurement m;
      m.y = y[k];
      const ValveCommand u = command(tr, k);
      ASSERT_EQ(f.update(m, u), Status::Ok);
      const double tk = static_cast<double>(k) * p.base.sample_period;
      ds.push(tk, u.supply);
      de.push(tk, u.exhaust);
      if (k < 20) continue;
      // the filter after update() holds the prediction to t_{k+1}; predict once more from there
      const auto x0 = f.vector();
      std::vector<double> p0(nz * nz);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) p0[static_cast<std::size_t>(i * n + j)] = f.covariance(i, j);
      std::vector<double> jt(nz * nz, 0.0), step_jac(static_cast<std::size_t>(kMaxKalmanStates * kMaxKalmanStates)), next(nz * nz);
      for (int i = 0; i < n; ++i) jt[static_cast<std::size_t>(i * n + i)] = 1.0;
      auto x = x0;
      auto dsc = ds, dec = de;
      for (int s = 0; s < steps; ++s) {
        const double t = tk + p.base.sample_period + s * p.base.step;
        const double os = physics::mean_valve_opening(dsc.output(t, 0.5 * p.base.step), fl.duty_start_supply, fl.duty_full_supply);
        const double oe = physics::mean_valve_opening(dec.output(t, 0.5 * p.base.step), fl.duty_start_exhaust, fl.duty_full_exhaust);
        f.model_step(x, os, oe, step_jac.data());
        for (int r = 0; r < n; ++r)
          for (int c = 0; c < n; ++c) {
            double acc = 0;
            for (int q = 0; q < n; ++q) acc += step_jac[static_cast<std::size_t>(r * n + q)] * jt[static_cast<std::size_t>(q * n + c)];
            next[static_cast<std::size_t>(r * n + c)] = acc;
          }
        jt = next;
      }
      auto g = f;  // a copy: predict() moves the copy's state and covariance over one sample
      g.predict();
      const auto xg = g.vector();
      for (int i = 0; i < n; ++i) EXPECT_EQ(xg[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(i)]) << "state " << i << " at sample " << k;
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
          double acc = 0;
          for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b)
              acc += jt[static_cast<std::size_t>(r * n + a)] * p0[static_cast<std::size_t>(a * n + b)] * jt[static_cast<std::size_t>(c * n + b)];
          const double scale = std::sqrt(std::abs(g.covariance(r, r) * g.covariance(c, c))) + 1e-300;
          worst = std::max(worst, std::abs(g.covariance(r, c) - acc) / scale);
        }
      ++checked;
    }
    EXPECT_GT(checked, 2900);
    EXPECT_LT(worst, 1e-9) << "flow scales " << (flow_std > 0);
  }
}
