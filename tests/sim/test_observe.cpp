// SPDX-License-Identifier: Apache-2.0
// observe and simulate run the same estimator and record it at the same instant: over the log of a
// simulate run, observe's estimate columns equal simulate's row for row (the estimates at t_k,
// before the update with sample k).
#include <gtest/gtest.h>

#include <string>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/log_world.hpp"
#include "epclutch/sim/loop.hpp"
#include "epclutch/sim/observe.hpp"

using namespace epclutch;

namespace {
const std::string kSrc = EPCLUTCH_SOURCE_DIR;
}

TEST(Observe, AgreesWithSimulateRowForRowOnTheSameLogWithTheSameEstimator) {
  for (const char* kind : {"full-order", "ekf", "gradient"}) {
    SCOPED_TRACE(kind);
    const auto s = app::load_scenario(kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                      {"reference.repeat=1", std::string("observer.kind=") + kind, "controller.epsilon=1.2e-6"});
    const auto observer = estimation::as_observer(s.config.estimator);
    ASSERT_TRUE(observer.has_value());
    const auto sim_run = app::run_checked(s);
    const auto& tr = sim_run.trace;
    const Log log = app::log_from_columns(tr.names, tr.columns, "simulate trace");
    const auto obs = sim::observe(*observer, log);
    ASSERT_EQ(obs.status, Status::Ok);
    ASSERT_EQ(obs.trace.rows(), tr.rows());
    int compared = 0;
    for (const char* column : {"y_hat_m", "v_hat_m_s", "p_a_hat_pa", "theta_hat_1", "d_hat"}) {
      const auto* a = tr.column(column);
      const auto* b = obs.trace.column(column);
      if (a == nullptr && b == nullptr) continue;
      ASSERT_NE(a, nullptr) << column;
      ASSERT_NE(b, nullptr) << column;
      long same = 0;
      for (std::size_t k = 0; k < a->size(); ++k) same += (*a)[k] == (*b)[k];
      EXPECT_EQ(same, static_cast<long>(a->size())) << column << ": rows equal";
      ++compared;
    }
    EXPECT_GE(compared, 4);
  }
}

// observe is the one loop over a log-driven world: its columns are trace_columns' for that world
// (the reading and what the log validates with, the log's commands, no mode, the estimator's,
// the adaptation flag), its rows the log's, and an empty log gives the columns without rows.
TEST(Observe, RunsTheOneLoopOverALogDrivenWorld) {
  const auto s = app::load_scenario(kSrc + "/scenarios/thesis-ch6-observer-dual-mode.toml", {"reference.repeat=1", "observer.kind=full-order"});
  const auto observer = estimation::as_observer(s.config.estimator);
  ASSERT_TRUE(observer.has_value());
  const auto sim_run = app::run_checked(s);
  Log log = app::log_from_columns(sim_run.trace.names, sim_run.trace.columns, "simulate trace");
  const auto obs = sim::observe(*observer, log);
  ASSERT_EQ(obs.status, Status::Ok);

  const auto& q = std::get<estimation::FullOrderObserverParams>(*observer);
  const KindOf<estimation::FullOrderObserverParams> est(q);
  const char* names[sim::kMaxTraceColumns] = {};
  const int n = sim::trace_columns(sim::LogWorld(log), false, est, names, nullptr);
  ASSERT_EQ(obs.trace.names.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) EXPECT_EQ(obs.trace.names[static_cast<std::size_t>(i)], names[i]);
  EXPECT_EQ(obs.trace.column("mode"), nullptr);
  ASSERT_NE(obs.trace.column("adapting"), nullptr);
  ASSERT_NE(obs.trace.column("p_a_pa"), nullptr);
  EXPECT_EQ(*obs.trace.column("y_meas_m"), log.y);
  EXPECT_EQ(*obs.trace.column("t_s"), log.t);
  EXPECT_EQ(*obs.trace.column("p_a_pa"), log.p_a);
  const auto& us = *obs.trace.column("u_supply");
  for (std::size_t k = 0; k < log.u.size(); ++k) ASSERT_EQ(us[k], log.u[k].supply) << k;
  double adapted = 0.0;
  for (double a : *obs.trace.column("adapting")) adapted += a;
  EXPECT_GT(adapted, 0.0) << "the full-order observer adapts somewhere on a clutch sequence";

  Log empty;
  const auto none = sim::observe(*observer, empty);
  EXPECT_EQ(none.status, Status::Ok);
  EXPECT_EQ(none.trace.rows(), 0u);
  EXPECT_EQ(none.trace.names.front(), "t_s");
}
