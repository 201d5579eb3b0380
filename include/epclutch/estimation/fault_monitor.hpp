// SPDX-License-Identifier: Apache-2.0
#pragma once
//! A fault monitor for the ECU: plausibility of the position measurement
//! (range, rate, stuck, noise level), command against response of the valves, and the end-stop
//! plausibility of the position against the estimated pressure. Each check is debounced; the
//! first fault is latched (the transmission controller clears it). Allocation-free, O(1) per
//! sample, no exceptions: part of the real-time core.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "epclutch/signals.hpp"

namespace epclutch::estimation {

//! Trace column `fault` (CONTRACT.md), docs/reliability.md.
enum class FaultCode : std::int8_t {
  None = 0,
  SensorRange = 1,      //!< position not finite or outside the stops by more than range_margin
  SensorRate = 2,       //!< jumps faster than the piston can move (spikes)
  SensorStuck = 3,      //!< bit-identical readings (a live sensor always has noise)
  SensorNoise = 4,      //!< noise far above the production level
  ValveNoResponse = 5,  //!< a valve held open without the motion it causes
  SensorDrift = 6,      //!< position away from the end stop where the pressure says it must be
  ModelResidual = 7,    //!< the measured position far from the observer's for long: the plant is not the model (supply, a valve, the sensor)
};

const char* fault_name(FaultCode c) noexcept;

struct FaultMonitorParams {
  double stroke = 0.025;            //!< [m]
  double sample_period = 1e-3;      //!< [s]
  double range_margin = 1e-3;       //!< [m]
  int range_samples = 3;            //!< debounce
  double rate_limit = 1.5e-3;       //!< per sample [m]: 1.5 m/s, above the actuator's speed and 10 noise std of a difference
  int rate_count = 2;               //!< jumps within rate_window samples
  int rate_window = 100;
  int stuck_samples = 50;           //!< identical readings in a row
  double noise_std = 0.0986e-3;     //!< production noise std (2.2.4) [m]
  int noise_block = 500;            //!< samples per block of the noise check
  double noise_fraction = 0.1;      //!< share of |second difference| > 3 sqrt(6) noise_std that flags a block (nominal 0.27 %)
  double response_time = 0.3;       //!< a valve held open this long [s] ...
  double response_motion = 0.3e-3;  //!< ... must move the piston this far its way [m]
  double stop_pressure_margin = 0.3e5;  //!< p_A_hat within this of P_0 [Pa] ...
  double stop_time = 0.2;           //!< ... with the exhaust open this long [s] ...
  double stop_position = 1.5e-3;    //!< ... puts the piston on the stop: a reading above this is implausible [m]
  double ambient_pressure = 1e5;    //!< P_0 [Pa]
  double residual_limit = 4.3e-3;   //!< mean |y - y_hat| (exponential, residual_time) above this [m] ...
  double residual_time = 0.2;       //!< ... time constant [s]: a healthy loop stays under 3.3 mm (150 s, 3 seeds)
  //! A Kalman filter's innovations: this many re-initialisations (each 10 readings in a row with a
  //! normalised innovation squared above the gate's) within reset_window say the plant is not
  //! the model (a valve stuck, the sensor drifting); a healthy clutch of the fleets has none.
  int reset_count = 2;
  double reset_window = 3.0;        //!< [s]
};

class FaultMonitor {
 public:
  explicit FaultMonitor(const FaultMonitorParams& p) noexcept : p_(p) {}

