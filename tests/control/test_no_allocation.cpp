// SPDX-License-Identifier: Apache-2.0
// The real-time path allocates nothing: a replaced global operator new counts allocations over
// many controller decisions (issue: switched controllers; extended to observers later).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/pd_pwm.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/estimation/estimators.hpp"
#include "epclutch/estimation/velocity_filter.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/batch.hpp"
#include "epclutch/sim/loop.hpp"
#include "epclutch/sim/simulation.hpp"
#include "epclutch/plant/presets.hpp"
#include "../sim/kinds_fixture.hpp"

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
using epclutch::kinds_fixture::every_controller;
using epclutch::kinds_fixture::main_with;

namespace {
//! An estimate along a slow sine, for the controllers alone.
ControlInput input_at(int i, estimation::VelocityFilter& vf) {
  ControlInput in;
  in.estimate.y = 5e-3 + 1e-3 * std::sin(i * 1e-3);
  in.estimate.v = vf.update(in.estimate.y);
  in.estimate.x3 = 80.0 + std::cos(i * 1e-2);
  in.y_measured = in.estimate.y;
  in.reference = 5e-3;
  return in;
}
}  // namespace

TEST(NoAllocation, ControllerDecisionsAndVelocityFilter) {
  auto p = *controller_preset("pre-prototype");
  p.epsilon = 1e-2;
  const LocalController local(LocalControllerParams::of(p));
  const GlobalController global(GlobalControllerParams::of(p));
  const DualModeController dual(DualModeControllerParams::of(p));
  PdPwmController pd({});
  estimation::VelocityFilter vf(40.0, 1e-3);
  int sum = 0;
  const long before = g_allocations.load();
  for (int i = 0; i < 10000; ++i) {
    const ControlInput in = input_at(i, vf);
    sum += local.decide(in).u + global.decide(in).u + dual.decide(in).u;
    sum += static_cast<int>(pd.decide(in).mode);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_NE(sum, 0);
}

namespace {
// 10 000 samples of the one loop (sense, estimate, decide, supervise, observe, actuate,
// integrate), with the trace recorder or none; construction may allocate, the samples may not.
template <class Recorder, class EP, class CP>
void no_allocation_in_the_loop(const sim::SimulationConfig& c, const EP& ep, const CP& cp, long& moves) {
  sim::Trace trace;
  Recorder rec = [&] {
    if constexpr (std::is_same_v<Recorder, sim::TraceRecorder>) {
      return sim::TraceRecorder(trace);
    } else {
      return sim::NoRecorder{};
    }
  }();
  sim::Loop<KindOf<EP>, KindOf<CP>, Recorder> loop(c, ep, cp, rec);
  const long before = g_allocations.load();
  for (long k = 0; k < 10000; ++k) {
    ASSERT_TRUE(loop.step()) << status_name(loop.failure().status) << " at " << loop.failure().time;
    const ControlDecision& d = loop.last_decision();
    moves += d.u != 0 || d.duties.supply > 0.0 || d.duties.exhaust > 0.0;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}
}  // namespace

TEST(NoAllocation, ObserverUpdatesOfEveryKind) {
  const auto c = main_with("full-order");
  double sum = 0.0;
  for (const char* kind : {"reduced-order", "adaptive-reduced-order", "full-order", "gradient", "full-order-filtered", "ekf", "ukf"}) {
    const auto ep = main_with(kind).estimator;
    std::visit(
        [&](const auto& p) {
          if constexpr (requires { p.base; }) {
            KindOf<std::decay_t<decltype(p)>> o(p);
            const long before = g_allocations.load();
            for (int i = 0; i < 10000; ++i) {
              Measurement m;
              m.y = 5e-3 + 4e-3 * std::sin(i * 1e-2);
              o.update(m, ValveCommand::from_switched((i / 20) % 3 - 1));
              sum += o.estimate().x3;
            }
            EXPECT_EQ(g_allocations.load() - before, 0) << kind;
          }
        },
        ep);
  }
  EXPECT_TRUE(std::isfinite(sum));
}

// The closed loop of Chapter 6 at 1 kHz, every controller with every estimator, through the
// loop the product runs.
TEST(NoAllocation, TheLoopWithEveryControllerAndEveryEstimator) {
  const auto controllers = every_controller();
  // every kind of the variant, each once
  ASSERT_EQ(controllers.size(), kind_names<ControllerParams>().size());
  for (std::size_t i = 0; i < controllers.size(); ++i) EXPECT_EQ(controllers[i].index(), i) << kind_name(controllers[i]);
  int runs = 0;
  for (auto estimator : kind_names<estimation::EstimatorParams>()) {
    const auto c = main_with(std::string(estimator));
    for (const auto& controller : controllers) {
      SCOPED_TRACE(std::string(estimator) + " + " + std::string(kind_name(controller)));
      long moves = 0;
      std::visit([&](const auto& ep, const auto& cp) { no_allocation_in_the_loop<sim::NoRecorder>(c, ep, cp, moves); }, c.estimator,
                 controller);
      std::visit([&](const auto& ep, const auto& cp) { no_allocation_in_the_loop<sim::TraceRecorder>(c, ep, cp, moves); }, c.estimator,
                 controller);
      if (!std::holds_alternative<NoControllerParams>(controller)) {
        EXPECT_GT(moves, 100) << "the loop really actuated";
      }
      ++runs;
    }
  }
  EXPECT_EQ(runs, 63);
}

// The batched loop (three clutches in lockstep, their plants one BatchPlant), every controller
// with every estimator: construction may allocate, the samples may not.
TEST(NoAllocation, TheBatchedLoopWithEveryControllerAndEveryEstimator) {
  const auto controllers = every_controller();
  int runs = 0;
  for (auto estimator : kind_names<estimation::EstimatorParams>()) {
    const auto base = main_with(std::string(estimator));
    for (const auto& controller : controllers) {
      SCOPED_TRACE(std::string(estimator) + " + " + std::string(kind_name(controller)));
      std::vector<sim::SimulationConfig> cs(3, base);
      for (std::size_t i = 0; i < cs.size(); ++i) {
        cs[i].controller = controller;
        cs[i].seed = 1 + i;
        cs[i].plant.load.theta[0] *= 0.9 + 0.1 * static_cast<double>(i);
      }
      std::visit(
          [&](const auto& ep, const auto& cp) {
            using E = KindOf<std::decay_t<decltype(ep)>>;
            using C = KindOf<std::decay_t<decltype(cp)>>;
            std::vector<sim::Trace> traces(cs.size());
            std::vector<sim::TraceRecorder> recs;
            for (auto& t : traces) recs.emplace_back(t, true);
            std::vector<sim::TraceRecorder*> rec_of;
            for (auto& r : recs) rec_of.push_back(&r);
            sim::BatchLoop<E, C, sim::TraceRecorder> batch(cs, rec_of);
            const long before = g_allocations.load();
            for (int k = 0; k < 3000; ++k) ASSERT_TRUE(batch.step());
            EXPECT_EQ(g_allocations.load() - before, 0);
            for (int i = 0; i < batch.lanes(); ++i) EXPECT_EQ(batch.lane(i).failure().status, Status::Ok);
          },
          cs[0].estimator, controller);
      ++runs;
    }
  }
  EXPECT_EQ(runs, 63);
}
