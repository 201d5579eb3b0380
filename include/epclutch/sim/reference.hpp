// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Position references (CONTRACT.md): the benchmark clutch sequence of Figures 2.5 / 5.1,
//! steps, or a CSV, each held piecewise constant and repeated.

#include <string>
#include <vector>

namespace epclutch::sim {

struct ReferenceProfile {
  std::string kind = "clutch-sequence";  //!< clutch-sequence | steps | csv
  std::vector<double> times;   //!< start of each set point within one cycle, increasing, times[0] = 0 [s]
  std::vector<double> values;  //!< set points [m]
  double length = 2.5;         //!< length of one cycle [s]
  int repeat = 1;              //!< number of cycles

  //! The reconstruction of Figures 2.5 / 5.1 in CONTRACT.md: 0, 20, 8, 6.5, 5, 3.5, 0 mm from
  //! 0, 0.2, 0.7, 1.0, 1.3, 1.6, 1.9 s in a 2.5 s cycle.
  static ReferenceProfile clutch_sequence(int repeat = 1);

  double duration() const noexcept { return length * repeat; }
  //! The set point at time t (the last one is held beyond the end).
  double value_at(double t) const noexcept;
};

}  // namespace epclutch::sim
