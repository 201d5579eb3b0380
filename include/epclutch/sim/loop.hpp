// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The one staged loop (Figure 6.1): each sample
//!   sense -> estimate -> decide -> supervise -> observe -> actuate -> (record) -> integrate,
//! each stage a named function: the simulated world (world.hpp: the plant with its valves and
//! sensors, the injected faults) around the ECU's stages (ecu.hpp), with a recorder policy
//! (recorder.hpp): Loop = World + Ecu + Recorder.
//! The product (sim::simulate), the tests, the benchmarks and the examples run it. One estimator
//! kind and one controller kind, fixed at compile time; allocation-free after construction.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <type_traits>
#include <utility>
#include <string>
#include <vector>

#include "epclutch/sim/ecu.hpp"
#include "epclutch/sim/recorder.hpp"
#include "epclutch/sim/simulation.hpp"
#include "epclutch/sim/world.hpp"

namespace epclutch::sim {

//! Why a run stopped (Status::Ok while it runs).
struct LoopFailure {
  Status status = Status::Ok;
  double time = 0.0;               //!< [s]
  plant::PlantState state{};       //!< the offending state
  bool in_observer = false;        //!< the estimator's estimates, not the plant, went wrong
};

//! Supervision of a configuration: the fault monitor over the plant's stroke and the sensor's noise.
Supervision supervision_of(const SimulationConfig& c) noexcept;

//! The most columns a trace has.
inline constexpr int kMaxTraceColumns = 18 + estimation::kMaxEstimatorColumns;

//! The trace columns of a run, in the order of CONTRACT.md, each present only where it applies:
//! the time, the reference, the world's own (the plant's state and the readings, or a log's
//! reading and what it validates with), the commands, the controller's mode (not in a log-driven
//! world: nothing decided), the estimator's, its adaptation flag (only there), the fault code.
//! Their names into `names` (kMaxTraceColumns at most), the index of the estimator's first one
//! into `estimator_at`; returns how many. The loop records these; the work budget counts them.
template <class WorldT, class Estimator>
int trace_columns(const WorldT& w, bool switched_input, const Estimator& estimator, const char** names, int* estimator_at) noexcept {
  int n = 0;
  auto add = [&](const char* name) { names[n++] = name; };
  add("t_s");
  if (w.has_reference()) add("ref_m");
  n += w.columns(names + n);
  if (switched_input) add("u");
  add("u_supply");
  add("u_exhaust");
  if constexpr (!WorldT::kLogDriven) add("mode");
  if (estimator_at != nullptr) *estimator_at = n;
  n += estimator.columns(names + n);
  if constexpr (WorldT::kLogDriven) add("adapting");
  if (w.faults_enabled()) add("fault");
  return n;
}

//! Whether an estimator kind has the freeze rule's flag (the observers of Chapter 5, the filters).
template <class E>
concept HasAdaptationFlag = requires(const E& e) {
  { e.adapting() } noexcept -> std::same_as<bool>;
};

//! `WorldT` is the simulated world (world.hpp) or a log-driven one (log_world.hpp: observe).
template <class Estimator, class Controller, class Recorder = NoRecorder, class WorldT = World>
class Loop {
 public:
  //! The parts of the configuration, the given estimator and controller parameters (the
  //! alternatives the configuration's variants hold, or others for a test), and the recorder;
  //! the configuration's simulated world.
  Loop(const SimulationConfig& c, const typename Estimator::Params& ep, const typename Controller::Params& cp, Recorder& rec)
    requires std::is_same_v<WorldT, World>
      : Loop(World(c, c.seed), c, ep, cp, rec) {}
  //! The same in the given world (the configuration supplies the supervision).
  Loop(WorldT world, const SimulationConfig& c, const typename Estimator::Params& ep, const typename Controller::Params& cp, Recorder& rec)
      : world_(std::move(world)),
        ecu_(ep, cp, supervision_of(c), c.plant.initial_position),
        rec_(rec),
        n_samples_(world_.samples()) {
    // the reference at every sample, for the preview
    reference_.resize(static_cast<std::size_t>(std::max(0L, n_samples_ + 1)), 0.0);
    for (long k = 0; k <= n_samples_; ++k) reference_[static_cast<std::size_t>(k)] = world_.reference(k);
    n_columns_ = trace_columns(world_, ecu_.controller().switched_input(), ecu_.estimator(), names_.data(), &estimator_column_);
    rec_.columns(names_.data(), n_columns_, static_cast<std::size_t>(std::max(0L, n_samples_ + 1)));
  }

