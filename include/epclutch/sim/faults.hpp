// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Fault injection (CONTRACT.md [faults], docs/reliability.md): what goes wrong in the simulated
//! world from `start` on (sensor stuck, dropout, spike, drift; a valve stuck; the supply pressure;
//! more noise), apart from the loop. The monitor that detects it and the safe action are the
//! ECU's (ecu.hpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "epclutch/plant/sensors.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::sim {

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

//! The injected faults of one run. Allocation-free.
class FaultInjector {
 public:
  //! The run's seed (the added position noise is its stream NoiseStream::FaultPosition); std,
  //! correlation and period of the sensor's own noise.
  FaultInjector(const FaultSettings& f, std::uint64_t seed, double noise_std, double noise_correlation, double sample_period) noexcept
      : f_(f),
        ts_(sample_period),
        extra_noise_(seed, plant::NoiseStream::FaultPosition, noise_std * std::sqrt(std::max(0.0, f.noise_factor * f.noise_factor - 1.0)),
                     noise_correlation, sample_period) {}

  bool active(double t) const noexcept { return f_.enabled && t >= f_.start - 1e-12; }

  //! The position reading of sample k at time t after the sensor faults.
  double position(long k, double t, double y) noexcept {
    if (!active(t)) return y;
    y += extra_noise_.next();
    switch (f_.sensor) {
      case SensorFault::None: break;
      case SensorFault::Stuck:
        if (t < f_.start + 0.5 * ts_) stuck_ = y;
        y = stuck_;
        break;
      case SensorFault::Dropout: y = std::numeric_limits<double>::quiet_NaN(); break;
      case SensorFault::Spike: {
        const long every = std::max(1L, std::lround(f_.spike_period / ts_));
        if ((k - std::lround(f_.start / ts_)) % every == 0) y += f_.spike;
        break;
      }
      case SensorFault::Drift: y += f_.drift_rate * (t - f_.start); break;
    }
    return y;
  }
  //! The supply pressure to set at time t, once (0: none).
  double supply_pressure(double t) noexcept {
    if (!active(t) || f_.supply_pressure <= 0.0 || supply_changed_) return 0.0;
    supply_changed_ = true;
    return f_.supply_pressure;
  }
  //! The duties reaching the flows at plant time t after a stuck valve.
  void valves(double t, ValveCommand& applied) const noexcept {
    if (!active(t)) return;
    switch (f_.valve) {
      case ValveFault::None: break;
      case ValveFault::SupplyStuckOpen: applied.supply = 1.0; break;
      case ValveFault::SupplyStuckClosed: applied.supply = 0.0; break;
      case ValveFault::ExhaustStuckOpen: applied.exhaust = 1.0; break;
      case ValveFault::ExhaustStuckClosed: applied.exhaust = 0.0; break;
    }
  }

 private:
  FaultSettings f_;
  double ts_;
  plant::NoiseSource extra_noise_;
  double stuck_ = 0.0;
  bool supply_changed_ = false;
};

}  // namespace epclutch::sim
