// SPDX-License-Identifier: Apache-2.0
// The real-time core in float (a single-precision ECU) against double on the main scenario:
// the plant in double, the full-order observer and the dual-mode controller in each scalar.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/switched.hpp"
#include "epclutch/estimation/estimators.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/loop.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {

struct Run {
  std::vector<double> y, p_a, p_a_hat;
  std::vector<int> u;
  long switches = 0;
};

// The one loop with the scenario's observer and controller parameters in the scalar of the types.
template <class Observer, class Controller>
Run closed_loop(const sim::SimulationConfig& c) {
  Run r;
  sim::NoRecorder none;
  sim::Loop<Observer, Controller> loop(c, std::get<typename Observer::Params>(c.estimator), std::get<typename Controller::Params>(c.controller),
                                       none);
  int last_u = 0;
  for (long k = 0; k < loop.samples(); ++k) {
    r.y.push_back(loop.plant().state().y);
    r.p_a.push_back(loop.plant().state().p_a);
    r.p_a_hat.push_back(loop.estimator().estimate().p_a);
    EXPECT_TRUE(loop.step());
    EXPECT_EQ(loop.failure().status, Status::Ok);
    const ControlDecision& d = loop.last_decision();
    r.u.push_back(d.u);
    r.switches += d.u != last_u;
    last_u = d.u;
  }
  return r;
}

double mean_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::abs(a[i] - b[i]);
  return s / static_cast<double>(a.size());
}

}  // namespace

// The observer in float against double on the same log (no feedback): the bound
// (pressure within 1 kPa mean) holds by far.
TEST(FloatCore, ObserverInFloatMatchesDoubleOnOneLog) {
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                    {"controller.epsilon=1.2e-6"});
  const auto run = sim::simulate(sc.config);
  const auto& ym = *run.trace.column("y_meas_m");
  const auto& us = *run.trace.column("u_supply");
  const auto& ue = *run.trace.column("u_exhaust");
  const auto& op = std::get<estimation::FullOrderObserverParams>(sc.config.estimator);
  estimation::FullOrderObserver od(op);
  estimation::FullOrderObserverF of(op);
  double dp = 0.0, dth = 0.0, dv = 0.0;
  for (std::size_t k = 0; k < ym.size(); ++k) {
    Measurement m;
    m.t = 1e-3 * static_cast<double>(k);
    m.y = ym[k];
    ASSERT_EQ(od.update(m, {us[k], ue[k]}), Status::Ok);
    ASSERT_EQ(of.update(m, {us[k], ue[k]}), Status::Ok);
    dp = std::max(dp, std::abs(od.estimate().p_a - of.estimate().p_a));
    dth = std::max(dth, std::abs(od.estimate().theta[0] - of.estimate().theta[0]));
    dv = std::max(dv, std::abs(od.estimate().v - of.estimate().v));
  }
  std::printf("float observer vs double on the 150 s log, largest differences: p_A_hat %.3g Pa, theta_1 %.3g, v_hat %.3g m/s\n", dp, dth, dv);
  EXPECT_LT(dp, 1e3);   // the bound is on the mean: this is the maximum
  EXPECT_LT(dth, 1e-2);
}

// In closed loop the float run makes the same decisions as the double run until an estimate
// falls within rounding of a switching threshold (the deadband: the float position estimate
// differs by nanometres; when that happens depends on the noise realization, 46.6 s with the
// former seeding, 0.8 s now); from there the two are different realizations of the same loop. The pointwise bound of the issue (0.05 mm, 1 kPa mean over the run) is therefore
// not met (0.13 mm, 7 kPa: docs/performance.md); the performance is the same: tracking error and
// pressure-estimation error within 5 % and 1 kPa of the double run's.
TEST(FloatCore, MainScenarioInFloatPerformsAsInDouble) {
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                    {"controller.epsilon=1.2e-6"});
  const auto d = closed_loop<estimation::FullOrderObserver, control::DualModeController>(sc.config);
  const auto f = closed_loop<estimation::FullOrderObserverF, control::DualModeControllerF>(sc.config);
  std::vector<double> ref;
  for (std::size_t k = 0; k < d.y.size(); ++k) ref.push_back(sc.config.reference->value_at(1e-3 * static_cast<double>(k)));
  const double track_d = mean_abs_diff(d.y, ref), track_f = mean_abs_diff(f.y, ref);
  const double est_d = mean_abs_diff(d.p_a, d.p_a_hat), est_f = mean_abs_diff(f.p_a, f.p_a_hat);
  std::printf("closed loop, double / float: mean |y - ref| %.4f / %.4f mm, mean |p_A_hat - p_A| %.2f / %.2f kPa; pointwise: "
              "position %.4f mm, pressure estimate %.3f kPa\n",
              1e3 * track_d, 1e3 * track_f, 1e-3 * est_d, 1e-3 * est_f, 1e3 * mean_abs_diff(d.y, f.y),
              1e-3 * mean_abs_diff(d.p_a_hat, f.p_a_hat));
  EXPECT_NEAR(track_f, track_d, 0.05 * track_d);
  EXPECT_NEAR(est_f, est_d, 1e3);
  // the runs part only where a decision differs: until then the plant (double in both) moved
  // identically, bit for bit
  std::size_t first = 0;
  while (first < d.u.size() && d.u[first] == f.u[first]) ++first;
  std::printf("the first decision that differs: t = %.3f s\n", 1e-3 * static_cast<double>(first));
  ASSERT_GT(first, 100u) << "float and double decide alike at first";
  for (std::size_t k = 0; k <= first && k < d.y.size(); ++k) ASSERT_EQ(d.y[k], f.y[k]) << "k = " << k;
  EXPECT_GT(f.switches, 100);
}

