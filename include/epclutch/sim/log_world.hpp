// SPDX-License-Identifier: Apache-2.0
#pragma once
//! A log-driven world for the one loop (loop.hpp): `epclutch observe` runs an estimator over a
//! recorded or generated log with the loop, its recorder and its recording instants, the log
//! standing in for the plant and its sensors (sense gives the log's reading of the row) and the
//! log's commands standing in for the controller (LoggedCommands). So an estimate column of
//! observe means the instant it means in simulate: the estimate at t_k, before the sample's
//! update. There is no truth but what the log validates with (p_a_pa, v_m_s), no controller mode,
//! and the estimator's adaptation flag is recorded (the freeze rule's figure, `adapting`).

#include <array>
#include <cstddef>
#include <limits>
#include <string_view>

#include "epclutch/kinds.hpp"
#include "epclutch/log.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/signals.hpp"

namespace epclutch::sim {

class LogWorld {
 public:
  //! What the loop records differently for it (trace_columns): no mode, the adaptation flag.
  static constexpr bool kLogDriven = true;

  explicit LogWorld(const Log& log) noexcept : log_(log) {}

  //! The log's reading of row k (at its own time t_k).
  Measurement sense(long k, double tk) noexcept {
    Measurement m;
    m.t = tk;
    m.y = log_.y[static_cast<std::size_t>(k)];
    return m;
  }
  //! The command of the row, as the log has it.
  Status command(double, const ValveCommand& u) noexcept {
    commanded_ = u;
    return Status::Ok;
  }
  //! Nothing to integrate: the next row is the world at t_{k+1}.
  template <class Between>
  Status integrate(double, Between&&, double&) noexcept {
    return Status::Ok;
  }

  double time(long k) const noexcept { return log_.t[static_cast<std::size_t>(k)]; }
  //! The index of the last row (the loop records rows 0 .. samples()); -1 for an empty log.
  long samples() const noexcept { return static_cast<long>(log_.t.size()) - 1; }
  bool has_reference() const noexcept { return !log_.ref.empty(); }
  double reference(long k) const noexcept { return has_reference() ? log_.ref[static_cast<std::size_t>(k)] : 0.0; }
  bool faults_enabled() const noexcept { return false; }
  //! No plant state: the estimators that would read one (the true-state run) do not run on a log.
  const plant::PlantState* truth() const noexcept { return nullptr; }
  const ValveCommand& commanded() const noexcept { return commanded_; }

  //! The world's columns of the trace: the reading and what the log validates with.
  int columns(const char** names) const noexcept {
    int n = 0;
    names[n++] = "y_meas_m";
    if (!log_.p_a.empty()) names[n++] = "p_a_pa";
    if (!log_.v.empty()) names[n++] = "v_m_s";
    return n;
  }
  //! Their values at row k (the measurement m of that row); returns how many.
  int record(long k, const Measurement& m, double* r) const noexcept {
    const auto i = static_cast<std::size_t>(k);
    int n = 0;
    r[n++] = m.y;
    if (!log_.p_a.empty()) r[n++] = log_.p_a[i];
    if (!log_.v.empty()) r[n++] = log_.v[i];
    return n;
  }

 private:
  const Log& log_;
  ValveCommand commanded_{};
};

class LoggedCommands;

//! The log's commands as the loop's controller: row k's duties at sample k. Not a scenario kind.
struct LoggedCommandsParams {
  static constexpr std::string_view kName = "logged commands";
  static constexpr std::array<ModeName, 1> kModes = {kModeOff};
  template <class T>
  using Kind = LoggedCommands;
  const Log* log = nullptr;
};

class LoggedCommands {
 public:
  using Params = LoggedCommandsParams;
  static constexpr bool kUsesState = false;
  explicit LoggedCommands(const Params& p) noexcept : log_(p.log) {}
  ControlDecision decide(const ControlInput&) noexcept {
    ControlDecision d;
    d.duties = log_->u[k_++];
    return d;
  }
  bool switched_input() const noexcept { return false; }

 private:
  const Log* log_;
  std::size_t k_ = 0;
};

}  // namespace epclutch::sim
