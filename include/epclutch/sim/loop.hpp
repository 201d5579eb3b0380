#pragma once
//! The one staged loop (Figure 6.1): each sample
//!   sense -> estimate -> decide -> supervise -> observe -> actuate -> (record) -> integrate,
//! each stage a named function: the simulated world (world.hpp: the plant with its valves and
//! sensors, the injected faults) around the ECU's stages (ecu.hpp), with a recorder policy
//! (recorder.hpp): Loop = World + Ecu + Recorder.
//! The product (sim::simulate), the tests, the benchmarks and the examples run it. One estimator
//! kind and one controller kind, fixed at compile time; allocation-free after construction.

#include <cmath>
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
//! their names into `names` (kMaxTraceColumns at most), the index of the estimator's first one
//! into `estimator_at`; returns how many. The loop records these; the work budget counts them.
template <class Estimator>
int trace_columns(const SimulationConfig& c, bool switched_input, const Estimator& estimator, const char** names, int* estimator_at) noexcept {
  int n = 0;
  auto add = [&](const char* name) { names[n++] = name; };
  add("t_s");
  if (c.reference) add("ref_m");
  for (const char* name : {"y_m", "v_m_s", "p_a_pa", "p_b_pa", "z", "y_meas_m"}) add(name);
  if (c.sensors.pressure) add("p_a_meas_pa");
  if (switched_input) add("u");
  for (const char* name : {"u_supply", "u_exhaust", "mode"}) add(name);
  if (estimator_at != nullptr) *estimator_at = n;
  n += estimator.columns(names + n);
  if (c.faults.enabled) add("fault");
  return n;
}

template <class Estimator, class Controller, class Recorder = NoRecorder>
class Loop {
 public:
  //! The parts of the configuration, the given estimator and controller parameters (the
  //! alternatives the configuration's variants hold, or others for a test), and the recorder.
  Loop(const SimulationConfig& c, const typename Estimator::Params& ep, const typename Controller::Params& cp, Recorder& rec)
      : c_(c),
        world_(c, c.seed),
        ecu_(ep, cp, supervision_of(c), c.plant.initial_position),
        rec_(rec),
        steps_(steps_per_sample(c)),
        n_samples_(std::lround(c.duration / c.sensors.sample_period)) {
    // the reference at every sample, for the preview
    reference_.resize(static_cast<std::size_t>(n_samples_ + 1), 0.0);
    if (c.reference) {
      for (long k = 0; k <= n_samples_; ++k) reference_[static_cast<std::size_t>(k)] = c.reference->value_at(time(k));
    }
    n_columns_ = trace_columns(c, ecu_.controller().switched_input(), ecu_.estimator(), names_.data(), &estimator_column_);
    rec_.columns(names_.data(), n_columns_, static_cast<std::size_t>(n_samples_ + 1));
  }

  //! sense: the measurement of sample k (the world's sensors and sensor faults).
  Measurement sense() noexcept { return world_.sense(k_, time(k_)); }
  //! estimate: the estimator's state at t_k, the reference with its preview, the commands in flight.
  ControlInput estimate(const Measurement& m) noexcept {
    const auto k = static_cast<std::size_t>(k_);
    ControlInput in = ecu_.estimate(m, &world_.state(), reference_[k], reference_.data() + k, static_cast<int>(reference_.size() - k));
    if constexpr (control::UsesValvesInFlight<Controller>) {
      world_.driver().in_flight(in_flight_);
      in.in_flight = &in_flight_;
    }
    if (rec_active()) ecu_.estimator().record(row_.data() + estimator_column_);
    return in;
  }
  ControlDecision decide(const ControlInput& in) noexcept { return ecu_.decide(in); }
  int supervise(const Measurement& m, const ControlInput& in, ControlDecision& d) noexcept {
    const int fault = ecu_.supervise(m, in, world_.state().p_a, d);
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
    const auto between = [this](double t, ValveCommand& u) noexcept {
      if constexpr (control::CommandsBetweenSamples<Controller>) {
        return fault_ == 0 && ecu_.controller().between_samples(t, u);
      } else {
        (void)t, (void)u;
        return false;
      }
    };
    if (const Status s = world_.integrate(time(k_), between, fail_time); s != Status::Ok) {
      fail(s, fail_time, world_.state(), false);
      return s;
    }
    ++k_;
    return Status::Ok;
  }

