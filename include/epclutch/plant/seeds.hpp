// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The toolkit's one seed sequence. Every generator is an Rng named by (seed, stream), its state
//! splitmix64 sequences of both (bijective: two different pairs never start alike):
//!   - a population (a campaign, a tuning's fleet) of seed S gives its run r the seed
//!     run_seed(S, r), below 2^63: a scenario's simulation.seed, so `simulate --seed` reproduces
//!     the run alone;
//!   - within a run of seed s, each noise stream (the position sensor, the pressure sensor, an
//!     injected fault's noise: NoiseStream) is Rng(s, stream);
//!   - a sampled campaign key k of run r is Rng(S, key_stream(k, r)).
//! Test `Seeds.GeneratorsOfRunsStreamsAndKeysAreIndependent`.

#include <cstdint>
#include <string_view>

namespace epclutch::plant {

//! splitmix64: advances `x` by the golden gamma and returns its mix (a bijection of the state).
constexpr std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

//! The seed of run `run` of a population seeded `seed`: splitmix64 of (seed, run), below 2^63 (a
//! scenario's simulation.seed): unrelated seeds for neighbouring runs and populations.
constexpr std::uint64_t run_seed(std::uint64_t seed, std::uint64_t run) noexcept {
  std::uint64_t x = seed * 0x9e3779b97f4a7c15ULL + run + (0x632be59bd9b4e019ULL - 0x9e3779b97f4a7c15ULL);
  return splitmix64(x) >> 1;
}

//! The stream of a sampled campaign key in run `run` of a population: FNV-1a of the key's name,
//! XORed with run times the golden gamma; its generator is Rng(the population's seed, this). A
//! key draws the same values whatever other keys there are (the values campaigns have published
//! are these draws).
constexpr std::uint64_t key_stream(std::string_view name, std::uint64_t run) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char ch : name) h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ULL;
  return h ^ (run * 0x9e3779b97f4a7c15ULL);
}

//! The noise streams of one run (a run's seed and a stream id name a generator).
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
  std::uint64_t s_[4]{};
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace epclutch::plant