  //! sense: the measurement of sample k (the world's sensors and sensor faults).
  Measurement sense() noexcept { return world_.sense(k_, time(k_)); }
  //! estimate: the estimator's state at t_k, the reference with its preview, the commands in flight.
  ControlInput estimate(const Measurement& m) noexcept {
    const auto k = static_cast<std::size_t>(k_);
    ControlInput in = ecu_.estimate(m, world_.truth(), reference_[k], reference_.data() + k, static_cast<int>(reference_.size() - k));
    if constexpr (control::UsesValvesInFlight<Controller>) {
      world_.driver().in_flight(in_flight_);
      in.in_flight = &in_flight_;
    }
    if (rec_active()) {
      ecu_.estimator().record(row_.data() + estimator_column_);
      if constexpr (WorldT::kLogDriven && HasAdaptationFlag<Estimator>) {
        adapting_ = ecu_.estimator().adapting();
      }
    }
    return in;
  }
  ControlDecision decide(const ControlInput& in) noexcept { return ecu_.decide(in); }
  int supervise(const Measurement& m, const ControlInput& in, ControlDecision& d) noexcept {
    const plant::PlantState* x = world_.truth();
    const int fault = ecu_.supervise(m, in, x != nullptr ? x->p_a : std::numeric_limits<double>::quiet_NaN(), d);
    if (fault != 0 && fault_ == 0) {
      fault_ = fault;
      fault_time_ = m.t;
    }
    return fault;
  }
  Status observe(const Measurement& m, const ControlDecision& d) noexcept { return ecu_.observe(m, d); }
  //! actuate: the command to the valve driver at t_k.
  Status actuate(const ControlDecision& d) noexcept { return world_.command(time(k_), d.duties); }
  //! integrate: the world over the sample period, the commands a controller gives between
  //! samples taking effect at the plant step they fall on. Then the loop is at the next sample.
  Status integrate() noexcept {
    double fail_time = 0.0;
    const auto between = [this](double t, ValveCommand& u) noexcept { return between_samples(t, u); };
    if (const Status s = world_.integrate(time(k_), between, fail_time); s != Status::Ok) {
      fail(s, fail_time, truth(), false);
      return s;
    }
    ++k_;
    return Status::Ok;
  }

  //! The stages of one sample before integrate, recorded; false once the run is over (the last
  //! sample recorded, or a failure: failure() says which).
  bool decide_sample() noexcept {
    const Measurement m = sense();
    const ControlInput in = estimate(m);
    ControlDecision d = decide(in);
    const int fault = supervise(m, in, d);
    const plant::PlantState x = truth();
    if (const Status s = observe(m, d); s != Status::Ok) return fail(s, m.t, x, true);
    if (const Status s = actuate(d); s != Status::Ok) return fail(s, m.t, x, false);
    last_ = d;
    if (rec_active()) record(m, d, fault);
    return k_ != n_samples_;
  }

  // A batch of loops stepping their plants together (batch.hpp) integrates a sample so:
  //! the duties of plant step j of this sample (Ok, or the run stops: failure() says why);
  Status batch_duties(int j, ValveCommand& applied) noexcept
    requires std::is_same_v<WorldT, World>
  {
    double fail_time = 0.0;
    const auto between = [this](double t, ValveCommand& u) noexcept { return between_samples(t, u); };
    const Status s = world_.duties_at(time(k_), j, between, applied, fail_time);
    if (s != Status::Ok) fail(s, fail_time, truth(), false);
    return s;
  }
  //! the plant's step j failed with the batch's state x;
  void batch_failed(Status s, int j, const plant::PlantState& x) noexcept
    requires std::is_same_v<WorldT, World>
  {
    world_.set_state(x);
    const double dt = world_.plant().settings().step;
    fail(s, time(k_) + static_cast<double>(j) * dt + dt, truth(), false);
  }
  //! or the sample is integrated to the batch's state x, and the loop is at the next sample.
  void batch_integrated(const plant::PlantState& x) noexcept
    requires std::is_same_v<WorldT, World>
  {
    world_.set_state(x);
    ++k_;
  }

