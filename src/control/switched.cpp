// SPDX-License-Identifier: Apache-2.0
#include "epclutch/control/switched.hpp"

namespace epclutch::control {

double global_lyapunov(const ControlModelParams& m, const LoadView& l, const GlobalGains& g, const ControlState& x,
                       double x1s) noexcept {
  // int_{x1*}^{x1} f(y, x3) dy = (int f_l dy - x3 ln(V(x1)/V(x1*)) + A P_0 (x1 - x1*)) / M
  static constexpr double nodes[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640, 0.9061798459386640};
  static constexpr double weights[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891,
                                        0.2369268850561891};
  constexpr int panels = 32;
  const double h = (x.x1 - x1s) / panels;
  double load_integral = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = x1s + (p + 0.5) * h;
    for (int i = 0; i < 5; ++i) load_integral += weights[i] * l.force(mid + 0.5 * h * nodes[i]);
  }
  load_integral *= 0.5 * h;
  const double potential =
      (load_integral - x.x3 * std::log(m.volume(x.x1) / m.volume(x1s)) + m.area * m.ambient_pressure * (x.x1 - x1s)) / m.mass;
  const double x3t = x.x3 - x3_star(m, l, x1s);
  return g.alpha2 * potential + 0.5 * g.alpha2 * x.x2 * x.x2 + 0.5 * g.lambda2 * x3t * x3t;
}

}  // namespace epclutch::control
