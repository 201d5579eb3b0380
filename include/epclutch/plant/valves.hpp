// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Valve driver: transport delays per valve (6.1.1: 2 ms supply, 3.5 ms exhaust), the optional
//! minimum interval between openings of one valve (2.2.2), and the counters of input switches and
//! valve openings. Allocation-free: a fixed-capacity delay line per valve.

#include <array>
#include <cstddef>

#include "epclutch/signals.hpp"

namespace epclutch::plant {

//! A valve set: the delays from command to flow, and the driver restriction.
struct ValveSetParams {
  double supply_delay = 2e-3;       //!< transport delay of the supply valve [s] (6.1.1)
  double exhaust_delay = 3.5e-3;    //!< transport delay of the exhaust valve [s] (6.1.1)
  double min_open_interval = 0.0;   //!< minimum time between two openings of one valve [s] (2.2.2; 0 = off)
};

//! A pure transport delay of one duty signal: events (time, duty) in a ring buffer of N - 1.
template <std::size_t N>
class BasicDelayLine {
 public:
  static constexpr std::size_t kCapacity = N;

  void reset(double delay, double initial) noexcept {
    delay_ = delay;
    head_ = tail_ = 0;
    current_ = last_pushed_ = initial;
  }
  //! Records that the input changed to `duty` at time t. Returns false when the line is full.
  bool push(double t, double duty) noexcept {
    if (duty == last_pushed_) return true;
    last_pushed_ = duty;
    if (delay_ <= 0.0) {
      current_ = duty;
      return true;
    }
    const std::size_t next = (tail_ + 1) % kCapacity;
    if (next == head_) return false;
    events_[tail_] = {t + delay_, duty};
    tail_ = next;
    return true;
  }
  //! The delayed duty at time t: every event due by t + tolerance has taken effect.
  double output(double t, double tolerance) noexcept {
    while (head_ != tail_ && events_[head_].t <= t + tolerance) {
      current_ = events_[head_].duty;
      head_ = (head_ + 1) % kCapacity;
    }
    return current_;
  }
  //! The events still in the line, oldest first (at most `max`); returns how many.
  int pending(PendingDuty* out, int max) const noexcept {
    int n = 0;
    for (std::size_t i = head_; i != tail_ && n < max; i = (i + 1) % kCapacity) out[n++] = {events_[i].t, events_[i].duty};
    return n;
  }
  double current() const noexcept { return current_; }

 private:
  struct Event {
    double t;
    double duty;
  };
  std::array<Event, kCapacity> events_{};
  std::size_t head_ = 0, tail_ = 0;
  double delay_ = 0.0;
  double current_ = 0.0, last_pushed_ = 0.0;
};

//! The delay line of the valve driver and of the observers' copies (a command per plant step
//! of recorded PWM logs fits).
using DelayLine = BasicDelayLine<1024>;

//! Turns commanded duties into the duties that reach the valves' flow, and counts wear.
class ValveDriver {
 public:
  explicit ValveDriver(const ValveSetParams& p = {}) noexcept : p_(p) { reset(); }

  void reset() noexcept {
    supply_.reset(p_.supply_delay, 0.0);
    exhaust_.reset(p_.exhaust_delay, 0.0);
    last_ = {};
    last_open_supply_ = last_open_exhaust_ = -1e300;
    input_switches_ = valve_openings_ = 0;
  }

  //! The controller's command at time t (held until the next call).
  Status command(double t, ValveCommand u) noexcept {
    u.supply = restrict_opening(t, last_.supply, u.supply, last_open_supply_);
    u.exhaust = restrict_opening(t, last_.exhaust, u.exhaust, last_open_exhaust_);
    if (!(u == last_)) ++input_switches_;
    if (last_.supply == 0.0 && u.supply > 0.0) ++valve_openings_;
    if (last_.exhaust == 0.0 && u.exhaust > 0.0) ++valve_openings_;
    last_ = u;
    if (!supply_.push(t, u.supply) || !exhaust_.push(t, u.exhaust)) return Status::QueueOverflow;
    return Status::Ok;
  }
  //! The duties acting on the flows at time t (after the transport delays).
  ValveCommand applied(double t, double tolerance) noexcept {
    return {supply_.output(t, tolerance), exhaust_.output(t, tolerance)};
  }
  //! The commands sent but not yet acting, and the acting duties.
  void in_flight(ValveCommandsInFlight& f) const noexcept {
    f.n_supply = supply_.pending(f.supply.data(), ValveCommandsInFlight::kCapacity);
    f.n_exhaust = exhaust_.pending(f.exhaust.data(), ValveCommandsInFlight::kCapacity);
    f.acting = {supply_.current(), exhaust_.current()};
  }
  //! The command in force after restriction (what was last sent to the valves).
  const ValveCommand& commanded() const noexcept { return last_; }
  long input_switches() const noexcept { return input_switches_; }
  long valve_openings() const noexcept { return valve_openings_; }
  const ValveSetParams& params() const noexcept { return p_; }

 private:
  //! 2.2.2: a valve may open at most once per min_open_interval; an earlier opening is held back
  //! (the valve stays closed) and happens at the first command after the interval has passed.
  double restrict_opening(double t, double previous, double duty, double& last_open) noexcept {
    if (p_.min_open_interval <= 0.0) {
      if (previous == 0.0 && duty > 0.0) last_open = t;
      return duty;
    }
    if (previous == 0.0 && duty > 0.0) {
      if (t - last_open < p_.min_open_interval - 1e-12) return 0.0;
      last_open = t;
    }
    return duty;
  }

  ValveSetParams p_;
  DelayLine supply_, exhaust_;
  ValveCommand last_{};
  double last_open_supply_ = -1e300, last_open_exhaust_ = -1e300;
  long input_switches_ = 0, valve_openings_ = 0;
};

}  // namespace epclutch::plant
