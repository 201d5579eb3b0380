// SPDX-License-Identifier: Apache-2.0
#include "epclutch/sim/reference.hpp"

#include <algorithm>
#include <cmath>

namespace epclutch::sim {

ReferenceProfile ReferenceProfile::clutch_sequence(int repeat) {
  ReferenceProfile r;
  r.kind = "clutch-sequence";
  r.times = {0.0, 0.2, 0.7, 1.0, 1.3, 1.6, 1.9};
  r.values = {0.0, 20e-3, 8e-3, 6.5e-3, 5e-3, 3.5e-3, 0.0};
  r.length = 2.5;
  r.repeat = repeat;
  return r;
}

double ReferenceProfile::value_at(double t) const noexcept {
  if (values.empty()) return 0.0;
  if (t >= duration()) return values.back();
  double tc = t;
  if (t > 0.0) {
    const double cycles = std::floor(t / length);
    tc = t - cycles * length;
    // guard the rounding at a cycle boundary
    if (tc < 0.0) tc = 0.0;
    if (tc >= length) tc = 0.0;
  } else {
    tc = 0.0;
  }
  const auto it = std::upper_bound(times.begin(), times.end(), tc + 1e-12);
  const auto i = it == times.begin() ? 0 : static_cast<std::size_t>(it - times.begin() - 1);
  return values[i];
}

}  // namespace epclutch::sim