  //! One sample: the raw measurement (NaN allowed), the command in force (before the safe
  //! action), the observer's p_A estimate and its position estimate (NaN without an observer:
  //! no residual check), and a Kalman filter's re-initialisations so far. Returns the latched fault.
  FaultCode update(double y, const ValveCommand& u, double p_a_hat, double y_hat, long filter_resets = 0) noexcept {
    if (fault_ != FaultCode::None) return fault_;
    ++k_;
    // the filter's innovations: reset_count re-initialisations within reset_window
    if (filter_resets > resets_seen_) {
      for (long i = resets_seen_; i < filter_resets; ++i) {
        reset_at_[static_cast<std::size_t>(reset_head_)] = k_;
        reset_head_ = (reset_head_ + 1) % kResetRing;
      }
      resets_seen_ = filter_resets;
      const int need = std::clamp(p_.reset_count, 1, kResetRing);
      const long first = reset_at_[static_cast<std::size_t>((reset_head_ - need + kResetRing) % kResetRing)];
      if (first > 0 && static_cast<double>(k_ - first) * p_.sample_period <= p_.reset_window) return latch(FaultCode::ModelResidual);
    }
    const bool finite = std::isfinite(y);
    // range
    range_bad_ = (!finite || y < -p_.range_margin || y > p_.stroke + p_.range_margin) ? range_bad_ + 1 : 0;
    if (range_bad_ >= p_.range_samples) return latch(FaultCode::SensorRange);
    if (!finite) return fault_;
    if (have_prev_) {
      const double dy = y - prev_;
      // rate: jumps counted over a window
      if (std::abs(dy) > p_.rate_limit) {
        if (k_ - last_jump_ <= p_.rate_window) ++jumps_;
        else jumps_ = 1;
        last_jump_ = k_;
        if (jumps_ >= p_.rate_count) return latch(FaultCode::SensorRate);
      }
      // stuck: bit-identical readings
      same_ = dy == 0.0 ? same_ + 1 : 0;
      if (same_ >= p_.stuck_samples) return latch(FaultCode::SensorStuck);
      // noise: second differences of white noise have std sqrt(6) sigma
      if (have_prev2_) {
        const double d2 = y - 2.0 * prev_ + prev2_;
        if (std::abs(d2) > 3.0 * std::sqrt(6.0) * p_.noise_std) ++noisy_;
        if (++block_ >= p_.noise_block) {
          const bool bad = noisy_ > p_.noise_fraction * p_.noise_block;
          block_ = noisy_ = 0;
          if (bad) return latch(FaultCode::SensorNoise);
        }
      }
    }
    // command against response, per valve: held open (alone) for response_time
    const int need = static_cast<int>(std::lround(p_.response_time / p_.sample_period));
    track(u.supply > 0.0 && u.exhaust == 0.0, supply_on_, supply_from_, y);
    track(u.exhaust > 0.0 && u.supply == 0.0, exhaust_on_, exhaust_from_, y);
    if (supply_on_ >= need && y - supply_from_ < p_.response_motion && y < p_.stroke - 1e-3) return latch(FaultCode::ValveNoResponse);
    if (exhaust_on_ >= need && exhaust_from_ - y < p_.response_motion && y > 1e-3) return latch(FaultCode::ValveNoResponse);
    // end-stop plausibility: exhaust open and p_A near ambient for stop_time: the load holds the piston on y = 0
    const int stop_need = static_cast<int>(std::lround(p_.stop_time / p_.sample_period));
    vented_ = (u.exhaust > 0.0 && u.supply == 0.0 && p_a_hat < p_.ambient_pressure + p_.stop_pressure_margin) ? vented_ + 1 : 0;
    if (vented_ >= stop_need && y > p_.stop_position) return latch(FaultCode::SensorDrift);
    // the observer's residual, averaged
    if (std::isfinite(y_hat)) {
      residual_ += (std::abs(y - y_hat) - residual_) * (p_.sample_period / p_.residual_time);
      if (residual_ > p_.residual_limit) return latch(FaultCode::ModelResidual);
    }
    prev2_ = prev_;
    have_prev2_ = have_prev_;
    prev_ = y;
    have_prev_ = true;
    return fault_;
  }

  FaultCode fault() const noexcept { return fault_; }
  long fault_sample() const noexcept { return fault_sample_; }  //!< samples since the start when latched (0: none)

 private:
  FaultCode latch(FaultCode c) noexcept {
    fault_ = c;
    fault_sample_ = k_;
    return c;
  }
  //! Counts the samples a valve has been held open and remembers the position it started from;
  //! the start moves along while the piston moves the commanded way (the count restarts).
  static void track(bool on, int& count, double& from, double y) noexcept {
    if (!on) {
      count = 0;
      return;
    }
    if (count == 0) from = y;
    ++count;
  }

  FaultMonitorParams p_;
  static constexpr int kResetRing = 8;
  std::array<long, kResetRing> reset_at_{};  //!< samples of the last re-initialisations (0: none)
  int reset_head_ = 0;
  long resets_seen_ = 0;
  FaultCode fault_ = FaultCode::None;
  long k_ = 0, fault_sample_ = 0, last_jump_ = -1000000;
  int range_bad_ = 0, jumps_ = 0, same_ = 0, noisy_ = 0, block_ = 0;
  int supply_on_ = 0, exhaust_on_ = 0, vented_ = 0;
  double supply_from_ = 0.0, exhaust_from_ = 0.0;
  double prev_ = 0.0, prev2_ = 0.0, residual_ = 0.0;
  bool have_prev_ = false, have_prev2_ = false;
};

inline const char* fault_name(FaultCode c) noexcept {
  switch (c) {
    case FaultCode::None: return "none";
    case FaultCode::SensorRange: return "sensor-range";
    case FaultCode::SensorRate: return "sensor-rate";
    case FaultCode::SensorStuck: return "sensor-stuck";
    case FaultCode::SensorNoise: return "sensor-noise";
    case FaultCode::ValveNoResponse: return "valve-no-response";
    case FaultCode::SensorDrift: return "sensor-drift";
    case FaultCode::ModelResidual: return "model-residual";
  }
  return "?";
}

}  // namespace epclutch::estimation
