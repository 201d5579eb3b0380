// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The sampler of a campaign: the values each run gives its varied scenario keys. Random
//! distributions (uniform, normal, lognormal, each with optional bounds), lists cycled over the
//! runs, and grids (the cross product of the lists marked grid). A key may be an array: each
//! element has its own parameters and is drawn on its own. Run i's values depend only on the
//! campaign's seed, i and the key's name, never on the order or the thread the runs take:
//! run i drawn alone is run i of the whole campaign.

#include <cstdint>
#include <string>
#include <vector>

namespace epclutch::sim {

struct VariedKey {
  enum class Kind { Uniform, Normal, LogNormal, List };
  std::string key;                         //!< the scenario key, e.g. "plant.supply_pressure_pa"
  Kind kind = Kind::Uniform;
  //! Per element (all of one length, the key's dimension; 1 for a number):
  std::vector<double> low, high;           //!< uniform: the interval; normal, lognormal: bounds (+-inf: none)
  std::vector<double> mean, std;           //!< normal, lognormal: of the value itself (not of its log)
  std::vector<std::vector<double>> values; //!< list: the values, each of the key's dimension
  bool grid = false;                       //!< list: part of the grid (cross product) instead of cycled
  bool array = false;                      //!< the key takes an array (a number otherwise)
  std::size_t dimension() const noexcept;
};

//! The number of grid points: the product of the grid lists' lengths (1 without grid; LONG_MAX
//! where the product does not fit a long: checked.hpp).
long grid_points(const std::vector<VariedKey>& keys) noexcept;

//! The values of run `run` (0-based): one vector per key, in the order of `keys`. Lists cycle
//! (values[run % n]); grid lists take grid point run % grid_points, the first grid key varying
//! slowest; random keys draw from the stream (seed, run, key name). Normal and lognormal
//! draws outside their bounds are drawn again (the bounds are validated to keep at least 0.1 %
//! of the distribution; after 10 000 draws the value is clamped, which that makes unreachable).
std::vector<std::vector<double>> sample_run(const std::vector<VariedKey>& keys, std::uint64_t seed, long run);

//! The share of a normal(mean, std) within [low, high] (for validating bounds).
double normal_mass(double mean, double std, double low, double high) noexcept;
//! The same for the lognormal of mean and std (of the value).
double lognormal_mass(double mean, double std, double low, double high) noexcept;

}  // namespace epclutch::sim
