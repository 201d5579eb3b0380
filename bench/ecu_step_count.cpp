// SPDX-License-Identifier: Apache-2.0
// Runs N ECU steps (full-order observer update + dual-mode decision, the main scenario's
// settings; with the argument `predictive`, the predictive decision of
// epclutch-predictive-observer.toml; with `ekf` or `ukf`, that filter's update in place of the
// observer's with the dual-mode decision) on a recorded measurement sequence, for callgrind's
// instruction count:
//   valgrind --tool=callgrind --callgrind-out-file=/dev/null build/release/bench/ecu_step_count 1000
//   valgrind --tool=callgrind --callgrind-out-file=/dev/null build/release/bench/ecu_step_count 11000
// (instructions per step = difference of the two totals / 10000; tools/callgrind_step.sh does it).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/ecu.hpp"
#include "epclutch/sim/simulation.hpp"

namespace {
template <class Controller, class Observer = epclutch::estimation::FullOrderObserver>
double steps(const epclutch::io::Scenario& sc, long n) {
  using namespace epclutch;
  // the measurements of a closed-loop run (15 s), replayed to the ECU step in a loop
  const auto run = sim::simulate(sc.config);
  const auto& y = *run.trace.column("y_meas_m");
  const auto& ref = *run.trace.column("ref_m");
  // the ECU's stages (sim/ecu.hpp), as on the target
  sim::Ecu<Observer, Controller> ecu(std::get<typename Observer::Params>(sc.config.estimator),
                                                         std::get<typename Controller::Params>(sc.config.controller),
                                                         sim::Supervision{}, sc.config.plant.initial_position);
  double sum = 0.0;
  for (long k = 0; k < n; ++k) {
    const std::size_t i = static_cast<std::size_t>(k) % y.size();
    Measurement m;
    m.t = static_cast<double>(k) * 1e-3;
    m.y = y[i];
    const ControlDecision d = ecu.step(m, ref[i]);
    sum += d.duties.supply - d.duties.exhaust;
  }
  return sum;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace epclutch;
  const long n = argc > 1 ? std::atol(argv[1]) : 10000;
  const std::string kind = argc > 2 ? argv[2] : "dual-mode";
  const bool predictive = kind == "predictive";
  std::vector<std::string> sets{"reference.repeat=6"};
  if (kind == "ekf" || kind == "ukf") sets.push_back("observer.kind=\"" + kind + "\"");
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + (predictive ? "/scenarios/epclutch-predictive-observer.toml"
                                                                                    : "/scenarios/thesis-ch6-observer-dual-mode.toml"),
                                    sets);
  double sum = 0.0;
  if (predictive) {
    sum = steps<control::PredictiveController>(sc, n);
  } else if (kind == "ekf") {
    sum = steps<control::DualModeController, estimation::ExtendedKalmanFilter>(sc, n);
  } else if (kind == "ukf") {
    sum = steps<control::DualModeController, estimation::UnscentedKalmanFilter>(sc, n);
  } else {
    sum = steps<control::DualModeController>(sc, n);
  }
  std::printf("%ld steps, checksum %.6g\n", n, sum);
  return 0;
}
