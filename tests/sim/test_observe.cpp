// observe and simulate run the same estimator and record it at the same instant: over the log of a
// simulate run, observe's estimate columns equal simulate's row for row (the estimates at t_k,
// before the update with sample k).
#include <gtest/gtest.h>

#include <string>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"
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
