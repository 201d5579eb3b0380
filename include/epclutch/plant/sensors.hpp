// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Sensors of Section 2.2.4: position sampled every 1 ms (zero-order hold) with Gaussian noise of
//! mean -0.0183 mm and variance 9.72e-3 mm^2, white or first-order coloured with the same variance;
//! an optional pressure sensor with Gaussian noise. Seeded: the same seed gives the same samples
//! bit for bit (own generator and normal transform, independent of the standard library's).

#include <cmath>
#include <cstdint>

#include "epclutch/plant/seeds.hpp"

namespace epclutch::plant {

//! Sensor configuration.
struct SensorParams {
  double sample_period = 1e-3;                      //!< sampling interval of sensors and controller [s] (2.2)
  double position_noise_mean = -0.0183e-3;          //!< mean of the position noise [m] (2.2.4)
  double position_noise_std = std::sqrt(9.72e-9);   //!< std of the position noise [m] (variance 9.72e-3 mm^2, 2.2.4)
  double position_noise_correlation = 0.0;          //!< correlation time of coloured noise [s]; 0 = white
  bool pressure = false;                            //!< whether a chamber-A pressure sensor is present
  double pressure_noise_std = 2e3;                  //!< std of the pressure noise [Pa] (not given; THESIS-NOTES.md)
};

//! Zero-mean noise of a given std, white or first-order coloured (AR(1) with a = e^{-Ts/tau},
//! x_k = a x_{k-1} + sqrt(1 - a^2) std w_k, stationary from the first sample).
class NoiseSource {
 public:
  NoiseSource() = default;
  NoiseSource(std::uint64_t seed, NoiseStream stream, double std, double correlation, double sample_period) noexcept
      : rng_(seed, static_cast<std::uint64_t>(stream)), std_(std) {
    a_ = correlation > 0.0 ? std::exp(-sample_period / correlation) : 0.0;
    b_ = std::sqrt(1.0 - a_ * a_);
    state_ = std_ * rng_.normal();
  }
  double next() noexcept {
    if (std_ == 0.0) return 0.0;
    if (a_ == 0.0) return std_ * rng_.normal();
    const double out = state_;
    state_ = a_ * state_ + b_ * std_ * rng_.normal();
    return out;
  }

 private:
  Rng rng_{};
  double std_ = 0.0, a_ = 0.0, b_ = 1.0, state_ = 0.0;
};

//! The sensors: noisy samples of the true position and (optionally) pressure.
class Sensors {
 public:
  Sensors() = default;
  Sensors(const SensorParams& p, std::uint64_t seed) noexcept
      : p_(p),
        position_(seed, NoiseStream::Position, p.position_noise_std, p.position_noise_correlation, p.sample_period),
        pressure_(seed, NoiseStream::Pressure, p.pressure_noise_std, 0.0, p.sample_period) {}
  double position(double y_true) noexcept { return y_true + p_.position_noise_mean + position_.next(); }
  double pressure(double p_true) noexcept { return p_true + pressure_.next(); }
  const SensorParams& params() const noexcept { return p_; }

 private:
  SensorParams p_{};
  NoiseSource position_{}, pressure_{};
};

}  // namespace epclutch::plant
