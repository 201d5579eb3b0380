// SPDX-License-Identifier: Apache-2.0
#pragma once
// Configurations of every estimator kind and every controller kind on the main scenario, for the
// tests that run each pair (the allocation test, the batch test).
#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/controllers.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::kinds_fixture {

// The main scenario with the estimator of the given kind ("none": full-state feedback from the
// sensors with a pressure sensor); epsilon as the analysis gives it (1.2e-6), not "auto": the
// analysis takes about a second.
inline sim::SimulationConfig main_with(const std::string& estimator) {
  const std::string main_scenario = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml";
  if (estimator != "none") {
    return app::load_scenario(main_scenario, {"observer.kind=\"" + estimator + "\"", "controller.epsilon=1.2e-6"}).config;
  }
  // the file's [observer] keys belong to the observers: the sensors' parameters by hand
  auto c = app::load_scenario(main_scenario, {"observer.kind=\"true-state\"", "controller.epsilon=1.2e-6", "sensors.pressure=true"}).config;
  estimation::SensorFeedbackParams sf;
  sf.initial_position = c.plant.initial_position;
  sf.velocity = true;
  sf.sample_period = c.sensors.sample_period;
  sf.volume = std::get<estimation::TrueStateParams>(c.estimator).volume;
  c.estimator = sf;
  return c;
}

// Every controller kind's parameters, in the order of the variant: none, recorded commands (a
// square wave) for open loop, the switched ones from the main scenario, the PD-PWM baseline's tuning,
// the predictive one of the main job.
inline std::vector<control::ControllerParams> every_controller() {
  std::vector<control::ControllerParams> out;
  const std::string dir = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/";
  const auto dm = std::get<control::DualModeControllerParams>(
      app::load_scenario(dir + "thesis-ch6-observer-dual-mode.toml", {"controller.epsilon=1.2e-6"}).config.controller);
  out.emplace_back(control::NoControllerParams{});
  control::OpenLoopParams ol;
  ol.commands.period = 1e-3;
  for (int k = 0; k < 20000; ++k) {
    ol.commands.times.push_back(k * 1e-3);
    ol.commands.duties.push_back(ValveCommand::from_switched((k / 300) % 2 == 0 ? 1 : -1));
  }
  out.emplace_back(ol);
  out.emplace_back(control::LocalControllerParams::of(dm));
  out.emplace_back(control::GlobalControllerParams::of(dm));
  out.emplace_back(dm);
  out.push_back(app::load_scenario(dir + "thesis-ch4-pd-pwm.toml").config.controller);
  out.push_back(app::load_scenario(dir + "epclutch-predictive-observer.toml").config.controller);
  return out;
}


}  // namespace epclutch::kinds_fixture
