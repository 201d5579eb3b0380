#pragma once
//! The simulation loop (ARCHITECTURE.md, sim floor): each sample sense -> decide -> record ->
//! actuate -> integrate, the plant at its own step. Open-loop commands for now; controllers and
//! observers plug in at `decide` and `observe`.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "epclutch/control/pd_pwm.hpp"
#include "epclutch/control/switched.hpp"
#include "epclutch/estimation/observer.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/sensors.hpp"
#include "epclutch/plant/valves.hpp"
#include "epclutch/sim/reference.hpp"

namespace epclutch::sim {

//! Recorded valve commands, each held from its time until the next (COMMANDS.csv).
struct CommandSchedule {
  std::vector<double> times;          //!< command times, increasing at a fixed period [s]
  std::vector<ValveCommand> duties;   //!< duties at each time
  std::vector<int> switched;          //!< u in {-1, 0, 1} when the file had a `u` column, else empty
  double period = 0.0;                //!< row period [s]
  bool is_switched() const noexcept { return !switched.empty(); }
  double end() const noexcept { return times.empty() ? 0.0 : times.back() + period; }
};

//! none: valves closed; open-loop: recorded commands; switched: local / global / dual-mode of
//! Chapter 4 with full-state feedback; pd-pwm: the production baseline.
enum class ControllerKind { None, OpenLoop, Switched, PdPwm };

//! Settings of the metrics (CONTRACT.md [metrics]).
struct MetricsSettings {
  double engage_zone_low = 3e-3;       //!< lower end of the engagement zone [m]
  double engage_zone_high = 8e-3;      //!< upper end [m]
  double tolerance_engage = 2e-4;      //!< position tolerance inside the zone [m] (2.2.1)
  double tolerance_other = 5e-4;       //!< position tolerance elsewhere [m]
};

//! Injected faults (CONTRACT.md [faults], docs/reliability.md), from `start` on.
enum class SensorFault { None, Stuck, Dropout, Spike, Drift };
enum class ValveFault { None, SupplyStuckOpen, SupplyStuckClosed, ExhaustStuckOpen, ExhaustStuckClosed };
//! What the loop does once the monitor has latched a fault. Hold: both valves shut, the air
//! stays in chamber A (the clutch stays where it is). Vent: the exhaust open, the pull-type
//! clutch engages. Which is safe depends on the driving situation (launch, gear shift, standstill),
//! which only the transmission controller knows: it is a setting, not a decision of this loop.
enum class SafeAction { Hold, Vent };
struct FaultSettings {
  bool enabled = false;                 //!< a [faults] table is present: the monitor runs, the trace has `fault`
  double start = 1.0;                   //!< [s]
  SensorFault sensor = SensorFault::None;
  double drift_rate = 5e-3;             //!< [m/s]
  double spike = 5e-3;                  //!< [m]
  double spike_period = 0.05;           //!< [s]
  ValveFault valve = ValveFault::None;
  double supply_pressure = 0.0;         //!< P_S from start on [Pa]; 0: unchanged
  double noise_factor = 1.0;            //!< position noise std times this from start on
  SafeAction safe_action = SafeAction::Hold;
};

struct SimulationConfig {
  plant::PlantParams plant{};
  plant::IntegratorSettings integrator{};
  plant::ValveSetParams valves{};
  plant::SensorParams sensors{};
  std::optional<ReferenceProfile> reference{};
  ControllerKind controller = ControllerKind::None;
  CommandSchedule commands{};
  control::SwitchedControllerParams switched{};  //!< when controller == Switched
  control::PdPwmParams pd_pwm{};                 //!< when controller == PdPwm
  double velocity_filter_pole = 40.0;            //!< pole of the velocity filter of 4.1.1 [rad/s]
  std::optional<estimation::ObserverParams> observer{};  //!< [observer], when kind != none
  bool true_state_feedback = false;  //!< [observer] kind = "true-state": the controller sees the plant's state (reference runs)
  MetricsSettings metrics{};
  FaultSettings faults{};
  double duration = 0.0;        //!< simulated time [s]
  std::uint64_t seed = 1;       //!< noise seed
};

//! Column-wise trace, one row per sample (CONTRACT.md trace.csv).
struct Trace {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::size_t rows() const noexcept { return columns.empty() ? 0 : columns.front().size(); }
  //! Column by name, nullptr if absent.
  const std::vector<double>* column(const std::string& name) const noexcept;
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

//! Runs the configured experiment.
SimulationResult simulate(const SimulationConfig& c, const ProgressFn& progress = {});

}  // namespace epclutch::sim
