// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Value types at the seams between floors (ARCHITECTURE.md): plant, control and
//! estimation all speak these without knowing each other.

#include <array>
#include <cstdint>
#include <string_view>

namespace epclutch {

//! Result of a real-time call. The real-time path never throws; it reports here.
enum class Status : std::int8_t {
  Ok = 0,
  NonFinite = -1,           //!< a state became NaN or infinite
  PressureOutOfRange = -2,  //!< a chamber pressure left (0, 1.2 P_S]
  QueueOverflow = -3,       //!< more valve events in flight than the delay line holds
};

//! Human-readable name of a status (static storage, no allocation).
constexpr const char* status_name(Status s) noexcept {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::NonFinite: return "non-finite state";
    case Status::PressureOutOfRange: return "pressure out of range";
    case Status::QueueOverflow: return "valve delay line overflow";
  }
  return "unknown";
}

//! Valve command: PWM duty cycles of the supply and exhaust valves, each in [0, 1].
//! The switched input u in {-1, 0, 1} of Table 3.1 / 4.1 is the special case of duties 0 and 1.
struct ValveCommand {
  double supply = 0.0;   //!< supply valve duty u_s [-]
  double exhaust = 0.0;  //!< exhaust valve duty u_e [-]

  //! Table 3.1: u = 1 -> (1, 0), u = 0 -> (0, 0), u = -1 -> (0, 1).
  static constexpr ValveCommand from_switched(int u) noexcept {
    return u > 0 ? ValveCommand{1.0, 0.0} : (u < 0 ? ValveCommand{0.0, 1.0} : ValveCommand{0.0, 0.0});
  }
  friend constexpr bool operator==(const ValveCommand&, const ValveCommand&) = default;
};

//! One sample of the sensors.
struct Measurement {
  double t = 0.0;           //!< sample time [s]
  double y = 0.0;           //!< measured position [m]
  bool has_pressure = false;
  double p_a = 0.0;         //!< measured chamber-A pressure [Pa] (when has_pressure)
};

//! What a controller sees of the system (ARCHITECTURE.md): from the sensors with a velocity
//! filter (Chapter 4) or from an observer (Chapter 6). The controller does not know which.
struct StateEstimate {
  double y = 0.0;    //!< position x_1 [m]
  double v = 0.0;    //!< velocity x_2 [m/s]
  double x3 = 0.0;   //!< accumulated air x_3 = p_A V_A(y) = R T_0 m_A [J] (4.1.1)
  double p_a = 0.0;  //!< chamber-A pressure [Pa]
  double p_b = 0.0;  //!< chamber-B pressure [Pa] (observers; P_0 is the control model's, 4.1.1)
  double z = 0.0;    //!< normalized pre-sliding deflection [-] (observers)
  //! With an adaptive observer: the estimated load weights and viscous friction, which the
  //! controller uses instead of its own (Remark 6.1.1).
  bool has_load = false;
  std::array<double, 4> theta{};  //!< load weights theta_hat [-]
  double d = 0.0;                 //!< viscous friction D_hat [N s/m]
  //! With a filter that estimates them: each valve's flow capacity relative to the model's
  //! (R T C_s, R T C_e), which a predicting controller applies to its own model's flows.
  double flow_supply = 1.0;       //!< c_s [-]
  double flow_exhaust = 1.0;      //!< c_e [-]
  //! A Kalman filter's re-initialisations from the readings so far (each one kReinitAfter
  //! readings in a row beyond its innovation gate): what its fault monitor counts.
  long filter_resets = 0;
  //! The estimate comes from an observer: y is its position estimate, which the fault monitor
  //! compares with the measurement (the observer residual).
  bool observed = false;
};

//! A duty that takes effect at time t (after the valve's transport delay).
struct PendingDuty {
  double t = 0.0;     //!< when it acts on the flow [s]
  double duty = 0.0;  //!< [-]
};

//! The valve commands sent but not yet acting (6.1.1: 2 ms supply, 3.5 ms exhaust), oldest first,
//! and what acts now, with the true delays (the valve driver's). The controllers of the product do
//! not read them (the predictive one keeps its own copy through the delays it believes); a kind
//! for a test or a simulation study may (tests/sim/test_new_kind.cpp).
struct ValveCommandsInFlight {
  static constexpr int kCapacity = 8;
  std::array<PendingDuty, kCapacity> supply{}, exhaust{};
  int n_supply = 0, n_exhaust = 0;
  ValveCommand acting{};  //!< the duties acting on the flows at the sample time
};

//! Everything a controller decides on at one sample (the plain input struct of the loop).
struct ControlInput {
  double t = 0.0;               //!< sample time [s]
  StateEstimate estimate{};     //!< the estimator's state at t (sensors + filter, true state or an observer)
  double y_measured = 0.0;      //!< the last finite position reading [m]
  double reference = 0.0;       //!< r(t) [m]
  //! r(t + i T_s) for i = 0 .. preview_count - 1 (preview[0] == reference), where the reference is
  //! known ahead (simulation; a transmission controller that plans its shifts); nullptr otherwise.
  const double* preview = nullptr;
  int preview_count = 0;
  //! The commands on their way through the valve delays, for a controller that asks for them
  //! (kUsesValvesInFlight = true); nullptr otherwise.
  const ValveCommandsInFlight* in_flight = nullptr;
  //! The sample's raw readings (the position as sensed, the pressure where sensed), for a
  //! controller that reads them itself; valid while the sample's stages run.
  const Measurement* measurement = nullptr;
};

//! Which law produced a command (trace column `mode`, CONTRACT.md). Every controller kind
//! declares the codes it writes with their names (`kModes`); a new kind takes a code no other
//! kind has (ControlMode{6}, ...), checked at compile time over the variant of kinds
//! (`modes_consistent`). 1 and 2 are the ones the metrics count as switches between the local
//! and the global law.
enum class ControlMode : std::int8_t { Off = 0, Local = 1, Global = 2, PdPwm = 3, OpenLoop = 4 };

//! A code of the trace column `mode` and its name (written into metrics.json as "modes").
struct ModeName {
  ControlMode code = ControlMode::Off;
  std::string_view name;
};
inline constexpr ModeName kModeOff{ControlMode::Off, "off"};           //!< valves closed: deadband, rest, safe action
inline constexpr ModeName kModeLocal{ControlMode::Local, "local"};     //!< the local law of 4.2
inline constexpr ModeName kModeGlobal{ControlMode::Global, "global"};  //!< the global law of 4.3

//! A controller's output for one sample.
struct ControlDecision {
  ValveCommand duties{};            //!< what goes to the valve driver
  int u = 0;                        //!< switched input in {-1, 0, 1} (0 for PWM duties)
  ControlMode mode = ControlMode::Off;
};

}  // namespace epclutch