  //! One whole sample, recorded; false once the run is over (the last sample recorded, or a
  //! failure: failure() says which).
  bool step() noexcept { return decide_sample() && integrate() == Status::Ok; }

  double time(long k) const noexcept { return world_.time(k); }
  double time() const noexcept { return time(k_); }
  long sample() const noexcept { return k_; }
  long samples() const noexcept { return n_samples_; }
  const LoopFailure& failure() const noexcept { return failure_; }
  const ControlDecision& last_decision() const noexcept { return last_; }
  int fault() const noexcept { return fault_; }
  double fault_time() const noexcept { return fault_time_; }
  const plant::Plant& plant() const noexcept { return world_.plant(); }
  const plant::ValveDriver& driver() const noexcept { return world_.driver(); }
  const WorldT& world() const noexcept { return world_; }
  Ecu<Estimator, Controller>& ecu() noexcept { return ecu_; }
  const Estimator& estimator() const noexcept { return ecu_.estimator(); }

 private:
  static constexpr int kMaxColumns = kMaxTraceColumns;
  static constexpr bool rec_active() noexcept { return !std::is_same_v<Recorder, NoRecorder>; }

  //! A command the controller gives at plant time t between two samples (none after a fault).
  bool between_samples(double t, ValveCommand& u) noexcept {
    if constexpr (control::CommandsBetweenSamples<Controller>) {
      return fault_ == 0 && ecu_.controller().between_samples(t, u);
    } else {
      (void)t, (void)u;
      return false;
    }
  }
  //! The world's state now (none in a log-driven world).
  plant::PlantState truth() const noexcept { return world_.truth() != nullptr ? *world_.truth() : plant::PlantState{}; }
  bool fail(Status s, double t, const plant::PlantState& x, bool in_observer) noexcept {
    failure_ = {s, t, x, in_observer};
    return false;
  }
  //! The row of trace_columns (the estimator's columns were written at the estimate stage,
  //! before its update: what the controller used).
  void record(const Measurement& m, const ControlDecision& d, int fault) noexcept {
    int i = 0;
    double* r = row_.data();
    r[i++] = m.t;
    if (world_.has_reference()) r[i++] = reference_[static_cast<std::size_t>(k_)];
    i += world_.record(k_, m, r + i);
    if (ecu_.controller().switched_input()) r[i++] = static_cast<double>(d.u);
    r[i++] = world_.commanded().supply;
    r[i++] = world_.commanded().exhaust;
    if constexpr (!WorldT::kLogDriven) r[i++] = static_cast<double>(static_cast<int>(d.mode));
    if constexpr (WorldT::kLogDriven) r[n_columns_ - 1 - (world_.faults_enabled() ? 1 : 0)] = adapting_ ? 1.0 : 0.0;
    if (world_.faults_enabled()) r[n_columns_ - 1] = static_cast<double>(fault);
    rec_.row(r);
  }

  WorldT world_;
  Ecu<Estimator, Controller> ecu_;
  Recorder& rec_;
  long n_samples_ = 0;
  long k_ = 0;
  std::vector<double> reference_;
  std::array<const char*, kMaxColumns> names_{};
  std::array<double, kMaxColumns> row_{};
  int n_columns_ = 0, estimator_column_ = 0;
  bool adapting_ = false;
  ControlDecision last_{};
  ValveCommandsInFlight in_flight_{};
  LoopFailure failure_{};
  int fault_ = 0;
  double fault_time_ = -1.0;
};

//! A finished loop's failure, counters and fault into its result (simulate(), simulate_batch()).
template <class L>
void take_result(const L& loop, SimulationResult& r) noexcept {
  const LoopFailure& f = loop.failure();
  r.status = f.status;
  r.fail_time = f.time;
  r.fail_state = f.state;
  r.fail_in_observer = f.in_observer;
  r.input_switches = loop.driver().input_switches();
  r.valve_openings = loop.driver().valve_openings();
  r.fault = loop.fault();
  r.fault_time = loop.fault_time();
}

}  // namespace epclutch::sim
