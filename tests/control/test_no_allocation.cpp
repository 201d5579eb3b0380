// The real-time path allocates nothing: a replaced global operator new counts allocations over
// many controller decisions (issue: switched controllers; extended to observers later).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "epclutch/control/pd_pwm.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/estimation/observer.hpp"
#include "epclutch/estimation/velocity_filter.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/closed_loop.hpp"
#include "epclutch/sim/simulation.hpp"
#include "epclutch/plant/presets.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace epclutch;
using namespace epclutch::control;

TEST(NoAllocation, ControllerDecisionsAndVelocityFilter) {
  std::vector<SwitchedController> ctrls;
  for (SwitchedKind k : {SwitchedKind::Local, SwitchedKind::Global, SwitchedKind::DualMode}) {
    auto p = *controller_preset("pre-prototype");
    p.kind = k;
    p.epsilon = 1e-2;
    ctrls.emplace_back(p);
  }
  PdPwmController pd({});
  estimation::VelocityFilter vf(40.0, 1e-3);
  int sum = 0;
  const long before = g_allocations.load();
  for (int i = 0; i < 10000; ++i) {
    StateEstimate e;
    e.y = 5e-3 + 1e-3 * std::sin(i * 1e-3);
    e.v = vf.update(e.y);
    e.x3 = 80.0 + std::cos(i * 1e-2);
    for (const auto& c : ctrls) sum += c.decide(e, 5e-3).u;
    sum += static_cast<int>(pd.decide(e.y, 5e-3).mode);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_NE(sum, 0);
}

TEST(NoAllocation, ObserverUpdatesOfEveryKind) {
  std::vector<estimation::Observer> observers;
  for (auto k : {estimation::ObserverKind::ReducedOrder, estimation::ObserverKind::AdaptiveReducedOrder,
                 estimation::ObserverKind::FullOrder, estimation::ObserverKind::Gradient}) {
    estimation::ObserverParams p;
    p.kind = k;
    p.model = *plant::plant_preset("thesis-ch5");
    p.theta0 = {10, 10, 0, 0};
    observers.emplace_back(p);
  }
  double sum = 0.0;
  const long before = g_allocations.load();
  for (int i = 0; i < 10000; ++i) {
    Measurement m;
    m.y = 5e-3 + 4e-3 * std::sin(i * 1e-2);
    for (auto& o : observers) {
      o.update(m, ValveCommand::from_switched((i / 20) % 3 - 1));
      sum += o.estimate().x3;
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// The closed loop of Chapter 6 at 1 kHz, every controller with every observer: sense, observe,
// decide, actuate, integrate ten plant steps. The parts are built from the main scenario's
// configuration (construction may allocate); the 10 000 samples may not.
TEST(NoAllocation, ClosedLoopEveryControllerWithEveryObserver) {
  const std::string main_scenario = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml";
  const auto pd_params = io::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch4-pd-pwm.toml").config.pd_pwm;
  int runs = 0;
  for (const char* observer : {"reduced-order", "adaptive-reduced-order", "full-order", "gradient"}) {
    for (const char* controller : {"local", "global", "dual-mode", "pd-pwm"}) {
      SCOPED_TRACE(std::string(observer) + " + " + controller);
      // epsilon as the analysis gives it (1.2e-6), not "auto": the analysis takes about a second
      const auto sc = io::load_scenario(main_scenario, {std::string("observer.kind=\"") + observer + "\"", "controller.epsilon=1.2e-6"});
      const auto& c = sc.config;
      auto switched_params = c.switched;
      const std::string ck = controller;
      switched_params.kind = ck == "local" ? SwitchedKind::Local : ck == "global" ? SwitchedKind::Global : SwitchedKind::DualMode;
      const bool use_pd = ck == "pd-pwm";
      sim::ClosedLoop<estimation::Observer, SwitchedController> loop_switched(c, SwitchedController(switched_params));
      sim::ClosedLoop<estimation::Observer, PdPwmController> loop_pd(c, PdPwmController(pd_params));
      long moves = 0;
      const long before = g_allocations.load();
      for (long k = 0; k < 10000; ++k) {
        const double ref = c.reference->value_at(static_cast<double>(k) * c.sensors.sample_period);
        ControlDecision d;
        ASSERT_EQ(use_pd ? loop_pd.sample(ref, &d) : loop_switched.sample(ref, &d), Status::Ok);
        moves += d.u != 0 || d.duties.supply > 0.0 || d.duties.exhaust > 0.0;
      }
      EXPECT_EQ(g_allocations.load() - before, 0);
      EXPECT_GT(moves, 100);  // the loop really actuated
      ++runs;
    }
  }
  EXPECT_EQ(runs, 16);
}
