// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Velocity from the position measurement for full-state feedback (4.1.1): numerical
//! differentiation through a second-order low-pass with both poles at -a (a = 40 rad/s),
//!   H(s) = s a^2 / (s + a)^2,
//! realised as x1' = x2, x2' = -a^2 x1 - 2 a x2 + a^2 y (then x1 = a^2/(s+a)^2 y, x2 = s x1) and
//! discretised exactly for a zero-order-held input (the 1 ms sample-and-hold of 2.2).

#include <cmath>

namespace epclutch::estimation {

class VelocityFilter {
 public:
  //! pole a [rad/s], sample period T [s].
  VelocityFilter(double pole, double period) noexcept {
    const double a = pole, t = period, e = std::exp(-a * t);
    // Phi = e^{A T} = e^{-aT} [[1 + aT, T], [-a^2 T, 1 - aT]]
    p11_ = e * (1.0 + a * t);
    p12_ = e * t;
    p21_ = -a * a * t * e;
    p22_ = e * (1.0 - a * t);
    // Gamma = A^{-1} (Phi - I) B, A^{-1} = 1/a^2 [[-2a, -1], [a^2, 0]], B = (0, a^2)
    const double m12 = p12_, m22 = p22_ - 1.0;
    const double b2 = a * a;
    g1_ = ((-2.0 * a) * (m12 * b2) + (-1.0) * (m22 * b2)) / (a * a);
    g2_ = (a * a * (m12 * b2)) / (a * a);
  }
  //! Feeds one measurement; returns the velocity estimate [m/s]. The first call starts the filter
  //! at rest on that measurement.
  double update(double y) noexcept {
    if (!started_) {
      x1_ = y;
      x2_ = 0.0;
      y_prev_ = y;
      started_ = true;
      return 0.0;
    }
    const double n1 = p11_ * x1_ + p12_ * x2_ + g1_ * y_prev_;
    const double n2 = p21_ * x1_ + p22_ * x2_ + g2_ * y_prev_;
    x1_ = n1;
    x2_ = n2;
    y_prev_ = y;
    return x2_;
  }
  double velocity() const noexcept { return x2_; }

 private:
  double p11_, p12_, p21_, p22_, g1_, g2_;
  double x1_ = 0.0, x2_ = 0.0, y_prev_ = 0.0;
  bool started_ = false;
};

}  // namespace epclutch::estimation
