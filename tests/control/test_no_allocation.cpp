// The real-time path allocates nothing: a replaced global operator new counts allocations over
// many controller decisions (issue: switched controllers; extended to observers later).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "epclutch/control/pd_pwm.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/estimation/observer.hpp"
#include "epclutch/estimation/velocity_filter.hpp"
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
