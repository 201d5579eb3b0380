// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The recorded log, a value type on the ground floor beside signals.hpp (ARCHITECTURE.md): read
//! by io, used by observe (sim) and the load fit (identification). Off-line only: it holds
//! vectors, so it is kept out of signals.hpp and the real-time core.

#include <string>
#include <vector>

#include "epclutch/signals.hpp"

namespace epclutch {

//! A log (CONTRACT.md LOG.csv): measured position and the valve commands at a fixed period, and
//! optionally what validates the estimates. Read by io, used by observe (sim) and the load fit
//! (identification): an off-line value type, not part of the real-time path.
struct Log {
  std::vector<double> t;               //!< [s]
  std::vector<double> y;               //!< measured position [m]
  std::vector<ValveCommand> u;         //!< commanded duties
  std::vector<double> p_a;             //!< chamber-A pressure [Pa] (validation; empty if absent)
  std::vector<double> v;               //!< velocity [m/s] (validation; empty if absent)
  std::vector<double> ref;             //!< reference [m] (empty if absent)
  double period = 1e-3;                //!< row period [s]
  std::vector<std::string> notes;      //!< what reading it skipped: signals it could not use, unused (a warning each)
};

}  // namespace epclutch
