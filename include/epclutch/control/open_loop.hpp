// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Recorded valve commands played open loop (the model validation of 6.1.1, `epclutch replay`):
//! each row held from its time until the next; rows faster than the sample period take effect
//! at the plant step they fall on. And `none`: both valves closed.

#include <string_view>
#include <vector>

#include "epclutch/signals.hpp"

namespace epclutch::control {

//! Recorded valve commands, each held from its time until the next (COMMANDS.csv).
struct CommandSchedule {
  std::vector<double> times;          //!< command times, increasing at a fixed period [s]
  std::vector<ValveCommand> duties;   //!< duties at each time
  std::vector<int> switched;          //!< u in {-1, 0, 1} when the file had a `u` column, else empty
  double period = 0.0;                //!< row period [s]
  bool is_switched() const noexcept { return !switched.empty(); }
  double end() const noexcept { return times.empty() ? 0.0 : times.back() + period; }
};

class OpenLoopController;
class NoController;

struct OpenLoopParams {
  static constexpr std::string_view kName = "open-loop";
  static constexpr std::array<ModeName, 1> kModes = {ModeName{ControlMode::OpenLoop, "open-loop"}};
  template <class T>
  using Kind = OpenLoopController;
  CommandSchedule commands{};
};

//! Plays a command schedule. The cursor only moves forward: one pass over the rows per run.
class OpenLoopController {
 public:
  using Params = OpenLoopParams;
  static constexpr bool kUsesState = false;
  explicit OpenLoopController(const Params& p) noexcept : s_(&p.commands) {}

  ControlDecision decide(const ControlInput& in) noexcept {
    ControlDecision d;
    const long i = index_at(in.t);
    d.duties = i < 0 ? ValveCommand{} : s_->duties[static_cast<std::size_t>(i)];
    d.u = s_->is_switched() && i >= 0 ? s_->switched[static_cast<std::size_t>(i)] : 0;
    d.mode = ControlMode::OpenLoop;
    return d;
  }
  //! The recorded command at a plant step between two samples.
  bool between_samples(double t, ValveCommand& u) noexcept {
    const long i = index_at(t);
    u = i < 0 ? ValveCommand{} : s_->duties[static_cast<std::size_t>(i)];
    return true;
  }
  bool switched_input() const noexcept { return s_->is_switched(); }

 private:
  //! Index of the row in force at t (-1 before the first row).
  long index_at(double t) noexcept {
    const double eps = 1e-9 * (s_->period > 0.0 ? s_->period : 1.0);
    while (next_ < s_->times.size() && s_->times[next_] <= t + eps) ++next_;
    return static_cast<long>(next_) - 1;
  }
  const CommandSchedule* s_;
  std::size_t next_ = 0;
};

struct NoControllerParams {
  static constexpr std::string_view kName = "none";
  static constexpr std::array<ModeName, 1> kModes = {kModeOff};
  template <class T>
  using Kind = NoController;
};

//! No controller: both valves closed.
class NoController {
 public:
  using Params = NoControllerParams;
  static constexpr bool kUsesState = false;
  explicit NoController(const Params&) noexcept {}
  ControlDecision decide(const ControlInput&) const noexcept { return {}; }
  bool switched_input() const noexcept { return false; }
};

}  // namespace epclutch::control