  //! One whole sample, recorded; false once the run is over (the last sample recorded, or a
  //! failure: failure() says which).
  bool step() noexcept {
    const Measurement m = sense();
    const ControlInput in = estimate(m);
    ControlDecision d = decide(in);
    const int fault = supervise(m, in, d);
    const plant::PlantState x = world_.state();
    if (const Status s = observe(m, d); s != Status::Ok) return fail(s, m.t, x, true);
    if (const Status s = actuate(d); s != Status::Ok) return fail(s, m.t, x, false);
    last_ = d;
    if (rec_active()) record(m, x, d, fault);
    if (k_ == n_samples_) return false;
    return integrate() == Status::Ok;
  }

  double time(long k) const noexcept { return static_cast<double>(k) * c_.sensors.sample_period; }
  double time() const noexcept { return time(k_); }
  long sample() const noexcept { return k_; }
  long samples() const noexcept { return n_samples_; }
  const LoopFailure& failure() const noexcept { return failure_; }
  const ControlDecision& last_decision() const noexcept { return last_; }
  int fault() const noexcept { return fault_; }
  double fault_time() const noexcept { return fault_time_; }
  const plant::Plant& plant() const noexcept { return world_.plant(); }
  const plant::ValveDriver& driver() const noexcept { return world_.driver(); }
  const World& world() const noexcept { return world_; }
  Ecu<Estimator, Controller>& ecu() noexcept { return ecu_; }
  const Estimator& estimator() const noexcept { return ecu_.estimator(); }

 private:
  static constexpr int kMaxColumns = kMaxTraceColumns;
  static constexpr bool rec_active() noexcept { return !std::is_same_v<Recorder, NoRecorder>; }

  bool fail(Status s, double t, const plant::PlantState& x, bool in_observer) noexcept {
    failure_ = {s, t, x, in_observer};
    return false;
  }
  void record(const Measurement& m, const plant::PlantState& x, const ControlDecision& d, int fault) noexcept {
    int i = 0;
    double* r = row_.data();
    r[i++] = m.t;
    if (c_.reference) r[i++] = reference_[static_cast<std::size_t>(k_)];
    for (double v : {x.y, x.v, x.p_a, x.p_b, x.z, m.y}) r[i++] = v;
    if (c_.sensors.pressure) r[i++] = m.p_a;
    if (ecu_.controller().switched_input()) r[i++] = static_cast<double>(d.u);
    r[i++] = world_.driver().commanded().supply;
    r[i++] = world_.driver().commanded().exhaust;
    r[i++] = static_cast<double>(static_cast<int>(d.mode));
    // the estimator's columns were written at the estimate stage (before its update): what the controller used
    if (c_.faults.enabled) r[n_columns_ - 1] = static_cast<double>(fault);
    rec_.row(r);
  }

  const SimulationConfig& c_;
  World world_;
  Ecu<Estimator, Controller> ecu_;
  Recorder& rec_;
  int steps_ = 10;
  long n_samples_ = 0;
  long k_ = 0;
  std::vector<double> reference_;
  std::array<const char*, kMaxColumns> names_{};
  std::array<double, kMaxColumns> row_{};
  int n_columns_ = 0, estimator_column_ = 0;
  ControlDecision last_{};
  ValveCommandsInFlight in_flight_{};
  LoopFailure failure_{};
  int fault_ = 0;
  double fault_time_ = -1.0;
};

}  // namespace epclutch::sim
