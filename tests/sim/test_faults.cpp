// SPDX-License-Identifier: Apache-2.0
// Fault injection and the fault monitor (issue: reliability; docs/reliability.md): every fault
// of scenarios/faults/ is latched within its stated time, the run stays finite, the loop takes
// the safe action; the healthy loop raises nothing in 150 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "epclutch/app/commands.hpp"
#include "epclutch/estimation/fault_monitor.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;
using estimation::FaultCode;

namespace {
const std::string kDir = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/faults/";

struct Case {
  const char* name;
  FaultCode code;
  double within;  // stated detection time after the fault starts [s]
};

sim::SimulationResult run(const std::string& name, const std::vector<std::string>& sets = {}) {
  const auto s = app::load_scenario(kDir + name + ".toml", sets);
  auto r = sim::simulate(s.config);
  EXPECT_EQ(r.status, Status::Ok) << name;
  return r;
}
}  // namespace

TEST(Faults, EveryInjectedFaultIsLatchedInTimeAndTheSafeActionTaken) {
  const Case cases[] = {
      {"sensor-dropout", FaultCode::SensorRange, 0.01},      {"sensor-spike", FaultCode::SensorRate, 0.06},
      {"sensor-stuck", FaultCode::SensorStuck, 0.06},         {"sensor-drift", FaultCode::ModelResidual, 2.5},
      {"triple-noise", FaultCode::SensorNoise, 0.6},          {"supply-valve-stuck-open", FaultCode::ModelResidual, 1.0},
      {"supply-valve-stuck-closed", FaultCode::ModelResidual, 1.5}, {"exhaust-valve-stuck-open", FaultCode::ModelResidual, 1.5},
      {"exhaust-valve-stuck-closed", FaultCode::ModelResidual, 1.5}, {"supply-6-bar", FaultCode::ModelResidual, 1.5},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const auto s = app::load_scenario(kDir + std::string(c.name) + ".toml");
    const auto r = sim::simulate(s.config);
    ASSERT_EQ(r.status, Status::Ok);
    EXPECT_EQ(r.fault, static_cast<int>(c.code)) << estimation::fault_name(static_cast<FaultCode>(r.fault));
    EXPECT_GE(r.fault_time, s.config.faults.start);
    EXPECT_LE(r.fault_time - s.config.faults.start, c.within);
    // finite values everywhere (a dropped-out reading is NaN by design and rejected by the observer)
    for (std::size_t i = 0; i < r.trace.names.size(); ++i) {
      if (r.trace.names[i] == "y_meas_m" && std::string(c.name) == "sensor-dropout") continue;
      for (double v : r.trace.columns[i]) ASSERT_TRUE(std::isfinite(v)) << r.trace.names[i];
    }
    // the fault column and, from the latch on, the safe action
    const auto& t = *r.trace.column("t_s");
    const auto& f = *r.trace.column("fault");
    const auto& us = *r.trace.column("u_supply");
    const auto& ue = *r.trace.column("u_exhaust");
    const double vent = s.config.faults.safe_action == sim::SafeAction::Vent ? 1.0 : 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < r.fault_time - 1e-9) {
        ASSERT_EQ(f[k], 0.0) << "t = " << t[k];
      } else {
        ASSERT_EQ(f[k], static_cast<double>(r.fault)) << "t = " << t[k];
        ASSERT_EQ(us[k], 0.0);
        ASSERT_EQ(ue[k], vent);
      }
    }
  }
}

TEST(Faults, TheHealthyLoopRaisesNothingInTenMinutes) {
  for (int seed : {1, 2, 3, 4}) {
    const auto r = run("none", {"reference.repeat=60", "simulation.seed=" + std::to_string(seed)});
    EXPECT_EQ(r.fault, 0) << "seed " << seed << ": " << estimation::fault_name(static_cast<FaultCode>(r.fault)) << " at " << r.fault_time;
  }
}

TEST(Faults, VentingEngagesThePullTypeClutch) {
  // exhaust-valve-stuck-closed vents as its safe action: the exhaust is stuck, so the piston
  // stays up; the same fault with the supply failing instead shows the vent bringing it down
  const auto r = run("supply-valve-stuck-closed", {"faults.safe_action=\"vent\""});
  ASSERT_GT(r.fault, 0);
  EXPECT_LT(r.trace.columns[static_cast<std::size_t>(std::find(r.trace.names.begin(), r.trace.names.end(), "y_m") - r.trace.names.begin())].back(), 0.5e-3);
}

