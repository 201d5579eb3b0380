#pragma once
//! Value types at the seams between floors (ARCHITECTURE.md): plant, control and
//! estimation all speak these without knowing each other.

#include <cstdint>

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

}  // namespace epclutch
