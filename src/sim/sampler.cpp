// SPDX-License-Identifier: Apache-2.0
#include "epclutch/sim/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "epclutch/checked.hpp"
#include "epclutch/plant/seeds.hpp"

namespace epclutch::sim {

std::size_t VariedKey::dimension() const noexcept {
  if (kind == Kind::List) return values.empty() ? 0 : values.front().size();
  return kind == Kind::Uniform ? low.size() : mean.size();
}

long grid_points(const std::vector<VariedKey>& keys) noexcept {
  long n = 1;
  for (const auto& k : keys) {
    if (k.kind == VariedKey::Kind::List && k.grid) n = saturating_mul(n, std::max(1L, static_cast<long>(k.values.size())));
  }
  return n;
}

namespace {
//! sigma^2 and mu of ln x for a lognormal of mean m and standard deviation s (of x).
void log_parameters(double m, double s, double& mu, double& sigma) noexcept {
  const double s2 = std::log1p((s * s) / (m * m));
  sigma = std::sqrt(s2);
  mu = std::log(m) - 0.5 * s2;
}
double phi(double x) noexcept { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
}  // namespace

double normal_mass(double mean, double std, double low, double high) noexcept {
  if (!(std > 0.0)) return low <= mean && mean <= high ? 1.0 : 0.0;
  return phi((high - mean) / std) - phi((low - mean) / std);
}

double lognormal_mass(double mean, double std, double low, double high) noexcept {
  double mu = 0.0, sigma = 0.0;
  log_parameters(mean, std, mu, sigma);
  const double lo = low > 0.0 ? std::log(low) : -std::numeric_limits<double>::infinity();
  const double hi = high > 0.0 ? std::log(high) : -std::numeric_limits<double>::infinity();
  return normal_mass(mu, sigma, lo, hi);
}

std::vector<std::vector<double>> sample_run(const std::vector<VariedKey>& keys, std::uint64_t seed, long run) {
  std::vector<std::vector<double>> out(keys.size());
  // the grid point of this run in mixed radix, the first grid key the most significant digit
  long point = run % grid_points(keys);
  std::vector<long> digit(keys.size(), 0);
  for (std::size_t i = keys.size(); i-- > 0;) {
    const auto& k = keys[i];
    if (k.kind != VariedKey::Kind::List || !k.grid) continue;
    const auto n = static_cast<long>(k.values.size());
    digit[i] = point % n;
    point /= n;
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto& k = keys[i];
    auto& v = out[i];
    if (k.kind == VariedKey::Kind::List) {
      const auto n = static_cast<long>(k.values.size());
      v = k.values[static_cast<std::size_t>(k.grid ? digit[i] : run % n)];
      continue;
    }
    // the stream of (run, key name) of the one seed sequence (plant/seeds.hpp): a key draws the
    // same values whatever other keys there are
    plant::Rng rng(seed, plant::key_stream(k.key, static_cast<std::uint64_t>(run)));
    const std::size_t dim = k.dimension();
    v.resize(dim);
    for (std::size_t e = 0; e < dim; ++e) {
      if (k.kind == VariedKey::Kind::Uniform) {
        v[e] = k.low[e] + (k.high[e] - k.low[e]) * rng.uniform();
        continue;
      }
      double mu = k.mean[e], sigma = k.std[e];
      const bool log = k.kind == VariedKey::Kind::LogNormal;
      if (log) log_parameters(k.mean[e], k.std[e], mu, sigma);
      double x = 0.0;
      int tries = 0;
      do {
        x = mu + sigma * rng.normal();
        if (log) x = std::exp(x);
      } while ((x < k.low[e] || x > k.high[e]) && ++tries < 10000);
      v[e] = std::clamp(x, k.low[e], k.high[e]);
    }
  }
  return out;
}

}  // namespace epclutch::sim
