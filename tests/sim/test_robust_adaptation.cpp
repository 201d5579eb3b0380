// SPDX-License-Identifier: Apache-2.0
// Robust adaptation (issue: reliability): ten minutes without excitation must leave the load
// weights and the viscous friction of the full-order observer in a physically plausible set.
// The set: each theta_hat_i within [0.5, 2] x its start and D_hat within [0.5, 2] x its start
// (a load curve within a factor two of the one the observer started from; docs/reliability.md).
// The hard projection bounds (AdaptationBounds) are wider; this is what the freeze rule of 5.3.3
// and the projection achieve together.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {

struct Range {
  double lo = 1e300, hi = -1e300;
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

void run_without_excitation(double ref, double max_theta_drift, double max_d_drift) {
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                    {"reference.kind=\"steps\"", "reference.steps=[[0.0, " + std::to_string(ref) + "]]",
                                     "reference.length_s=600", "reference.repeat=1", "controller.epsilon=1.2e-6"});
  ASSERT_DOUBLE_EQ(sc.config.duration, 600.0);
  const auto r = sim::simulate(sc.config);
  ASSERT_EQ(r.status, Status::Ok);
  const auto& obs = std::get<estimation::FullOrderObserverParams>(sc.config.estimator);
  const auto& t1 = *r.trace.column("theta_hat_1");
  const auto& t2 = *r.trace.column("theta_hat_2");
  const auto& d = *r.trace.column("d_hat");
  Range a, b, c;
  for (std::size_t k = 0; k < t1.size(); ++k) {
    a.add(t1[k]);
    b.add(t2[k]);
    c.add(d[k]);
  }
  EXPECT_GE(a.lo, 0.5 * obs.theta0[0]);
  EXPECT_LE(a.hi, 2.0 * obs.theta0[0]);
  EXPECT_GE(b.lo, 0.5 * obs.theta0[1]);
  EXPECT_LE(b.hi, 2.0 * obs.theta0[1]);
  EXPECT_GE(c.lo, 0.5 * obs.d0);
  EXPECT_LE(c.hi, 2.0 * obs.d0);
  // and how far they actually went
  EXPECT_LE(std::max(a.hi - obs.theta0[0], obs.theta0[0] - a.lo), max_theta_drift * obs.theta0[0]);
  EXPECT_LE(std::max(c.hi - obs.d0, obs.d0 - c.lo), max_d_drift * obs.d0);
  std::printf("ref %.1f mm, 600 s: theta_hat_1 in [%.3f, %.3f], theta_hat_2 in [%.3f, %.3f], D_hat in [%.0f, %.0f]\n", 1e3 * ref, a.lo,
              a.hi, b.lo, b.hi, c.lo, c.hi);
}

}  // namespace

// The piston at rest at the end stop, valves shut, ten minutes of production noise: the freeze
// rule keeps the adaptation off almost always (measured: theta within 0.3 %, D within 3.3 %).
TEST(RobustAdaptation, TenMinutesOfNoiseAtRest) { run_without_excitation(0.0, 0.01, 0.05); }

// A reference held at 5 mm for ten minutes: the controller keeps the piston there, the noise
// and the deadband's small corrections are all the excitation (measured: theta_1 within 30 %).
TEST(RobustAdaptation, TenMinutesOfANonExcitingReference) { run_without_excitation(0.005, 0.5, 0.2); }

// Determinism: the same scenario and seed give the same trace bytes, whatever the number of
// threads formatting it (1 to 8), and again on a second run.
TEST(Determinism, TraceBytesDoNotDependOnTheThreadCount) {
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                    {"reference.repeat=12", "controller.epsilon=1.2e-6"});
  const auto a = sim::simulate(sc.config), b = sim::simulate(sc.config);
  ASSERT_GT(a.trace.rows(), 20000u);  // long enough to be split into blocks
  std::ostringstream ref;
  io::write_trace_csv(ref, a.trace, 1);
  for (unsigned threads : {2u, 3u, 4u, 8u}) {
    std::ostringstream s;
    io::write_trace_csv(s, b.trace, threads);
    EXPECT_TRUE(s.str() == ref.str()) << threads << " threads";
  }
}