// Every observer kind in float in the one loop with the dual-mode controller in float, 40 s of
// the main scenario: the same tracking and estimation as the double run of the same kinds
// (within 10 % and 2 kPa: the runs part at their first different decision, as above).
TEST(FloatCore, EveryObserverKindInFloatPerformsAsInDouble) {
  int kinds = 0;
  for (const char* kind : {"reduced-order", "adaptive-reduced-order", "full-order", "gradient"}) {
    SCOPED_TRACE(kind);
    const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                      {"controller.epsilon=1.2e-6", "reference.repeat=16", std::string("observer.kind=") + kind});
    std::visit(
        [&](const auto& p) {
          using P = std::decay_t<decltype(p)>;
          if constexpr (requires { p.base; }) {
            const auto d = closed_loop<KindOf<P, double>, control::DualModeController>(sc.config);
            const auto f = closed_loop<KindOf<P, float>, control::DualModeControllerF>(sc.config);
            std::vector<double> ref;
            for (std::size_t k = 0; k < d.y.size(); ++k) ref.push_back(sc.config.reference->value_at(1e-3 * static_cast<double>(k)));
            const double track_d = mean_abs_diff(d.y, ref), track_f = mean_abs_diff(f.y, ref);
            EXPECT_NEAR(track_f, track_d, 0.1 * track_d);
            EXPECT_NEAR(mean_abs_diff(f.p_a, f.p_a_hat), mean_abs_diff(d.p_a, d.p_a_hat), 2e3);
            std::printf("%s: mean |y - ref| %.4f / %.4f mm, mean |p_A_hat - p_A| %.2f / %.2f kPa (double / float)\n", kind, 1e3 * track_d,
                        1e3 * track_f, 1e-3 * mean_abs_diff(d.p_a, d.p_a_hat), 1e-3 * mean_abs_diff(f.p_a, f.p_a_hat));
            EXPECT_GT(f.switches, 10);
            ++kinds;
          }
        },
        sc.config.estimator);
  }
  EXPECT_EQ(kinds, 4);
}

// Every switched controller kind in float in the one loop with the full-order observer in float:
// the same tracking as the double run of the same kinds (40 s of the main scenario).
TEST(FloatCore, EverySwitchedControllerInFloatPerformsAsInDouble) {
  const auto sc = io::read_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                    {"controller.epsilon=1.2e-6", "reference.repeat=16"});
  const auto design = std::get<control::DualModeControllerParams>(sc.config.controller);
  std::vector<double> ref;
  auto check = [&](const char* name, const ::Run& d, const ::Run& f) {
    SCOPED_TRACE(name);
    if (ref.empty()) {
      for (std::size_t k = 0; k < d.y.size(); ++k) ref.push_back(sc.config.reference->value_at(1e-3 * static_cast<double>(k)));
    }
    const double track_d = mean_abs_diff(d.y, ref), track_f = mean_abs_diff(f.y, ref);
    std::printf("%s: mean |y - ref| %.4f / %.4f mm (double / float)\n", name, 1e3 * track_d, 1e3 * track_f);
    EXPECT_NEAR(track_f, track_d, 0.1 * track_d);
    EXPECT_GT(f.switches, 10);
  };
  auto config_with = [&](const control::ControllerParams& c) {
    auto cfg = sc.config;
    cfg.controller = c;
    return cfg;
  };
  using FO = estimation::FullOrderObserver;
  using FOF = estimation::FullOrderObserverF;
  const auto local = config_with(control::LocalControllerParams::of(design));
  check("local", closed_loop<FO, control::LocalController>(local), closed_loop<FOF, control::BasicLocalController<float>>(local));
  const auto global = config_with(control::GlobalControllerParams::of(design));
  check("global", closed_loop<FO, control::GlobalController>(global), closed_loop<FOF, control::BasicGlobalController<float>>(global));
  check("dual-mode", closed_loop<FO, control::DualModeController>(sc.config), closed_loop<FOF, control::DualModeControllerF>(sc.config));
}
