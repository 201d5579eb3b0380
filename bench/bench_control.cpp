// SPDX-License-Identifier: Apache-2.0
// Controller benchmarks.
//  - BM_Decision/<kind>: one decision of the local, global and dual-mode controllers (dual-mode:
//    backstepping coordinates, V1, the epsilon test and the switching surface s), and the PD-PWM.
//  - BM_AttractionLevel/<threads>: epsilon = "auto", the attraction analysis of the prototype's
//    dual-mode controller (10 400 rays and 8 Nelder-Mead refinements) on 1 and 2 threads.
//  - BM_FullStateFeedback150s: the 150 s clutch-sequence run (60 sequences) with full-state
//    feedback, dual-mode controller with the relaxed epsilon, pre-prototype plant and valves;
//    counter realtime_factor (simulation loop, one core).

#include <benchmark/benchmark.h>

#include <cmath>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/analysis.hpp"
#include "epclutch/control/pd_pwm.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/control/controllers.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {

template <class Controller>
void decisions(benchmark::State& state, const Controller& c) {
  ControlInput in;
  in.reference = 5e-3;
  StateEstimate& e = in.estimate;
  int i = 0;
  for (auto _ : state) {
    e.y = 5e-3 + 1e-3 * ((i & 255) - 128) / 128.0;  // varying states, both modes
    e.v = 1e-3 * ((i & 63) - 32);
    e.x3 = 75.0 + ((i & 127) - 64) * 0.05;
    benchmark::DoNotOptimize(c.decide(in));
    ++i;
  }
}

void BM_Decision(benchmark::State& state) {
  auto p = *control::controller_preset("pre-prototype");
  p.epsilon = 10.0;
  p.deadband = 0.0;  // measure the whole decision every time
  switch (state.range(0)) {
    case 0: decisions(state, control::LocalController(control::LocalControllerParams::of(p))); break;
    case 1: decisions(state, control::GlobalController(control::GlobalControllerParams::of(p))); break;
    default: decisions(state, control::DualModeController(control::DualModeControllerParams::of(p))); break;
  }
}
BENCHMARK(BM_Decision)->Arg(0)->Arg(1)->Arg(2)->ArgName("kind(0=local,1=global,2=dual)");

void BM_PdPwmDecision(benchmark::State& state) {
  control::PdPwmController c({});
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.decide(5e-3 + 1e-3 * ((i & 255) - 128) / 128.0, 5e-3));
    ++i;
  }
}
BENCHMARK(BM_PdPwmDecision);

void BM_AttractionLevel(benchmark::State& state) {
  const auto p = *control::controller_preset("prototype");
  long evaluations = 0;
  for (auto _ : state) {
    const auto r = control::attraction_level(p, 0.0, 0.025, static_cast<int>(state.range(0)));
    evaluations = r.evaluations;
    benchmark::DoNotOptimize(r.epsilon);
  }
  state.counters["evaluations"] = static_cast<double>(evaluations);
}
BENCHMARK(BM_AttractionLevel)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FullStateFeedback150s(benchmark::State& state) {
  auto s = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch4-dual-mode-pre-prototype-relaxed.toml",
                             {"reference.repeat=60"});
  for (auto _ : state) {
    const auto r = sim::simulate(s.config);
    benchmark::DoNotOptimize(r.trace.rows());
    state.counters["realtime_factor"] = s.config.duration / r.wall_time;
  }
}
BENCHMARK(BM_FullStateFeedback150s)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
