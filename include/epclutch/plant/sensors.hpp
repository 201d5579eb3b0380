#pragma once
//! Sensors of Section 2.2.4: position sampled every 1 ms (zero-order hold) with Gaussian noise of
//! mean -0.0183 mm and variance 9.72e-3 mm^2, white or first-order coloured with the same variance;
//! an optional pressure sensor with Gaussian noise. Seeded: the same seed gives the same samples
//! bit for bit (own generator and normal transform, independent of the standard library's).

#include <cmath>
#include <cstdint>

namespace epclutch::plant {

//! The independent noise streams of one run (a run's seed and a stream id name a generator).
enum class NoiseStream : std::uint64_t {
  Position = 1,       //!< the position sensor's noise
  Pressure = 2,       //!< the pressure sensor's noise
  FaultPosition = 3,  //!< the position noise added by an injected noise fault
};

//! xoshiro256** seeded through splitmix64 from (seed, stream); normals by the Marsaglia polar
//! method. The state words are splitmix64 sequences of the seed, the middle two XORed with those
//! of the stream id; splitmix64's mix is bijective, so two different (seed, stream) pairs never
//! start from the same state (the first word tells the seed, then the second the stream), and
//! every output depends on both: no two runs or sensors share noise (a Monte Carlo campaign over
//! seeds draws independent streams for every sensor of every run).
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1, std::uint64_t stream = 0) noexcept { reseed(seed, stream); }
  void reseed(std::uint64_t seed, std::uint64_t stream = 0) noexcept {
    std::uint64_t a = seed, b = stream;
    s_[0] = splitmix64(a);
    s_[1] = splitmix64(a) ^ splitmix64(b);
    s_[2] = splitmix64(a) ^ splitmix64(b);
    s_[3] = splitmix64(a);
    have_spare_ = false;
  }
  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  //! Uniform in [0, 1).
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  //! Standard normal.
  double normal() noexcept {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    have_spare_ = true;
    return u * m;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) noexcept {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::uint64_t s_[4]{};
  bool have_spare_ = false;
  double spare_ = 0.0;
};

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
