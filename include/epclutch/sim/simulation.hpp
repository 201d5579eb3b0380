// SPDX-License-Identifier: Apache-2.0
#pragma once
//! A simulation: its configuration and result; the run is the one staged loop of loop.hpp over
//! the configuration's estimator and controller kinds, visited once per run.

#include <array>
#include <cstdint>
#include <limits>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "epclutch/control/controllers.hpp"
#include "epclutch/estimation/estimators.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/sensors.hpp"
#include "epclutch/plant/valves.hpp"
#include "epclutch/sim/faults.hpp"
#include "epclutch/sim/recorder.hpp"
#include "epclutch/sim/reference.hpp"

namespace epclutch::sim {

using CommandSchedule = control::CommandSchedule;

//! Settings of the metrics (CONTRACT.md [metrics]) and the requirement every reference step is
//! judged against ([requirements]); the defaults are the requirement of 2.2.1: an engagement step
//! reaches its band within 0.1 s and ends (its last 100 ms) under the engagement tolerance.
struct MetricsSettings {
  double engage_zone_low = 3e-3;       //!< lower end of the engagement zone [m]
  double engage_zone_high = 8e-3;      //!< upper end [m]
  double tolerance_engage = 2e-4;      //!< position tolerance inside the zone [m] (2.2.1)
  double tolerance_other = 5e-4;       //!< position tolerance elsewhere [m]

  static constexpr double kNone = std::numeric_limits<double>::infinity();  //!< no bound
  static constexpr int kMaxReachSizes = 8;
  double reach_time = 0.1;             //!< a step reaches its band this soon [s] (2.2.1)
  //! reach times by step size: (least |to - from| [m], reach time [s]), sizes increasing; a step
  //! at least that large gets that time (the first `reach_sizes` entries; none: reach_time)
  std::array<std::array<double, 2>, kMaxReachSizes> reach_by_size{};
  int reach_sizes = 0;
  double overshoot = kNone;            //!< largest excursion past the set point [m]
  double openings_per_step = kNone;    //!< valve openings during a step's hold
  double openings_per_s = kNone;       //!< valve openings per second over the run
  double pressure_error = kNone;       //!< largest |p_a_hat - p_a| during a step [Pa] (an estimator in the loop)
  bool judge_all_steps = false;        //!< every step is judged, else the engagement steps (2.2.1)

  //! Whether a set point lies in the engagement zone (2.2.1, its ends included).
  constexpr bool in_zone(double ref) const noexcept { return ref >= engage_zone_low && ref <= engage_zone_high; }
  //! The tolerance of 2.2.1 around a set point: the one rule of the metrics, the floor, the
  //! report's band and Python's plots (`epclutch.tolerance_band`).
  constexpr double tolerance(double ref) const noexcept { return in_zone(ref) ? tolerance_engage : tolerance_other; }
  //! The reach time required of a step of this size [m].
  constexpr double required_reach_time(double size) const noexcept {
    double t = reach_time;
    for (int i = 0; i < reach_sizes; ++i) {
      if (size >= reach_by_size[static_cast<std::size_t>(i)][0]) t = reach_by_size[static_cast<std::size_t>(i)][1];
    }
    return t;
  }
  //! Whether a step to this set point is judged.
  constexpr bool judged(double ref) const noexcept { return judge_all_steps || in_zone(ref); }
};

//! One experiment: the simulated world (plant, valves, sensors, faults), the reference, and the
//! ECU's estimator and controller, each one kind of its variant.
struct SimulationConfig {
  plant::PlantParams plant{};
  plant::IntegratorSettings integrator{};
  plant::ValveSetParams valves{};
  plant::SensorParams sensors{};
  std::optional<ReferenceProfile> reference{};
  control::ControllerParams controller{control::NoControllerParams{}};        //!< [controller]
  estimation::EstimatorParams estimator{estimation::SensorFeedbackParams{}};  //!< [observer] (or the sensors)
  MetricsSettings metrics{};
  FaultSettings faults{};
  double duration = 0.0;        //!< simulated time [s]
  std::uint64_t seed = 1;       //!< noise seed
};

struct SimulationResult {
  Trace trace;
  Status status = Status::Ok;       //!< Ok, or why the run stopped
  double fail_time = 0.0;           //!< time of the failure [s]
  plant::PlantState fail_state{};   //!< the offending state
  bool fail_in_observer = false;    //!< the observer's estimates, not the plant, became non-finite
  long input_switches = 0;          //!< changes of the valve command
  long valve_openings = 0;          //!< closed-to-open transitions of either valve
  double wall_time = 0.0;           //!< wall-clock time of the loop [s]
  int fault = 0;                    //!< the monitor's latched code (estimation::FaultCode), 0: none
  double fault_time = -1.0;         //!< when it was latched [s]
};

using ProgressFn = std::function<void(double fraction)>;

//! Number of plant steps per sample; the io floor validates that the step divides the period.
int steps_per_sample(const SimulationConfig& c) noexcept;

//! What a run keeps: every trace column, or only those the metrics read (campaigns).
enum class Recording { Trace, MetricsOnly };

//! What a run will take, known before it starts (the work budgets of a command).
struct RunCost {
  long samples = 0;          //!< rows of the trace
  double plant_steps = 0.0;  //!< integrator steps in all
  int columns = 0;           //!< trace columns with Recording::Trace
  int metrics_columns = 0;   //!< with Recording::MetricsOnly
  //! Bytes held in memory during the run: the trace's columns and the reference at each sample.
  double memory_bytes(Recording r) const noexcept {
    return 8.0 * static_cast<double>(samples + 1) * ((r == Recording::Trace ? columns : metrics_columns) + 1);
  }
};
//! Counts, without allocating per sample, what simulate(c) would do.
RunCost estimate_cost(const SimulationConfig& c);

//! Runs the configured experiment.
SimulationResult simulate(const SimulationConfig& c, const ProgressFn& progress = {}, Recording recording = Recording::Trace);

struct CallbackControllerParams;
//! The configuration with the callback controller (callback.hpp) in place of its own: the same
//! loop, world and estimator. Progress is reported every 2 % of the samples (the callback costs
//! more than the loop); a run the callback stopped ends at that sample.
SimulationResult simulate_with(const SimulationConfig& c, const CallbackControllerParams& controller, const ProgressFn& progress = {},
                               Recording recording = Recording::Trace);

}  // namespace epclutch::sim