TEST(Faults, TheFaultsTableIsWrittenBackAndReadAgain) {
  const auto s = app::load_scenario(kDir + "sensor-spike.toml", {"faults.spike_m=0.004", "faults.safe_action=\"vent\""});
  std::ostringstream out;
  io::write_scenario(out, s);
  const auto again = app::parse_scenario(out.str(), "again.toml");
  EXPECT_TRUE(again.config.faults.enabled);
  EXPECT_EQ(again.config.faults.sensor, sim::SensorFault::Spike);
  EXPECT_DOUBLE_EQ(again.config.faults.spike, 0.004);
  EXPECT_EQ(again.config.faults.safe_action, sim::SafeAction::Vent);
  EXPECT_DOUBLE_EQ(again.config.faults.start, 2.0);
}

TEST(FaultMonitor, ChecksOneByOne) {
  estimation::FaultMonitorParams p;
  const ValveCommand shut{0.0, 0.0};
  const double nan = std::nan("");
  {  // three readings outside the range in a row
    estimation::FaultMonitor m(p);
    EXPECT_EQ(m.update(0.005, shut, 1e5, nan), FaultCode::None);
    EXPECT_EQ(m.update(nan, shut, 1e5, nan), FaultCode::None);
    EXPECT_EQ(m.update(nan, shut, 1e5, nan), FaultCode::None);
    EXPECT_EQ(m.update(0.030, shut, 1e5, nan), FaultCode::SensorRange);
    EXPECT_EQ(m.update(0.005, shut, 1e5, nan), FaultCode::SensorRange);  // latched
  }
  {  // one jump is noise, two within 100 samples a spiking sensor
    estimation::FaultMonitor m(p);
    double y = 0.005;
    for (int k = 0; k < 10; ++k) m.update(y += 1e-5, shut, 2e5, nan);
    EXPECT_EQ(m.update(y + 3e-3, shut, 2e5, nan), FaultCode::None);
    EXPECT_EQ(m.update(y, shut, 2e5, nan), FaultCode::SensorRate);
  }
  {  // bit-identical readings
    estimation::FaultMonitor m(p);
    FaultCode c = FaultCode::None;
    for (int k = 0; k < 60 && c == FaultCode::None; ++k) c = m.update(0.004, shut, 2e5, nan);
    EXPECT_EQ(c, FaultCode::SensorStuck);
    EXPECT_EQ(m.fault_sample(), 51);
  }
  {  // the supply held open alone for 0.3 s without the piston rising
    estimation::FaultMonitor m(p);
    FaultCode c = FaultCode::None;
    for (int k = 0; k < 400 && c == FaultCode::None; ++k) c = m.update(0.005 + 1e-7 * (k % 2), {1.0, 0.0}, 3e5, nan);
    EXPECT_EQ(c, FaultCode::ValveNoResponse);
  }
}

// The estimators beyond the thesis under every injected fault: the run goes to the end without
// numerical trouble (a Kalman filter whose model moves while the readings do not must not
// diverge), the sensor faults are latched as with the thesis's observer, the valve and supply
// faults within 4 s (EKF and the filtered observer); the Kalman filters explain a 6-bar supply by
// their load and friction estimates and do not latch it (docs/reliability.md); the healthy loop
// raises nothing.
TEST(Faults, TheNewEstimatorsRunEveryFaultToTheEnd) {
  const Case sensor[] = {{"sensor-dropout", FaultCode::SensorRange, 0.01}, {"sensor-spike", FaultCode::SensorRate, 0.06},
                         {"sensor-stuck", FaultCode::SensorStuck, 0.06},   {"triple-noise", FaultCode::SensorNoise, 0.6}};
  const char* others[] = {"sensor-drift", "supply-valve-stuck-open", "supply-valve-stuck-closed", "exhaust-valve-stuck-open",
                          "exhaust-valve-stuck-closed", "supply-6-bar"};
  for (const char* kind : {"ekf", "ukf", "full-order-filtered"}) {
    const std::string set = std::string("observer.kind=\"") + kind + "\"";
    for (const auto& c : sensor) {
      SCOPED_TRACE(std::string(kind) + " " + c.name);
      const auto r = run(c.name, {set});
      EXPECT_EQ(r.fault, static_cast<int>(c.code));
      EXPECT_LE(r.fault_time - 2.0, c.within);
    }
    for (const char* name : others) {
      SCOPED_TRACE(std::string(kind) + " " + name);
      const auto r = run(name, {set});
      // the UKF is checked for running to the end only: it latches some of these (docs/reliability.md)
      if (std::string(kind) == "ukf" || (std::string(name) == "supply-6-bar" && std::string(kind) != "full-order-filtered")) continue;
      EXPECT_GT(r.fault, 0);
      EXPECT_LE(r.fault_time - 2.0, 4.0);
    }
    const auto healthy = run("none", {set, "reference.repeat=60"});
    EXPECT_EQ(healthy.fault, 0) << kind << ": " << estimation::fault_name(static_cast<FaultCode>(healthy.fault));
  }
}
